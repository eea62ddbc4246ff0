// Every PTP2 interpolation and timing mode planned at sample times from 1 ms up to the largest
// allowed passes the validator; a coarser one is refused with the largest allowed named; the
// acceleration columns are the accelerations the validator holds to the limits.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "exmo/exmo.hpp"

namespace {

// Nodes of `exact` inside the strokes, every cylinder turning at least once.
constexpr const char* nodes =
    "[[1.05, 1.25, 1.00], [1.20, 1.40, 1.10], [1.10, 1.30, 1.20], [1.25, 1.20, 1.05]]";

struct Case {
  std::string interpolation;
  std::string timing;
};

std::vector<Case> cases() {
  std::vector<Case> all;
  for (const char* interpolation : {"linear", "blend", "cubic"}) {
    // Not cylinder_speed: it ignores the pump by definition, and on `exact` any cylinder
    // extending at its speed limit draws more than the pump gives, which the validator refuses.
    for (const char* timing :
         {"{mode: time_optimal}", "{mode: trapezoid}", "{mode: trapezoid, total_time: 30 s}"}) {
      all.push_back({interpolation, timing});
    }
  }
  // Conventional on the smooth paths (a linear one stops at its corners, where its speeds are
  // what the pipeline brakes from).
  for (const char* interpolation : {"blend", "cubic"}) {
    all.push_back(
        {interpolation, "{mode: conventional, total_time: 40 s, speeds: [0, 0.05, 0.05, 0]}"});
  }
  all.push_back({"linear", "{mode: pump}"});
  all.push_back({"cubic", "{mode: proportional, total_time: 40 s}"});
  return all;
}

exmo::Program program(const Case& c, const std::string& sample_time) {
  return exmo::parse_program(
      fmt::format("machine: exact\nsample_time: {}\nmethod: ptp2\nspace: cylinders\npoints: {}\n"
                  "interpolation: {}\ntiming: {}\n",
                  sample_time, nodes, c.interpolation, c.timing),
      ".");
}

std::string label(const Case& c, const std::string& sample_time) {
  return c.interpolation + " " + c.timing + " at " + sample_time;
}

TEST(SampleTime, EveryModePassesTheValidatorFrom1MsTo50Ms) {
  for (const Case& c : cases()) {
    for (const std::string sample_time : {"1 ms", "10 ms", "50 ms"}) {
      try {
        const exmo::Plan plan = exmo::plan(program(c, sample_time));
        EXPECT_FALSE(plan.table.rows.empty()) << label(c, sample_time);
      } catch (const exmo::Error& error) {
        ADD_FAILURE() << label(c, sample_time) << ": " << error.what();
      }
    }
  }
}

TEST(SampleTime, AccelerationColumnsAreWhatTheValidatorChecks) {
  const exmo::Machine machine = exmo::load_machine("exact");
  const exmo::CylinderLimits limits = exmo::CylinderLimits::from(machine);
  for (const Case& c : cases()) {
    const exmo::Plan plan = exmo::plan(program(c, "10 ms"));
    const exmo::SetPointTable& table = plan.table;
    exmo::Vec3 before = exmo::Vec3::Zero();
    for (std::size_t k = 0; k < table.rows.size(); ++k) {
      const exmo::SetPoint& row = table.rows[k];
      const exmo::Vec3 change = (row.cylinder_rates - before) / table.sample_time;
      EXPECT_LT((row.cylinder_accelerations - change).cwiseAbs().maxCoeff(), 1e-9)
          << label(c, "10 ms") << ", row " << k;
      for (int i = 0; i < 3; ++i) {
        EXPECT_LE(std::abs(row.cylinder_accelerations[i]),
                  limits.max_acceleration[i] * (1.0 + exmo::validation_tolerance))
            << label(c, "10 ms") << ", row " << k;
      }
      before = row.cylinder_rates;
    }
  }
}

TEST(SampleTime, TooCoarseIsRefusedNamingTheLargestAllowed) {
  const Case c{"linear", "{mode: time_optimal}"};
  std::string message;
  try {
    // Stopping at every node (node_tolerance 0), the shortest move between rests is one segment.
    exmo::Program stopping = program(c, "1 s");
    stopping.ptp2().node_tolerance = 0.0;
    exmo::plan(stopping);
  } catch (const exmo::Error& error) {
    message = error.what();
  }
  EXPECT_NE(message.find("sample_time 1 s is too coarse for this motion"), std::string::npos)
      << message;
  const std::string named = "the largest sample_time allowed is ";
  const std::size_t at = message.find(named);
  ASSERT_NE(at, std::string::npos) << message;
  const double largest = std::stod(message.substr(at + named.size()));
  EXPECT_GT(largest, 0.01);
  EXPECT_LT(largest, 1.0);
  // The largest allowed is accepted, and its table passes the validator.
  EXPECT_NO_THROW(exmo::plan(program(c, fmt::format("{} s", largest))));
}

}  // namespace
