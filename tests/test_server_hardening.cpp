// The reproducers of issue 19 (docs/reliability.md): each one a request that killed, stalled or
// misled `exmo serve`, answered now with a 4xx, and the server still answers GET /api/machines
// afterwards; and those of issue 27 (idle clients, memory, framing). Raw sockets on loopback
// addresses only (127.0.0.1 and a few others of 127.0.0.0/8); every loop is bounded in count and
// in time.
#include <arpa/inet.h>
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "exmo/exmo.hpp"
#include "served.hpp"
#include "server.hpp"

namespace {

using nlohmann::json;
using Clock = std::chrono::steady_clock;

//! The server still answers, at once.
void expect_up(const Served& served) {
  auto c = served.client(std::chrono::seconds(10));
  const auto start = Clock::now();
  const auto list = c.Get("/api/machines");
  ASSERT_TRUE(list) << "the server no longer answers";
  EXPECT_EQ(list->status, 200);
  EXPECT_EQ(json::parse(list->body), json({"exact", "mid20t"}));
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - start).count(), 2.0);
}

//! A raw TCP connection to the server on 127.0.0.1, from the loopback address `from`.
class Raw {
 public:
  explicit Raw(int port, const char* from = "127.0.0.1")
      : socket_(::socket(AF_INET, SOCK_STREAM, 0)) {
    sockaddr_in source{};
    source.sin_family = AF_INET;
    inet_pton(AF_INET, from, &source.sin_addr);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_port = htons(static_cast<uint16_t>(port));
    inet_pton(AF_INET, "127.0.0.1", &address.sin_addr);
    connected_ = socket_ >= 0 &&
                 ::bind(socket_, reinterpret_cast<sockaddr*>(&source), sizeof(source)) == 0 &&
                 connect(socket_, reinterpret_cast<sockaddr*>(&address), sizeof(address)) == 0;
  }
  ~Raw() {
    if (socket_ >= 0) close(socket_);
  }
  Raw(const Raw&) = delete;
  Raw& operator=(const Raw&) = delete;
  bool connected() const { return connected_; }
  //! Sends all of `text`, or false when the server closed (or stopped reading) meanwhile.
  bool send_all(const std::string& text, double seconds = 2.0) {
    const auto until = Clock::now() + std::chrono::duration<double>(seconds);
    std::size_t sent = 0;
    while (sent < text.size()) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now());
      pollfd wait{socket_, POLLOUT, 0};
      if (left.count() <= 0 || poll(&wait, 1, static_cast<int>(left.count())) != 1) return false;
      const ssize_t n = ::send(socket_, text.data() + sent, text.size() - sent, MSG_NOSIGNAL);
      if (n <= 0) return false;
      sent += static_cast<std::size_t>(n);
    }
    return true;
  }
  //! Whether the server has something to say (an answer, or the end of the connection) within
  //! `seconds`.
  bool answers_within(double seconds) {
    pollfd wait{socket_, POLLIN, 0};
    return poll(&wait, 1, static_cast<int>(seconds * 1000)) == 1;
  }
  //! The server closed the connection (or answered on it) within `seconds`.
  bool closed_within(double seconds) {
    if (!answers_within(seconds)) return false;
    std::array<char, 256> buffer{};
    return recv(socket_, buffer.data(), buffer.size(), MSG_PEEK) <= 0;
  }
  //! Up to `size` bytes the server sends within `seconds`; empty once it closes or is silent.
  std::string some(std::size_t size, double seconds) {
    pollfd wait{socket_, POLLIN, 0};
    if (poll(&wait, 1, static_cast<int>(seconds * 1000)) != 1) return {};
    std::string text(size, '\0');
    const ssize_t n = recv(socket_, text.data(), size, 0);
    text.resize(n > 0 ? static_cast<std::size_t>(n) : 0);
    return text;
  }
  //! Everything the server sends until it closes, at most `seconds`.
  std::string receive(double seconds = 5.0) {
    const auto until = Clock::now() + std::chrono::duration<double>(seconds);
    std::string text;
    std::array<char, 4096> buffer{};
    while (true) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - Clock::now());
      pollfd wait{socket_, POLLIN, 0};
      if (left.count() <= 0 || poll(&wait, 1, static_cast<int>(left.count())) != 1) break;
      const ssize_t n = recv(socket_, buffer.data(), buffer.size(), 0);
      if (n <= 0) break;
      text.append(buffer.data(), static_cast<std::size_t>(n));
      // One answer is enough: stop at the end of its body.
      const auto head = text.find("\r\n\r\n");
      const auto length_at = text.find("Content-Length: ");
      if (head != std::string::npos && length_at != std::string::npos && length_at < head) {
        const std::size_t length = std::stoul(text.substr(length_at + 16));
        if (text.size() >= head + 4 + length) break;
      }
    }
    return text;
  }

 private:
  int socket_;
  bool connected_{false};
};

int status_of(const std::string& answer) {
  if (!answer.starts_with("HTTP/1.1 ") || answer.size() < 12) return 0;
  return std::stoi(answer.substr(9, 3));
}
json error_in(const std::string& answer) {
  const auto body = answer.find("\r\n\r\n");
  if (body == std::string::npos) return json();
  return json::parse(answer.substr(body + 4), nullptr, false)["error"];
}

std::string host_of(const Served& served) { return fmt::format("127.0.0.1:{}", served.port()); }

