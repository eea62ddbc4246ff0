#include <fmt/format.h>
#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <numbers>
#include <random>

#include "exmo/exmo.hpp"

namespace {

exmo::Program ptp1_program(std::vector<exmo::Ptp1Node> nodes, double total_time) {
  exmo::Program program;
  program.method = exmo::Ptp1Program{};
  program.machine = exmo::load_machine("exact");
  program.limits = program.machine.hydraulics;
  program.ptp1().points = std::move(nodes);
  program.ptp1().total_time = total_time;
  return program;
}

std::string load_error(const std::string& points, const std::string& total_time = "16 s") {
  try {
    exmo::parse_program(
        "machine: exact\nmethod: ptp1\ntotal_time: " + total_time + "\npoints:\n" + points,
        EXMO_SOURCE_DIR, "p.yaml");
  } catch (const exmo::ProgramError& error) {
    return error.what();
  }
  return "(no error)";
}

constexpr double pi = std::numbers::pi;

TEST(Ptp1, TimeIsDividedByTheConventionalSpeeds) {
  // A 1 m horizontal cut at y = −1.1 from x = 2.4 with a middle node, speeds 0.1, 0.2, 0.1. Ramps
  // from and to rest take 10% of the end segments (0.05 m). Grid 0, 0.05, 0.5, 0.95, 1.0 with ṡ 0,
  // 0.1, 0.2, 0.1, 0 gives 2Δ/(ṡa + ṡb) = 1 + 3 + 3 + 1 = 8 s; total_time 16 s halves every speed,
  // so the middle node is reached at t = 8 s at 0.1 m/s.
  const double phi = pi + 0.9;  // heading π (towards the machine), cutting angle 0.9
  const auto plan = exmo::plan(ptp1_program(
      {{2.4, -1.1, 0.1, pi, 0.9}, {1.9, -1.1, 0.2, pi, 0.9}, {1.4, -1.1, 0.1, pi, 0.9}}, 16.0));
  EXPECT_NEAR(plan.summary.duration, 16.0, 1e-9);
  // The nodes are in line: no corner to round.
  EXPECT_EQ(plan.summary.path,
            "work-space polyline through 3 nodal points, 1.000 m, corners rounded within 1 mm of "
            "each node");
  EXPECT_TRUE(plan.summary.lowered_nodes.empty());
  const auto& rows = plan.table.rows;
  const auto& middle = rows[800];
  EXPECT_NEAR(middle.t, 8.0, 1e-12);
  EXPECT_NEAR(middle.tool.x, 1.9, 1e-9);
  EXPECT_NEAR(middle.tool.y, -1.1, 1e-9);
  const double speed =
      std::hypot(rows[801].tool.x - rows[799].tool.x, rows[801].tool.y - rows[799].tool.y) / 0.02;
  EXPECT_NEAR(speed, 0.1, 1e-4);
  // Where the tool moves in its programmed direction, the cutting angle held is the programmed one.
  EXPECT_NEAR(middle.cutting_angle, 0.9, 1e-9);
  EXPECT_NEAR(std::remainder(middle.tool.phi - phi, 2 * pi), 0.0, 1e-9);
  EXPECT_NEAR(plan.summary.tool_deviation_from_nodes.value(), 0.0, 1e-9);
  EXPECT_EQ(rows.front().cylinder_rates, exmo::Vec3::Zero());
  EXPECT_LT(rows.back().cylinder_rates.norm(), 1e-12);
}

TEST(Ptp1, TheFig1ExamplePlansAValidTable) {
  const auto program =
      exmo::load_program(std::string(EXMO_SOURCE_DIR) + "/examples/ptp1-fig1.yaml");
  const auto plan = exmo::plan(program);
  EXPECT_NEAR(plan.summary.duration, program.ptp1().total_time, 0.01);
  EXPECT_NO_THROW(exmo::validate(plan.table, program.machine, exmo::limits_of(program)));
  // The triangle closes: it ends where it starts.
  EXPECT_NEAR(plan.table.rows.back().tool.x, plan.table.rows.front().tool.x, 1e-9);
}

TEST(Ptp1Errors, OutOfReachNode) {
  EXPECT_EQ(load_error("  - {x: 5.0, y: 0.0, speed: 0.2, heading: 3.1416, cutting_angle: 0.3}\n"
                       "  - {x: 1.6, y: -1.1, speed: 0.2, heading: 3.1416, cutting_angle: 0.3}\n"),
            "p.yaml:5: points[0]: node 0 at (5, 0) m is out of reach: out of reach: the bucket pin "
            "would be 5.544207 m from the boom foot, and boom and arm reach only [1.000000, "
            "3.100000] m");
}

TEST(Ptp1Errors, CuttingAngleTheBucketCannotTakeNamesTheNearestFeasible) {
  const std::string error = load_error(
      "  - {x: 2.6, y: -0.3, speed: 0.2, heading: -2.1, cutting_angle: 2.5}\n"
      "  - {x: 1.6, y: -1.1, speed: 0.2, heading: 3.1416, cutting_angle: 0.3}\n");
  EXPECT_EQ(error.rfind("p.yaml:5: points[0].cutting_angle: node 0: the bucket cannot take cutting "
                        "angle 2.5000 rad at (2.6, -0.3) m (",
                        0),
            0u)
      << error;
  const auto at = error.find("the nearest feasible cutting angle there is ");
  ASSERT_NE(at, std::string::npos) << error;
  // That nearest angle is reachable, and a little beyond it is not.
  const double nearest = std::stod(error.substr(at + 44));
  const exmo::Kinematics kinematics(exmo::load_machine("exact"));
  exmo::Vec3 joints;
  EXPECT_TRUE(
      kinematics
          .joints_from_tool({2.6, -0.3, -2.1 + nearest - 1e-4 * (nearest < 2.5 ? 1 : -1)}, joints)
          .ok());
  EXPECT_FALSE(kinematics.joints_from_tool({2.6, -0.3, -2.1 + 2.5}, joints).ok());
}

TEST(Ptp1Errors, NonPositiveSpeed) {
  EXPECT_EQ(load_error("  - {x: 2.6, y: -1.1, speed: 0, heading: 3.1416, cutting_angle: 0.3}\n"
                       "  - {x: 1.6, y: -1.1, speed: 0.2, heading: 3.1416, cutting_angle: 0.3}\n"),
            "p.yaml:5: points[0].speed: node 0: the conventional speed must be positive, got 0 m/s "
            "(the tool starts and ends at rest by itself)");
}

TEST(Ptp1Errors, TotalTimeTooShortNamesTheMinimum) {
  auto program = ptp1_program({{2.4, -1.1, 0.1, pi, 0.9}, {1.4, -1.1, 0.1, pi, 0.9}}, 0.5);
  try {
    exmo::plan(program);
    FAIL();
  } catch (const exmo::PlanError& error) {
    const std::string message = error.what();
    const std::string prefix =
        "total_time 0.500 s is shorter than the limits allow for the programmed conventional "
        "speeds: the minimum feasible time is ";
    ASSERT_EQ(message.rfind(prefix, 0), 0u) << message;
    EXPECT_EQ(error.key(), "total_time");
    ASSERT_TRUE(error.context().limit);
    EXPECT_EQ(message.substr(prefix.size()), fmt::format("{:.3f} s", *error.context().limit));
    program.ptp1().total_time = *error.context().limit;
    EXPECT_NO_THROW(exmo::plan(program));
  }
}

// Whether a table passes is not monotonic in the total time: on the Fig. 1 example 21.863 s
// plans, below the minimum the search finds (21.864 s), and 22.491 s above it does not. The
// refusal of such a time says so instead of calling it shorter than the minimum.
TEST(Ptp1Errors, ATimeAboveTheMinimumThatBreaksALimitSaysSo) {
  auto program = exmo::load_program(std::string(EXMO_SOURCE_DIR) + "/examples/ptp1-fig1.yaml");
  program.ptp1().total_time = 21.863;
  EXPECT_NO_THROW(exmo::plan(program));
  program.ptp1().total_time = 22.491;
  try {
    exmo::plan(program);
    FAIL() << "22.491 s planned";
  } catch (const exmo::PlanError& error) {
    EXPECT_EQ(std::string(error.what()),
              "total_time 22.491 s breaks the limits for the programmed conventional speeds and "
              "the corners where its samples fall, though the minimum feasible time, 21.864 s, "
              "is shorter");
    EXPECT_EQ(error.key(), "total_time");
  }
}

TEST(Ptp1Errors, ASharpCornerTakenFastNeedsAFarLongerTime) {
  auto program = ptp1_program(
      {{2.6, -0.3, 0.3, -2.1, 0.1}, {2.2, -1.1, 0.3, pi, 0.9}, {1.6, -1.1, 0.3, pi, 0.9}}, 12.0);
  program.ptp1().node_tolerance = 0.0;
  try {
    exmo::plan(program);
    FAIL();
  } catch (const exmo::PlanError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("the minimum feasible time is"), std::string::npos) << message;
    EXPECT_GT(*error.context().limit, 24.0) << message;
    EXPECT_NE(message.find("node_tolerance > 0 rounds them"), std::string::npos) << message;
  }
  // Rounded within the default tolerance, the same corner plans in the programmed time.
  program.ptp1().node_tolerance = exmo::default_node_tolerance;
  EXPECT_NEAR(exmo::plan(program).summary.duration, 12.0, 0.01);
}

