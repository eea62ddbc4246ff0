// A body for one of the server's POST routes, the first byte choosing the route: read as the
// server reads it (parse_body), then answered. A route may refuse with an HttpError (its 4xx)
// or an input error, as the server does.
#include "exmo/exmo.hpp"
#include "fuzz_input.hpp"
#include "server_request.hpp"
#include "server_routes.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  const int route = data[0] % 6;
  const std::string body = exmo::fuzz::text_of(data + 1, size - 1);
  constexpr std::size_t max_samples{20000};  // smaller than the server's, for speed
  exmo::fuzz::expect_only_input_errors([&] {
    try {
      const nlohmann::json request = exmo::app::parse_body(body);
      nlohmann::json answer;
      switch (route) {
        case 0:
          answer = exmo::app::fk_answer(request);
          break;
        case 1:
          answer = exmo::app::ik_answer(request);
          break;
        case 2:
          answer = exmo::app::reach_answer(request);
          break;
        case 3:
          answer = exmo::app::teach_answer(request);
          break;
        case 4:
          answer = exmo::app::plan_answer(request, max_samples);
          break;
        default:
          answer = exmo::app::simulate_answer(request, max_samples);
          break;
      }
      exmo::app::json_text(answer);
    } catch (const exmo::app::HttpError&) {
      // the route's own 4xx, as the server answers it
    }
  });
  return 0;
}
