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
  EXPECT_TRUE(plan.summary.slowed.empty());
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
            "p.yaml:5: points[0]: node 0 at (5, 0) m: out of reach: the bucket pin "
            "would be 5.473523 m from the boom foot, and boom and arm reach only [1.000000, "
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
  // The cutting angle is referred to the direction of motion, node 0 to node 1.
  const double nearest = std::stod(error.substr(at + 44));
  const double direction = std::atan2(-1.1 + 0.3, 1.6 - 2.6);
  const exmo::Kinematics kinematics(exmo::load_machine("exact"));
  exmo::Vec3 joints;
  EXPECT_TRUE(kinematics
                  .joints_from_tool(
                      {2.6, -0.3, direction + nearest - 1e-4 * (nearest < 2.5 ? 1 : -1)}, joints)
                  .ok());
  EXPECT_FALSE(kinematics.joints_from_tool({2.6, -0.3, direction + 2.5}, joints).ok());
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
        "total_time 0.500 s is shorter than the limits allow along this path: the minimum "
        "feasible time is ";
    ASSERT_EQ(message.rfind(prefix, 0), 0u) << message;
    EXPECT_EQ(error.key(), "total_time");
    ASSERT_TRUE(error.context().limit);
    EXPECT_EQ(message.substr(prefix.size()), fmt::format("{:.3f} s", *error.context().limit));
    program.ptp1().total_time = *error.context().limit;
    EXPECT_NO_THROW(exmo::plan(program));
  }
}

// Every total time from the minimum up plans, and none below it: the law is continuous in time,
// so where the samples fall decides nothing.
TEST(Ptp1Errors, EveryTimeFromTheMinimumUpPlans) {
  auto program = exmo::load_program(std::string(EXMO_SOURCE_DIR) + "/examples/ptp1-fig1.yaml");
  program.ptp1().minimum_time = true;
  const double minimum = exmo::plan(program).summary.duration;
  program.ptp1().minimum_time = false;
  for (const double factor : {1.0, 1.0001, 1.01, 1.3, 2.0}) {
    program.ptp1().total_time = std::ceil(minimum * factor * 1e3) / 1e3;
    EXPECT_NO_THROW(exmo::plan(program)) << program.ptp1().total_time;
  }
  program.ptp1().total_time = minimum * 0.99;
  EXPECT_THROW(exmo::plan(program), exmo::PlanError);
}

// A sharp corner (tolerance 0) is a stop: it costs the braking into it and the speed gathered
// after it, not a slower motion everywhere.
TEST(Ptp1Errors, ASharpCornerIsAStop) {
  auto program = ptp1_program(
      {{2.6, -0.3, 0.3, -2.03, 0.03}, {2.2, -1.1, 0.3, -2.59, 0.35}, {1.6, -1.1, 0.3, pi, 0.9}},
      12.0);
  program.ptp1().node_tolerance = 0.0;
  const exmo::Plan plan = exmo::plan(program);
  EXPECT_NEAR(plan.summary.duration, 12.0, 0.01);
  // The tool rests at the corner: the row nearest it moves at most one period's braking.
  double nearest = 1e9;
  std::size_t at = 0;
  for (std::size_t r = 0; r < plan.table.rows.size(); ++r) {
    const double distance =
        std::hypot(plan.table.rows[r].tool.x - 2.2, plan.table.rows[r].tool.y + 1.1);
    if (distance < nearest) nearest = distance, at = r;
  }
  EXPECT_LT(nearest, 1e-4);
  EXPECT_LT(plan.table.rows[at].cylinder_rates.norm(), 0.02);
  // Its minimum is a few seconds, the braking and the start at the corner (before the shared
  // pipeline a velocity jump within one period forced 24 s and more); rounded, the corner is
  // passed faster still.
  program.ptp1().minimum_time = true;
  const double sharp = exmo::plan(program).summary.duration;
  EXPECT_LT(sharp, 8.0);
  program.ptp1().node_tolerance = exmo::default_node_tolerance;
  EXPECT_LT(exmo::plan(program).summary.duration, sharp);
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
                "along it: bucket cylinder would be 0.839872 m, outside its stroke [0.840000, "
                "1.260000] m")
          << total_time;
      EXPECT_EQ(error.key(), "points[0]") << total_time;
      EXPECT_EQ(error.kind(), exmo::ErrorKind::Unreachable) << total_time;
      ASSERT_TRUE(error.context().limit) << total_time;
      EXPECT_EQ(*error.context().limit, 0.84) << total_time;
    }
  }
}

// The straight drag: nodes 1–3 on y = −0.9, node 2 with no corner. Its bucket angle
// kinks there (the cutting angle's rate changes), and is blended: so it plans within 1.15× of its
// twin with node 2 moved 0.5 mm off the line, and its minimum does not depend on the sample time.
TEST(Ptp1, ACollinearNodeSlowsNoMoreThanACorner) {
  const auto drag = [](double node2_y, const std::string& sample_time) {
    return exmo::parse_program(
        fmt::format("machine: exact\nmethod: ptp1\nsample_time: {}\ntotal_time: min\n"
                    "node_tolerance: 5 mm\npoints:\n"
                    "  - {{x: 2.8, y: -0.2, speed: 0.3, heading: -2.1, cutting_angle: 0.5}}\n"
                    "  - {{x: 2.4, y: -0.9, speed: 0.1, heading: -2.1, cutting_angle: 0.5}}\n"
                    "  - {{x: 2.3, y: {}, speed: 0.1, heading: -3.14159, cutting_angle: 0.5}}\n"
                    "  - {{x: 1.6, y: -0.9, speed: 0.3, heading: -3.14159, cutting_angle: 0.5}}\n",
                    sample_time, node2_y),
        EXMO_SOURCE_DIR, "p.yaml");
  };
  const double straight = exmo::plan(drag(-0.9, "10 ms")).summary.duration;
  const double twin = exmo::plan(drag(-0.9005, "10 ms")).summary.duration;
  EXPECT_LE(straight, 1.15 * twin) << straight << " s against " << twin << " s";
  for (const std::string sample_time : {"2 ms", "5 ms", "20 ms"}) {
    const exmo::Plan plan = exmo::plan(drag(-0.9, sample_time));
    EXPECT_NEAR(plan.summary.duration, straight, 0.01 * straight) << sample_time;
    EXPECT_NO_THROW(exmo::validate(plan.table, plan.machine, plan.summary.limits)) << sample_time;
  }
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
      // The cutting angle is referred to the direction of motion, here the chord's.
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