//! A raw request's answer: `head` (its request line and headers, CRLF-separated, without the
//! blank line), then `body`.
std::string ask(const Served& served, const std::string& head, const std::string& body = "",
                double seconds = 5.0) {
  Raw raw(served.port());
  EXPECT_TRUE(raw.connected());
  raw.send_all(head + "\r\n\r\n" + body, seconds);
  return raw.receive(seconds);
}

std::string post_head(const Served& served, const std::string& path, const std::string& extra) {
  return fmt::format("POST {} HTTP/1.1\r\nHost: {}\r\nContent-Type: application/json{}", path,
                     host_of(served), extra);
}

// 1. A path with an invalid UTF-8 escape aborted the server while it wrote the 404.
TEST(ServerHardening, AnInvalidUtf8PathIsA404) {
  const Served served;
  auto client = served.client(std::chrono::seconds(10));
  for (const char* path : {"/%ff", "/%c3%28", "/api/%ed%a0%80", "/api/machines/%fe%ff", "/%80"}) {
    const auto result = client.Get(path);
    ASSERT_TRUE(result) << path;
    EXPECT_EQ(result->status, 404) << path;
    const json error = json::parse(result->body)["error"];
    EXPECT_TRUE(error["message"].get<std::string>().find("\xEF\xBF\xBD") != std::string::npos)
        << path << ": " << result->body;
  }
  expect_up(served);
}

// 1. 100,000 nested `[` (200 KB) crashed the server by recursion; the depth is checked first.
TEST(ServerHardening, ADeeplyNestedBodyIsRefusedNamingTheLimit) {
  const Served served;
  auto client = served.client(std::chrono::seconds(10));
  for (const char* route : {"/api/plan", "/api/simulate", "/api/fk"}) {
    for (const std::string& body :
         {std::string(100000, '['),
          "{\"program\": " + std::string(100000, '[') + "1" + std::string(100000, ']') + "}"}) {
      const auto result = client.Post(route, body, "application/json");
      ASSERT_TRUE(result) << route;
      EXPECT_EQ(result->status, 400) << route;
      const json error = json::parse(result->body)["error"];
      EXPECT_EQ(
          error["message"].get<std::string>().rfind(
              "request body: arrays and objects nested deeper than the server's limit of 64", 0),
          0u)
          << error;
      EXPECT_EQ(error["kind"], "syntax");
    }
  }
  // 64 levels are read (and then refused for what they say), 65 are not.
  const auto nested = [](int depth) {
    return "{\"program\": " + std::string(depth - 1, '[') + std::string(depth - 1, ']') + "}";
  };
  const auto at_limit = client.Post("/api/plan", nested(64), "application/json");
  ASSERT_TRUE(at_limit);
  EXPECT_EQ(at_limit->status, 400);
  EXPECT_EQ(json::parse(at_limit->body)["error"]["key"], "program") << at_limit->body;
  const auto over = client.Post("/api/plan", nested(65), "application/json");
  ASSERT_TRUE(over);
  EXPECT_EQ(json::parse(over->body)["error"]["key"], nullptr) << over->body;
  EXPECT_NE(over->body.find("deeper than the server's limit of 64"), std::string::npos);
  expect_up(served);
}

// 2. Invalid UTF-8 in a body got an empty message.
TEST(ServerHardening, InvalidUtf8InABodyIsNamed) {
  const Served served;
  auto client = served.client(std::chrono::seconds(10));
  const auto result =
      client.Post("/api/fk", std::string("{\"machine\": \"ex\xff\"}"), "application/json");
  ASSERT_TRUE(result);
  EXPECT_EQ(result->status, 400);
  const json error = json::parse(result->body)["error"];
  EXPECT_EQ(error["message"],
            "request body: not valid UTF-8 (byte 15, 0xFF); send the JSON text as UTF-8");
  EXPECT_EQ(error["kind"], "syntax");
  // An overlong form and a lone surrogate, encoded, are not UTF-8 either.
  for (const std::string& bad :
       std::vector<std::string>{"{\"a\": \"\xC0\xAF\"}", "{\"a\": \"\xED\xA0\x80\"}"}) {
    const auto refused = client.Post("/api/fk", bad, "application/json");
    ASSERT_TRUE(refused);
    EXPECT_EQ(refused->status, 400);
    EXPECT_NE(refused->body.find("not valid UTF-8 (byte 7"), std::string::npos) << refused->body;
  }
  expect_up(served);
}

// 2. A number out of double's range gave a 500.
TEST(ServerHardening, ANumberOutOfRangeIs400NamingItsKey) {
  const Served served;
  auto client = served.client(std::chrono::seconds(10));
  const auto fk = client.Post("/api/fk", R"({"cylinders": [1.2, 1e999, 1.2]})", "application/json");
  ASSERT_TRUE(fk);
  EXPECT_EQ(fk->status, 400);
  json error = json::parse(fk->body)["error"];
  EXPECT_EQ(error["key"], "cylinders[1]");
  EXPECT_EQ(error["kind"], "value");
  EXPECT_EQ(error["message"], "cylinders[1]: the number is out of range (not a finite double)");
  const std::string program =
      R"({"program": {"machine": "exact", "method": "ptp1", "total_time": -1e999, "points": []}})";
  for (const char* route : {"/api/plan", "/api/simulate"}) {
    const auto result = client.Post(route, program, "application/json");
    ASSERT_TRUE(result);
    EXPECT_EQ(result->status, 400) << route;
    error = json::parse(result->body)["error"];
    EXPECT_EQ(error["key"], "program.total_time") << result->body;
  }
  expect_up(served);
}