// A straight line between two reachable nodes that leaves the bucket cylinder's stroke on the way:
// named by the node nearest to where it leaves, whether the time is given or searched for.
TEST(Ptp1Errors, APathOffTheWorkspaceNamesTheNearestNode) {
  const std::string points =
      "  - {x: 2.6108, y: -2.1716, speed: 0.2, heading: 1.5063, cutting_angle: -2.196}\n"
      "  - {x: 2.8681, y: 1.8143, speed: 0.2, heading: 1.5063, cutting_angle: -1.1411}\n";
  for (const std::string total_time : {"20 s", "1 s", "min"}) {
    const auto program = exmo::parse_program(
        "machine: exact\nmethod: ptp1\ntotal_time: " + total_time + "\npoints:\n" + points,
        EXMO_SOURCE_DIR, "p.yaml");
    try {
      exmo::plan(program);
      ADD_FAILURE() << total_time << ": planned";
    } catch (const exmo::PlanError& error) {
      EXPECT_EQ(std::string(error.what()),
                "points[0]: ptp1's path leaves the workspace between node 0 and node 1, 0.296 m "
                "along it: bucket cylinder would be 0.839875 m, outside its stroke [0.840000, "
                "1.260000] m")
          << total_time;
      EXPECT_EQ(error.key(), "points[0]") << total_time;
      EXPECT_EQ(error.kind(), exmo::ErrorKind::Unreachable) << total_time;
      ASSERT_TRUE(error.context().limit) << total_time;
      EXPECT_EQ(*error.context().limit, 0.84) << total_time;
    }
  }
}

