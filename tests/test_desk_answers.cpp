// How fast the server answers the desk: the encodings a browser offers must not make an answer
// much slower than the plain one (issue 17: brotli at its slowest setting took 1.8 s for a plan
// of 0.04 s), and small answers on a kept-alive connection must not wait for delayed
// acknowledgements. Only ratios are asserted, measured side by side in one run.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "served.hpp"

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

// The paper's Fig. 1 program, as the desk posts it.
const json fig1_program = {
    {"machine", "exact"},
    {"method", "ptp1"},
    {"total_time", "22 s"},
    {"points",
     {{{"x", 2.6}, {"y", -0.3}, {"speed", 0.3}, {"heading", -2.1}, {"cutting_angle", 0.1}},
      {{"x", 2.3}, {"y", -0.9}, {"speed", 0.1}, {"heading", -2.1}, {"cutting_angle", 0.1}},
      {{"x", 2.2}, {"y", -1.0}, {"speed", 0.05}, {"heading", -2.1}, {"cutting_angle", 0.1}}}}};

struct Timed {
  double seconds;
  std::string encoding;  //!< the answer's Content-Encoding, "" when none
  std::size_t bytes;
};

//! The fastest of `repeats` POSTs of `body` to `path` offering `accept` (so that a stall of the
//! loaded test machine does not decide), with the answer's encoding and size.
Timed fastest_post(HttpClient& client, const std::string& path, const std::string& body,
                   const std::string& accept, int repeats) {
  Timed best{1e9, "", 0};
  for (int k = 0; k < repeats; ++k) {
    const auto start = Clock::now();
    const auto result = client.Post(path, {{"Accept-Encoding", accept}}, body, "application/json");
    const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
    EXPECT_TRUE(result);
    if (!result) return best;
    EXPECT_EQ(result->status, 200) << result->body;
    if (seconds < best.seconds) {
      best = {seconds, result->get_header_value("Content-Encoding"), result->body.size()};
    }
  }
  return best;
}

TEST(DeskAnswers, AnEncodingABrowserOffersCostsAtMostThreeTimesThePlainAnswer) {
  const Served served;
  auto client = served.client();
  const std::string body = json{{"program", fig1_program}}.dump();
  const Timed plain = fastest_post(client, "/api/plan", body, "identity", 3);
  ASSERT_GT(plain.bytes, 100'000u) << "a plan's answer is large enough for compression to tell";
  for (const std::string accept : {"br, gzip", "gzip, deflate, br, zstd", "gzip"}) {
    const Timed offered = fastest_post(client, "/api/plan", body, accept, 3);
    EXPECT_LT(offered.seconds, 3 * plain.seconds)
        << "Accept-Encoding: " << accept << ": " << offered.seconds << " s (Content-Encoding '"
        << offered.encoding << "', " << offered.bytes << " bytes) against " << plain.seconds
        << " s plain (" << plain.bytes << " bytes)";
  }
}

TEST(DeskAnswers, TheDeskFilesAreSentAsTheyAre) {
  const Served served;
  auto client = served.client();
  for (const char* path : {"/", "/app.js", "/app.css", "/api/schema"}) {
    const auto result = client.Get(path, {{"Accept-Encoding", "br, gzip"}});
    ASSERT_TRUE(result) << path;
    EXPECT_EQ(result->status, 200) << path;
    EXPECT_FALSE(result->has_header("Content-Encoding")) << path;
    EXPECT_EQ(result->get_header_value("Content-Length"), std::to_string(result->body.size()))
        << path;
  }
  // An error answer keeps its own body (the error handler must not replace it).
  const auto unknown = client.Get("/api/machines/nonesuch");
  ASSERT_TRUE(unknown);
  EXPECT_EQ(unknown->status, 404);
  EXPECT_NE(unknown->body.find("no such preset"), std::string::npos) << unknown->body;
}

TEST(DeskAnswers, SmallAnswersOnAKeptAliveConnectionDoNotWaitForAcknowledgements) {
  const Served served;
  auto client = served.client();
  client.set_keep_alive(true);
  // Small answers on one kept-alive connection against the same answers on a fresh connection
  // each, side by side: with Nagle's algorithm on, each kept-alive body waits for the client's
  // delayed acknowledgement (about 40 ms), many times a fresh connection's whole exchange.
  const auto median_of = [](std::vector<double> seconds) {
    std::nth_element(seconds.begin(), seconds.begin() + 15, seconds.end());
    return seconds[15];
  };
  std::vector<double> kept, fresh;
  for (int k = 0; k < 30; ++k) {
    auto start = Clock::now();
    const auto result = client.Get("/api/schema");
    kept.push_back(std::chrono::duration<double>(Clock::now() - start).count());
    ASSERT_TRUE(result);
    ASSERT_EQ(result->status, 200);
    start = Clock::now();
    auto once = served.client();
    const auto alone = once.Get("/api/schema");
    fresh.push_back(std::chrono::duration<double>(Clock::now() - start).count());
    ASSERT_TRUE(alone);
  }
  EXPECT_LT(median_of(kept), 3.0 * median_of(fresh))
      << "median of 30 GET /api/schema on one connection, against 30 on a fresh one each";
}

}  // namespace