// 3. A chunked body went past the limit (500 MB were taken).
TEST(ServerHardening, TheBodyLimitHoldsForChunkedBodies) {
  exmo::app::ServerOptions options;
  options.max_body_bytes = 64 * 1024;
  const Served served(options);
  // Over the limit: answered 413 once the limit is reached, while the client still sends.
  {
    Raw raw(served.port());
    ASSERT_TRUE(raw.connected());
    ASSERT_TRUE(
        raw.send_all(post_head(served, "/api/fk", "\r\nTransfer-Encoding: chunked") + "\r\n\r\n"));
    const std::string chunk = fmt::format("{:x}\r\n{}\r\n", 4096, std::string(4096, ' '));
    const auto start = Clock::now();
    // Up to 2 MiB, but the answer comes after the first 64 KiB and a little more.
    int sent = 0;
    for (; sent < 512 && !raw.answers_within(0.005); ++sent) {
      if (!raw.send_all(chunk, 1.0)) break;  // the server stopped reading
    }
    const std::string answer = raw.receive(5.0);
    EXPECT_EQ(status_of(answer), 413) << answer.substr(0, 200);
    EXPECT_EQ(error_in(answer)["message"],
              "request body: larger than the server's limit of 65536 bytes");
    EXPECT_LT(sent, 100);
    EXPECT_LT(std::chrono::duration<double>(Clock::now() - start).count(), 5.0);
  }
  // Under the limit, chunked: read as any body.
  {
    const std::string body = R"({"cylinders": [1.2, 1.2, 1.2]})";
    const std::string answer =
        ask(served, post_head(served, "/api/fk", "\r\nTransfer-Encoding: chunked"),
            fmt::format("{:x}\r\n{}\r\n{:x}\r\n{}\r\n0\r\n\r\n", 10, body.substr(0, 10),
                        body.size() - 10, body.substr(10)));
    EXPECT_EQ(status_of(answer), 200) << answer;
  }
  expect_up(served);
}

// 3. A Content-Length that is negative, not a number or huge, or promises 40 MB that never come.
TEST(ServerHardening, BadContentLengthsAreAnsweredAtOnce) {
  const Served served;
  const auto start = Clock::now();
  for (const auto& [length, status] :
       std::vector<std::pair<std::string, int>>{{"-1", 400},
                                                {"1e3", 400},
                                                {"99999999999999999999999999", 400},
                                                {"18446744073709551615", 400},
                                                {"1000000000000000000", 413},
                                                {"41943040", 413}}) {
    const std::string answer =
        ask(served, post_head(served, "/api/plan", "\r\nContent-Length: " + length), "{", 3.0);
    EXPECT_EQ(status_of(answer), status) << length << ": " << answer.substr(0, 300);
  }
  // Both framings at once, and a transfer coding other than chunked.
  EXPECT_EQ(status_of(ask(
                served,
                post_head(served, "/api/fk", "\r\nContent-Length: 3\r\nTransfer-Encoding: chunked"),
                "{}\n", 3.0)),
            400);
  EXPECT_EQ(
      status_of(ask(served, post_head(served, "/api/fk", "\r\nTransfer-Encoding: gzip, chunked"),
                    "", 3.0)),
      400);
  // No framing at all: a POST must say how long its body is.
  EXPECT_EQ(status_of(ask(served, post_head(served, "/api/fk", ""), "{}", 3.0)), 411);
  // None of them waited for a body.
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - start).count(), 3.0);
  expect_up(served);
}

// 4. `"recording": true` made the library open ./true, and 123 ./123.
TEST(ServerHardening, NoFileNameIsBuiltFromARequest) {
  const Served served;
  auto client = served.client(std::chrono::seconds(10));
  for (const json& recording : {json(true), json(123), json(nullptr), json::array({1, 2})}) {
    const json program = {{"machine", "exact"}, {"method", "teach_in"}, {"recording", recording}};
    const auto result =
        client.Post("/api/plan", json{{"program", program}}.dump(), "application/json");
    ASSERT_TRUE(result);
    EXPECT_EQ(result->status, 400) << recording;
    const json error = json::parse(result->body)["error"];
    EXPECT_EQ(error["key"], "program.recording");
    EXPECT_EQ(error["message"],
              fmt::format("program: recording: expected a map of columns, got {}; give the "
                          "recording inline, as {{t: [...], boom: [...], arm: [...], bucket: "
                          "[...]}}",
                          recording.type_name()));
  }
  // A machine that is no preset never reaches the library's lookup of preset files.
  const auto unknown = client.Post(
      "/api/fk", R"({"machine": "bagger", "cylinders": [1.2, 1.2, 1.2]})", "application/json");
  ASSERT_TRUE(unknown);
  EXPECT_EQ(unknown->status, 400);
  EXPECT_EQ(json::parse(unknown->body)["error"]["message"],
            "machine: unknown machine 'bagger' (the presets: exact, mid20t)");
  expect_up(served);
}