// The Fig. 1 example with node 6's cutting angle changed, as the fuzzer changes it: a velocity
// jump needs some 180 s. 22 s, far below PTP1's closed-form bound, is refused naming the same
// minimum that `total_time: min` plans in, which plans, and a time just under it is refused.
TEST(Ptp1Errors, AVelocityJumpsMinimumIsTheOneMinPlansIn) {
  std::ifstream file(EXMO_SOURCE_DIR "/examples/ptp1-fig1.yaml");
  std::string text{std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>()};
  const std::string node = "{x: 1.50, y: -1.10, speed: 0.01, heading: 0.63, cutting_angle: 3.41}";
  text.replace(text.find(node), node.size(),
               "{x: 1.50, y: -1.10, speed: 0.01, heading: 0.63, cutting_angle: -2.63}");
  const auto with_time = [&](const std::string& total_time) {
    std::string program = text;
    program.replace(program.find("total_time: 22 s"), 16, "total_time: " + total_time);
    return exmo::parse_program(program, EXMO_SOURCE_DIR "/examples", "p.yaml");
  };
  const auto named_minimum = [&](const std::string& total_time) {
    try {
      exmo::plan(with_time(total_time));
    } catch (const exmo::PlanError& error) {
      EXPECT_EQ(error.key(), "total_time") << error.what();
      return error.context().limit.value_or(0.0);
    }
    return 0.0;
  };
  const double minimum = named_minimum("22 s");
  EXPECT_GT(minimum, 100.0);
  const exmo::Plan fastest = exmo::plan(with_time("min"));
  EXPECT_NEAR(fastest.summary.duration, minimum, 0.01);
  const exmo::Program program = with_time(fmt::format("{:.3f} s", minimum));
  EXPECT_NO_THROW(
      exmo::validate(exmo::plan(program).table, program.machine, exmo::limits_of(program)));
  EXPECT_EQ(named_minimum(fmt::format("{:.3f} s", minimum - 0.002)), minimum);
}

TEST(Ptp1, RandomProgramsGiveValidTablesOrNamedErrors) {
  const exmo::Machine machine = exmo::load_machine("exact");
  const exmo::Kinematics kinematics(machine);
  std::mt19937_64 random(77);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int planned = 0;
  for (int n = 0; n < 200; ++n) {
    // A straight cut between two reachable poses, with a middle node; the cutting angle is held.
    std::vector<exmo::Ptp1Node> nodes;
    const exmo::Vec3 low = machine.min_lengths(), span = machine.max_lengths() - low;
    exmo::Vec3 joints;
    exmo::ToolPose start, end;
    kinematics.tool_from_cylinders(
        low + span.cwiseProduct(exmo::Vec3(unit(random), unit(random), unit(random))), joints,
        start);
    kinematics.tool_from_cylinders(
        low + span.cwiseProduct(exmo::Vec3(unit(random), unit(random), unit(random))), joints, end);
    const double heading = std::atan2(end.y - start.y, end.x - start.x);
    for (const double f : {0.0, 0.5, 1.0}) {
      const double x = start.x + f * (end.x - start.x), y = start.y + f * (end.y - start.y);
      const double phi = start.phi + f * (end.phi - start.phi);
      nodes.push_back({x, y, 0.05 + 0.2 * unit(random), heading, phi - heading});
    }
    try {
      const auto program = ptp1_program(nodes, 5.0 + 20.0 * unit(random));
      const auto plan = exmo::plan(program);
      EXPECT_NO_THROW(exmo::validate(plan.table, machine, exmo::limits_of(program)));
      ++planned;
    } catch (const exmo::PlanError& error) {
      EXPECT_FALSE(std::string(error.what()).empty());
    }
  }
  EXPECT_GT(planned, 20);
}

}  // namespace