// 5. A page of another site could POST text/plain (a "simple" request, sent without asking).
TEST(ServerHardening, PostsMustBeJsonFromThisServersOwnPage) {
  const Served served;
  auto client = served.client(std::chrono::seconds(10));
  const std::string body = R"({"cylinders": [1.2, 1.2, 1.2]})";
  for (const char* type : {"text/plain", "application/x-www-form-urlencoded", "multipart/form-data",
                           "application/jsonx"}) {
    const auto result = client.Post("/api/fk", body, type);
    ASSERT_TRUE(result) << type;
    EXPECT_EQ(result->status, 415) << type;
    EXPECT_EQ(json::parse(result->body)["error"]["kind"], "unsupported");
  }
  const auto charset = client.Post("/api/fk", body, "application/json; charset=utf-8");
  ASSERT_TRUE(charset);
  EXPECT_EQ(charset->status, 200);

  const auto with = [&](const HttpHeaders& headers) {
    const auto result = client.Post("/api/fk", headers, body, "application/json");
    return result ? result->status : 0;
  };
  const std::string self = fmt::format("http://127.0.0.1:{}", served.port());
  EXPECT_EQ(with({{"Origin", self}}), 200);
  EXPECT_EQ(with({{"Origin", fmt::format("http://localhost:{}", served.port())}}), 200);
  EXPECT_EQ(with({{"Origin", "http://evil.example"}}), 403);
  EXPECT_EQ(with({{"Origin", fmt::format("http://127.0.0.1:{}", served.port() + 1)}}), 403);
  EXPECT_EQ(with({{"Origin", "null"}}), 403);
  // DNS rebinding: another name that resolves here; and another port.
  for (const std::string& host :
       {fmt::format("evil.example:{}", served.port()), std::string("127.0.0.1"),
        fmt::format("127.0.0.2:{}", served.port()), fmt::format("127.0.0.1:{}x", served.port())}) {
    const std::string answer =
        ask(served, fmt::format("GET /api/machines HTTP/1.1\r\nHost: {}", host));
    EXPECT_EQ(status_of(answer), 403) << host;
  }
  EXPECT_EQ(status_of(ask(served, "GET /api/machines HTTP/1.1")), 403);
  EXPECT_EQ(status_of(ask(served, fmt::format("GET /api/machines HTTP/1.1\r\nHost: localhost:{}",
                                              served.port()))),
            200);
  expect_up(served);
}

// 6. Sixteen connections each sending a header line every few seconds kept the server
// unreachable: the old server's (cpp-httplib's) timeout was per read.
TEST(ServerHardening, SlowClientsAreDroppedAtTheirDeadlineAndOthersServed) {
  exmo::app::ServerOptions options;
  options.socket_timeout = std::chrono::seconds(2);
  const Served served(options);
  constexpr int slow = 16;
  std::vector<std::unique_ptr<Raw>> clients;
  for (int k = 0; k < slow; ++k) {
    clients.push_back(std::make_unique<Raw>(served.port()));
    ASSERT_TRUE(clients.back()->connected());
    ASSERT_TRUE(clients.back()->send_all(
        fmt::format("GET /api/machines HTTP/1.1\r\nHost: {}\r\n", host_of(served))));
  }
  const auto start = Clock::now();
  // While they trickle, one header line each every 0.5 s (inside the 2 s per-read timeout the
  // server used to have), others are served at once; each slow one is dropped at its deadline.
  std::vector<bool> dropped(slow, false);
  int rounds = 0;
  for (; rounds < 10; ++rounds) {
    expect_up(served);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    for (int k = 0; k < slow; ++k) {
      if (dropped[k]) continue;
      if (clients[k]->answers_within(0.0)) {
        dropped[k] = true;
        continue;
      }
      clients[k]->send_all(fmt::format("X-Slow-{}: {}\r\n", rounds, k), 0.2);
    }
    if (std::count(dropped.begin(), dropped.end(), true) == slow) break;
  }
  const double waited = std::chrono::duration<double>(Clock::now() - start).count();
  EXPECT_EQ(std::count(dropped.begin(), dropped.end(), true), slow);
  EXPECT_LT(waited, 4.5);
  expect_up(served);
}

// 6. One client address holds at most so many connections, and all clients together so many.
// Connections whose requests are under way are never closed for another: past a cap, a new one
// is refused at once with 503 and Retry-After instead of waiting.
TEST(ServerHardening, ConnectionsAreBoundedPerClientAndInAll) {
  for (const auto& [per_client, total] : {std::pair{3, 100}, std::pair{100, 3}}) {
    exmo::app::ServerOptions options;
    options.socket_timeout = std::chrono::seconds(3);
    options.max_connections_per_client = per_client;
    options.max_connections = total;
    const Served served(options);
    // Three requests whose bodies are still arriving.
    std::vector<std::unique_ptr<Raw>> busy;
    for (int k = 0; k < 3; ++k) {
      busy.push_back(std::make_unique<Raw>(served.port()));
      ASSERT_TRUE(busy.back()->connected());
      ASSERT_TRUE(busy.back()->send_all(post_head(served, "/api/fk", "\r\nContent-Length: 100") +
                                        "\r\n\r\n{"));
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    const auto start = Clock::now();
    const std::string refused = ask(
        served, fmt::format("GET /api/machines HTTP/1.1\r\nHost: {}", host_of(served)), "", 2.0);
    EXPECT_EQ(status_of(refused), 503) << refused;
    EXPECT_NE(refused.find("\r\nRetry-After: 1\r\n"), std::string::npos) << refused;
    EXPECT_EQ(error_in(refused)["message"],
              fmt::format("too many connections (at most {} in all, {} from one address); try "
                          "again",
                          total, per_client));
    EXPECT_LT(std::chrono::duration<double>(Clock::now() - start).count(), 1.0);
    busy.clear();
    // Their slots are free again once they close.
    bool served_again = false;
    for (int attempt = 0; attempt < 20 && !served_again; ++attempt) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      auto client = served.client(std::chrono::seconds(10));
      const auto list = client.Get("/api/machines");
      served_again = list && list->status == 200;
    }
    EXPECT_TRUE(served_again);
  }
}

// Issue 27: 32 half-open connections from one address turned away every other client of that
// address, and 64 from 2-4 other addresses turned away 127.0.0.1. Now idle and slow connections
// (nothing sent, or a request line and headers trickling in) give way to new ones: the oldest
// waiting connection of the same address is closed, or at the total cap one of the address
// holding the most. The caps here are small (8 per address, 32 in all) so that 16 connections
// each from 127.0.0.2-.5, half idle and half slow, are four times the total.
TEST(ServerHardening, IdleAndSlowClientsOfOtherAddressesLockOutNoOne) {
  exmo::app::ServerOptions options;
  options.max_connections_per_client = 8;
  options.max_connections = 32;
  const Served served(options);
  std::vector<std::unique_ptr<Raw>> held;
  for (const char* from : {"127.0.0.2", "127.0.0.3", "127.0.0.4", "127.0.0.5"}) {
    for (int k = 0; k < 16; ++k) {
      held.push_back(std::make_unique<Raw>(served.port(), from));
      ASSERT_TRUE(held.back()->connected()) << from;
      if (k % 2 == 1) {
        ASSERT_TRUE(held.back()->send_all(
            fmt::format("GET /api/machines HTTP/1.1\r\nHost: {}\r\n", host_of(served))));
      }
    }
  }
  // Each address keeps its 8 newest: the server closed the other 32 at once.
  const auto start = Clock::now();
  int closed = 0;
  while (closed < 32 && Clock::now() - start < std::chrono::seconds(3)) {
    closed = 0;
    for (const auto& raw : held) closed += raw->closed_within(0.0) ? 1 : 0;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(closed, 32);
  // 127.0.0.1 is served at once, though all 32 places are taken, and so is 127.0.0.2 itself,
  // though it holds its 8.
  expect_up(served);
  const std::string again =
      ask(served, fmt::format("GET /api/machines HTTP/1.1\r\nHost: {}", host_of(served)), "", 2.0);
  EXPECT_EQ(status_of(again), 200) << again;
  {
    Raw own(served.port(), "127.0.0.2");
    ASSERT_TRUE(own.connected());
    ASSERT_TRUE(own.send_all(
        fmt::format("GET /api/machines HTTP/1.1\r\nHost: {}\r\n\r\n", host_of(served))));
    EXPECT_EQ(status_of(own.receive(2.0)), 200);
  }
  // Opened again and again, they lock out no one either.
  for (int wave = 0; wave < 3; ++wave) {
    for (int k = 0; k < 16; ++k) {
      held[static_cast<std::size_t>(k)] = std::make_unique<Raw>(served.port(), "127.0.0.3");
    }
    expect_up(served);
  }
}

// Issue 27: the server accepted a duplicate Host, an empty Origin, and a NUL byte (and whatever
// followed it) after the JSON body.
TEST(ServerHardening, ADuplicateHostAnEmptyOriginAndTrailingBytesAreRefused) {
  const Served served;
  const std::string fk = R"({"cylinders": [1.2, 1.2, 1.2]})";
  const auto post = [&](const std::string& extra, const std::string& body) {
    return ask(
        served,
        post_head(served, "/api/fk", fmt::format("{}\r\nContent-Length: {}", extra, body.size())),
        body);
  };
  EXPECT_EQ(status_of(post("", fk)), 200);
  const std::string twice = post(fmt::format("\r\nHost: {}", host_of(served)), fk);
  EXPECT_EQ(status_of(twice), 400) << twice;
  EXPECT_EQ(error_in(twice)["message"], "Host: given more than once");
  // Another name beside this server's: a proxy in front might have read either.
  const std::string other = post("\r\nHost: evil.example", fk);
  EXPECT_EQ(status_of(other), 400) << other;
  const std::string empty_origin = post("\r\nOrigin: ", fk);
  EXPECT_EQ(status_of(empty_origin), 403) << empty_origin;
  EXPECT_EQ(error_in(empty_origin)["message"], "Origin '': this server answers only its own page");

  const std::string nul = post("", fk + std::string(1, '\0') + "garbage");
  EXPECT_EQ(status_of(nul), 400) << nul;
  EXPECT_EQ(error_in(nul)["message"],
            fmt::format("request body: a NUL byte at byte {}, with 7 more bytes after it; send the "
                        "JSON text alone",
                        fk.size()));
  EXPECT_EQ(error_in(nul)["kind"], "syntax");
  const std::string text_after = post("", fk + " x");
  EXPECT_EQ(status_of(text_after), 400) << text_after;
  EXPECT_NE(error_in(text_after)["message"].get<std::string>().find("malformed JSON"),
            std::string::npos);
  // Bytes past the Content-Length are the next request: not HTTP, refused, and the connection
  // closed.
  Raw raw(served.port());
  ASSERT_TRUE(raw.connected());
  ASSERT_TRUE(
      raw.send_all(post_head(served, "/api/fk", fmt::format("\r\nContent-Length: {}", fk.size())) +
                   "\r\n\r\n" + fk + "\x01\x02 junk\r\n\r\n"));
  std::string both = raw.receive(3.0);
  for (int k = 0; k < 4 && both.find("HTTP/1.1 400 ") == std::string::npos; ++k) {
    both += raw.receive(1.0);
  }
  EXPECT_EQ(status_of(both), 200) << both;
  const auto second = both.find("HTTP/1.1 400 ");
  ASSERT_NE(second, std::string::npos) << both;
  EXPECT_EQ(error_in(both.substr(second))["message"],
            "request: not readable as HTTP/1.1 (bad method)");
  EXPECT_TRUE(raw.closed_within(2.0));
  expect_up(served);
}

// Issue 27: the 414 read " : HTTP status 414".
TEST(ServerHardening, ALongRequestLineIsA414NamingTheLimit) {
  const Served served;
  const std::string answer = ask(served, "GET /" + std::string(70000, 'a') + " HTTP/1.1", "", 5.0);
  EXPECT_EQ(status_of(answer), 414) << answer.substr(0, 300);
  EXPECT_EQ(error_in(answer)["message"],
            "request line: longer than the server's limit of 65536 bytes");
  EXPECT_EQ(error_in(answer)["kind"], "limit");
  const std::string headers = ask(served,
                                  fmt::format("GET / HTTP/1.1\r\nHost: {}\r\nX-Long: {}",
                                              host_of(served), std::string(70000, 'a')),
                                  "", 5.0);
  EXPECT_EQ(status_of(headers), 431) << headers.substr(0, 300);
  EXPECT_EQ(error_in(headers)["message"],
            "request line and headers: longer than the server's limit of 65536 bytes");
  expect_up(served);
}

//! Options for 16 heavy requests and 32 slow clients at once, all from 127.0.0.1.
exmo::app::ServerOptions crowded() {
  exmo::app::ServerOptions options;
  options.max_connections = 64;
  options.max_connections_per_client = 64;
  return options;
}

//! 32 connections that each sent a request line and a header to `path`, and nothing more.
std::vector<std::unique_ptr<Raw>> slow_clients(const Served& served, const char* path) {
  std::vector<std::unique_ptr<Raw>> slow;
  for (int k = 0; k < 32; ++k) {
    slow.push_back(std::make_unique<Raw>(served.port()));
    EXPECT_TRUE(slow.back()->connected());
    EXPECT_TRUE(slow.back()->send_all(
        fmt::format("POST {} HTTP/1.1\r\nHost: {}\r\n", path, host_of(served))));
  }
  return slow;
}

//! A PTP2 motion of `seconds` at 10 ms, as a plan or simulate body.
std::string long_motion(double seconds) {
  return json{{"program",
               {{"machine", "exact"},
                {"method", "ptp2"},
                {"space", "cylinders"},
                {"points", {{1.0, 1.2, 1.0}, {1.1, 1.3, 1.05}}},
                {"timing", {{"mode", "proportional"}, {"total_time", seconds}}}}}}
      .dump();
}

//! kB of this process's memory (the server runs in it), from /proc/self/status: `field` VmRSS
//! (resident now) or VmHWM (the peak of resident memory).
long status_kilobytes(const std::string& field = "VmRSS") {
  std::ifstream status("/proc/self/status");
  std::string line;
  while (std::getline(status, line)) {
    if (line.rfind(field + ":", 0) == 0) return std::stol(line.substr(field.size() + 1));
  }
  ADD_FAILURE() << "no " << field << " in /proc/self/status";
  return 0;
}
long resident_kilobytes() { return status_kilobytes(); }

// The reproducers over and over, at the server's default limits: chunked bodies that would go on
// for 8 MiB, bodies nested 100,000 deep, plans of 36,000 s. Before, one 500 MB chunked body
// grew the server to 1.08 GB and one 36,000 s plan took 1 GB; now what a request may hold is
// bounded, so 20 rounds of them grow the process by far less than one of those did. (It does
// grow: the allocator keeps what the worker threads freed, about 40 MB over 20 rounds and
// 54 MB over 60 on this machine, not in proportion to what the requests send.)
TEST(ServerHardening, MemoryStaysBoundedUnderTheReproducers) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer's quarantine holds freed memory, so resident memory says "
                  "nothing of what the server keeps";
#endif
  const Served served;
  const std::string chunk = fmt::format("{:x}\r\n{}\r\n", 4096, std::string(4096, ' '));
  const std::string deep = "{\"program\": " + std::string(100000, '[');
  const std::string huge_plan = long_motion(36000);
  const long before = resident_kilobytes();
  for (int round = 0; round < 20; ++round) {
    {
      Raw raw(served.port());
      ASSERT_TRUE(raw.connected());
      ASSERT_TRUE(raw.send_all(post_head(served, "/api/plan", "\r\nTransfer-Encoding: chunked") +
                               "\r\n\r\n"));
      for (int sent = 0; sent < 2048 && !raw.answers_within(0.0); ++sent) {
        if (!raw.send_all(chunk, 1.0)) break;  // the server stopped reading
      }
      EXPECT_EQ(status_of(raw.receive(5.0)), 413) << "round " << round;
    }
    auto client = served.client();
    const auto nested = client.Post("/api/plan", deep, "application/json");
    ASSERT_TRUE(nested);
    EXPECT_EQ(nested->status, 400) << "round " << round;
    const auto planned = client.Post("/api/plan", huge_plan, "application/json");
    ASSERT_TRUE(planned);
    EXPECT_EQ(planned->status, 422) << "round " << round << ": " << planned->body.substr(0, 200);
  }
  const long grown = resident_kilobytes() - before;
  std::cout << "resident memory grew by " << grown << " kB over 20 rounds\n";
  EXPECT_LT(grown, 128 * 1024) << "kB";
  expect_up(served);
}

// 7. Heavy requests take turns (worker_threads of them at once); the light routes take none, so
// 16 plans running and 32 slow clients at once leave GET /api/machines answered within 2 s.
TEST(ServerHardening, HeavyRequestsAndSlowClientsLeaveTheMachineListAnswered) {
  const Served served(crowded());
  auto slow = slow_clients(served, "/api/plan");
  // 600 s at 10 ms: 60,001 set points, planned and sent as text, over and over for 3 s.
  const std::string heavy = long_motion(600);
  std::atomic<int> answered{0}, running{0};
  std::atomic<bool> done{false};
  std::vector<std::thread> planners;
  for (int k = 0; k < 16; ++k) {
    planners.emplace_back([&] {
      auto client = served.client();
      while (!done) {
        ++running;
        const auto result = client.Post("/api/plan", heavy, "application/json");
        --running;
        if (result && result->status == 200) ++answered;
      }
    });
  }
  const auto start = Clock::now();
  while (running < 16 && Clock::now() - start < std::chrono::seconds(5)) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  for (int round = 0; round < 3; ++round) {
    expect_up(served);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
  }
  const int in_flight = running;
  done = true;
  for (auto& planner : planners) planner.join();
  EXPECT_GE(in_flight, 8) << "the heavy requests were not running meanwhile";
  EXPECT_GT(answered.load(), 0);
  slow.clear();
  expect_up(served);
}

// 8. Each heavy request stops at its CPU deadline, answered 422 naming it, while 32 slow clients
// hold connections and GET /api/machines is answered within 2 s throughout.
TEST(ServerHardening, HeavyRequestsStopAtTheirCpuDeadlineAndTheMachineListIsAnswered) {
  exmo::app::ServerOptions options = crowded();
  options.request_cpu_time = std::chrono::milliseconds(20);
  const Served served(options);
  auto slow = slow_clients(served, "/api/simulate");
  // 900 s at 10 ms through the closed loop: about 0.1 s of CPU time each (the closed loop alone
  // runs at about 13,000 times real time, docs/performance.md), past a deadline of 0.02 s.
  const std::string heavy = long_motion(900);
  std::vector<std::optional<HttpResult>> results(16);
  std::atomic<int> finished{0};
  std::vector<std::thread> heavies;
  for (auto& result : results) {
    heavies.emplace_back([&] {
      result = served.client().Post("/api/simulate", heavy, "application/json");
      ++finished;
    });
  }
  const auto start = Clock::now();
  int rounds = 0;
  while (finished < 16 && Clock::now() - start < std::chrono::seconds(100)) {
    expect_up(served);
    ++rounds;
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
  }
  for (auto& thread : heavies) thread.join();
  EXPECT_GE(rounds, 1) << "the machine list was not asked for while the heavy requests ran";
  for (const auto& result : results) {
    ASSERT_TRUE(result && *result)
        << "a heavy request got no answer: " << (result ? result->error() : "not sent");
    EXPECT_EQ((*result)->status, 422) << (*result)->body;
    const json error = json::parse((*result)->body)["error"];
    EXPECT_EQ(error["message"],
              "request: stopped at the server's deadline of 0.02 s of CPU time per request; "
              "`exmo plan`, `exmo simulate` and `exmo teach` have none");
    EXPECT_EQ(error["kind"], "limit");
  }
  slow.clear();
  expect_up(served);
}

// Issue 27: heavy requests take one of a bounded number of workers, or wait in a bounded queue;
// past both, they are answered 503 with Retry-After at once, and the light routes still answer.
TEST(ServerHardening, AFullWorkerPoolIsA503WithRetryAfter) {
  exmo::app::ServerOptions options;
  options.worker_threads = 1;
  options.max_queued = 1;
  options.request_cpu_time = std::chrono::seconds(60);  // a sanitized build finishes, too
  const Served served(options);
  // 1,200 s through the closed loop at 10 ms: some 0.1 s of CPU time each, while the six
  // requests arrive within a few milliseconds.
  const std::string heavy = long_motion(1200);
  std::vector<std::unique_ptr<Raw>> sent;
  for (int k = 0; k < 6; ++k) {
    sent.push_back(std::make_unique<Raw>(served.port()));
    ASSERT_TRUE(sent.back()->connected());
    ASSERT_TRUE(sent.back()->send_all(
        post_head(served, "/api/simulate", fmt::format("\r\nContent-Length: {}", heavy.size())) +
        "\r\n\r\n" + heavy));
  }
  expect_up(served);
  int answered = 0, busy = 0;
  for (const auto& raw : sent) {
    const std::string answer = raw->receive(60.0);
    const int status = status_of(answer);
    EXPECT_TRUE(status == 200 || status == 503) << answer.substr(0, 300);
    if (status == 200) ++answered;
    if (status != 503) continue;
    ++busy;
    EXPECT_NE(answer.find("\r\nRetry-After: 1\r\n"), std::string::npos) << answer;
    EXPECT_EQ(error_in(answer)["message"],
              "server busy: 2 requests are being answered or waiting, the most it takes; try "
              "again");
    EXPECT_EQ(error_in(answer)["kind"], "limit");
  }
  EXPECT_GE(answered, 2);
  EXPECT_GE(busy, 1);
  EXPECT_EQ(answered + busy, 6);
}

//! The lines of a chunked answer to `body` posted to `path`, counted as they arrive and not kept
//! (so that the process's memory is the server's, not this client's); -1 when it is not a
//! complete chunked 200.
long streamed_lines(const Served& served, const std::string& path, const std::string& body) {
  Raw raw(served.port());
  if (!raw.send_all(post_head(served, path, fmt::format("\r\nContent-Length: {}", body.size())) +
                        "\r\n\r\n" + body,
                    10.0)) {
    return -1;
  }
  std::string pending;
  const auto more = [&] {
    const std::string got = raw.some(1 << 16, 60.0);
    pending += got;
    return !got.empty();
  };
  while (pending.find("\r\n\r\n") == std::string::npos) {
    if (!more()) return -1;
  }
  const auto head_end = pending.find("\r\n\r\n");
  if (status_of(pending) != 200 ||
      pending.substr(0, head_end).find("Transfer-Encoding: chunked") == std::string::npos) {
    return -1;
  }
  pending.erase(0, head_end + 4);
  long lines = 0;
  while (true) {
    while (pending.find("\r\n") == std::string::npos) {
      if (!more()) return -1;
    }
    const std::size_t size = std::stoul(pending, nullptr, 16);
    pending.erase(0, pending.find("\r\n") + 2);
    while (pending.size() < size + 2) {
      if (!more()) return -1;
    }
    lines += std::count(pending.begin(), pending.begin() + static_cast<long>(size), '\n');
    pending.erase(0, size + 2);
    if (size == 0) return lines;
  }
}

//! Plans of 3,500 s and simulations of 3,000 s at 10 ms (the heaviest of issue 27's probe),
//! `count` of them at once from as many clients, and each set-point table of `tables` plans
//! streamed as CSV meanwhile; what went wrong, or nothing.
std::string heavy_requests(const Served& served, int count, int tables) {
  const std::string plan = long_motion(3500), simulation = long_motion(3000);
  std::vector<std::string> failures(static_cast<std::size_t>(count + tables));
  std::vector<std::thread> clients;
  for (int k = 0; k < count + tables; ++k) {
    clients.emplace_back([&, k] {
      std::string& failed = failures[static_cast<std::size_t>(k)];
      if (k >= count) {
        const long lines = streamed_lines(served, "/api/plan/setpoints.csv", plan);
        if (lines != 350002) {
          failed =
              fmt::format("setpoints.csv: {} lines, not the 350,001 rows and the header", lines);
        }
        return;
      }
      auto client = served.client();
      const std::string path = k % 2 == 0 ? "/api/plan" : "/api/simulate";
      const auto result = client.Post(path, k % 2 == 0 ? plan : simulation, "application/json");
      if (!result) {
        failed = path + ": no answer: " + result.error();
      } else if (result->status != 200) {
        failed = fmt::format("{}: {}: {}", path, result->status, result->body.substr(0, 300));
      } else if (result->body.size() > (4u << 20)) {
        failed = fmt::format(
            "{}: an answer of {} bytes, more than the 4 MiB expected for 2,000 "
            "instants",
            path, result->body.size());
      }
    });
  }
  for (auto& thread : clients) thread.join();
  std::string all;
  for (const auto& failed : failures) all += failed.empty() ? "" : failed + "\n";
  return all;
}

// Issue 27: 16 heavy requests at once took the server to 4.32 GB, and one answer was 222 MB of
// JSON. Now an answer carries the charts at 2,000 instants at most, and a table is streamed as
// CSV; the process's peak resident memory (the server runs in it) stays under 1 GB.
TEST(ServerHardening, SixteenHeavyRequestsInFlightStayUnderOneGigabyte) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer's quarantine and shadow memory say nothing of the server's";
#endif
  exmo::app::ServerOptions options;
  options.request_cpu_time = std::chrono::seconds(60);  // slow machines finish, too
  options.worker_threads = 4;  // the most by default, whatever this machine's cores
  const Served served(options);
  EXPECT_EQ(heavy_requests(served, 16, 2), "");
  const long peak = status_kilobytes("VmHWM");
  std::cout << "peak resident memory " << peak / 1024 << " MB with 16 heavy requests\n";
  EXPECT_LT(peak, 1024 * 1024) << "kB";
  expect_up(served);
}

// The long run behind the `slow` label (ctest -L slow), skipped otherwise: 32 heavy requests at
// once, eight times over, with four tables streamed each time.
TEST(ServerStress, RoundsOfThirtyTwoHeavyRequestsStayUnderOneGigabyte) {
  if (std::getenv("EXMO_STRESS") == nullptr) GTEST_SKIP() << "set EXMO_STRESS=1 (ctest -L slow)";
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "AddressSanitizer's quarantine and shadow memory say nothing of the server's";
#endif
  exmo::app::ServerOptions options;
  options.request_cpu_time = std::chrono::seconds(60);
  options.worker_threads = 4;
  const Served served(options);
  for (int round = 0; round < 8; ++round) {
    EXPECT_EQ(heavy_requests(served, 32, 4), "") << "round " << round;
    const long peak = status_kilobytes("VmHWM");
    std::cout << "round " << round << ": peak resident memory " << peak / 1024 << " MB, now "
              << resident_kilobytes() / 1024 << " MB\n";
    EXPECT_LT(peak, 1024 * 1024) << "kB, round " << round;
  }
  expect_up(served);
}

}  // namespace
