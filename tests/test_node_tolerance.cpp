// Through nodal points without stopping: node_tolerance rounds PTP2's corners so that every
// interior node is passed within it, the online stepper looks ahead to pass each corner at a
// speed its bend allows, and no table breaks a limit at 1 ms or 10 ms.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <random>
#include <string>

#include "allocation_counter.hpp"
#include "exmo/exmo.hpp"

namespace {

using exmo::Vec2;
using exmo::Vec3;

//! Random programs planned per mode; EXMO_STRESS_PROGRAMS raises it for a long stress run.
int random_programs() {
  const char* text = std::getenv("EXMO_STRESS_PROGRAMS");
  return text ? std::max(1, std::atoi(text)) : 20;
}

//! The nearest distance from `node` to the path, searched on a fine grid of s and refined by
//! ternary search around the best grid point (the blend is a parabola: one minimum near it).
double nearest_distance(const exmo::ConfigurationPath& path, const Vec3& node) {
  const int samples = 20000;
  double best_s = 0.0, best = std::numeric_limits<double>::infinity();
  for (int i = 0; i <= samples; ++i) {
    const double s = path.length() * i / samples;
    const double d = (path.at(s).q - node).norm();
    if (d < best) best = d, best_s = s;
  }
  double lo = std::max(0.0, best_s - path.length() / samples);
  double hi = std::min(path.length(), best_s + path.length() / samples);
  const auto distance = [&](double s) { return (path.at(s).q - node).norm(); };
  for (int i = 0; i < 100; ++i) {
    const double a = lo + (hi - lo) / 3.0, b = hi - (hi - lo) / 3.0;
    (distance(a) < distance(b) ? hi : lo) = distance(a) < distance(b) ? b : a;
  }
  return std::min(best, (path.at(0.5 * (lo + hi)).q - node).norm());
}

TEST(NodeTolerance, ARoundedPathPassesEveryNodeWithinItsTolerance) {
  const std::vector<Vec3> nodes = {{1.0, 1.2, 1.0},   {1.1, 1.3, 1.05},  {1.12, 1.1, 1.2},
                                   {1.0, 1.15, 0.95}, {1.0, 1.16, 0.95}, {1.3, 1.4, 1.1}};
  for (const double tolerance : {0.0005, 0.002, 0.01}) {
    const auto path = exmo::ConfigurationPath::rounded(nodes, tolerance);
    EXPECT_FALSE(path.stops_at_nodes());
    for (int k = 1; k + 1 < static_cast<int>(nodes.size()); ++k) {
      const double distance = nearest_distance(path, nodes[k]);
      EXPECT_LE(distance, tolerance * (1.0 + 1e-6)) << "node " << k << " at " << tolerance;
      // Where the half-width is not at its cap, the tolerance is used in full: the blend's
      // middle, at the node's own s, is the tolerance away from the node.
      if (path.half_width(k) < 0.5) {
        EXPECT_NEAR((path.at(k).q - nodes[k]).norm(), tolerance, 1e-9) << "node " << k;
      }
    }
    // dq/ds is continuous: no jump at a node or a blend's end.
    for (const double s : path.breaks()) {
      const Vec3 before = path.at(s, exmo::Side::Before).dq;
      const Vec3 after = path.at(s, exmo::Side::After).dq;
      EXPECT_LT((before - after).norm(), 1e-9) << "at s = " << s;
    }
  }
  EXPECT_TRUE(exmo::ConfigurationPath::rounded(nodes, 0.0).stops_at_nodes());
}

TEST(NodeTolerance, TheCornerHalfWidthIsTheFormula) {
  const Vec3 incoming(0.1, 0.0, 0.0), outgoing(0.0, 0.1, 0.0);
  // |Δ| = 0.1·√2; b = 4·tol / |Δ|.
  EXPECT_NEAR(exmo::corner_half_width(incoming, outgoing, 0.002), 0.008 / (0.1 * std::sqrt(2.0)),
              1e-12);
  EXPECT_EQ(exmo::corner_half_width(incoming, outgoing, 1.0), 0.5);    // capped
  EXPECT_EQ(exmo::corner_half_width(incoming, incoming, 0.001), 0.5);  // no turn
  EXPECT_EQ(exmo::corner_half_width(incoming, outgoing, 0.0), 0.0);
}

exmo::Program program_from(const std::string& text) {
  return exmo::parse_program(text, EXMO_SOURCE_DIR "/examples");
}

//! The Fig. 3–4 stroke of examples/ptp2-fig4.yaml: a straight dig stroke of the tool from
//! (2.6, −1.1) to (1.6, −1.1), with `inner` nodes on the line between its ends.
std::vector<Vec3> stroke_nodes(const exmo::Kinematics& kinematics, int count) {
  std::vector<Vec3> nodes;
  for (int k = 0; k < count; ++k) {
    const double u = static_cast<double>(k) / (count - 1);
    const exmo::ToolPose pose{2.6 - u, -1.1, -1.60 - 0.8 * u};
    Vec3 joints, cylinders;
    EXPECT_TRUE(kinematics.joints_from_tool(pose, joints).ok());
    EXPECT_TRUE(kinematics.cylinders_from_joints(joints, cylinders).ok());
    nodes.push_back(cylinders);
  }
  return nodes;
}

std::string stroke_program(const std::vector<Vec3>& nodes, const std::string& mode,
                           double tolerance, const std::string& sample_time = "10 ms") {
  std::string text = fmt::format(
      "machine: exact\nsample_time: {}\nmethod: ptp2\nspace: cylinders\ninterpolation: "
      "linear\ntiming: {{mode: {}}}\nlimits: {{pump_flow: \"30 l/min\"}}\nnode_tolerance: {} "
      "m\npoints:\n",
      sample_time, mode, tolerance);
  for (const Vec3& q : nodes) text += fmt::format("  - [{}, {}, {}]\n", q[0], q[1], q[2]);
  return text;
}

//! The largest distance of the tool's tip in the table from the line y = −1.1.
double deviation_from_line(const exmo::Plan& plan) {
  double worst = 0.0;
  for (const auto& row : plan.table.rows) worst = std::max(worst, std::abs(row.tool.y + 1.1));
  return worst;
}

//! The nearest distance from `node` to the table's cylinder set points.
double nearest_row(const exmo::Plan& plan, const Vec3& node) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& row : plan.table.rows) best = std::min(best, (row.cylinders - node).norm());
  return best;
}

// The target: six nodes on the stroke at 2 mm cost at most 15% (time_optimal) or 30%
// (pump) more time than two, pass every node within 2 mm, and halve the tool's deviation.
TEST(NodeTolerance, TheFig4StrokeFlowsThroughSixNodes) {
  const exmo::Kinematics kinematics(exmo::load_machine("exact"));
  const auto two = stroke_nodes(kinematics, 2), six = stroke_nodes(kinematics, 6);
  for (const std::string mode : {"time_optimal", "pump"}) {
    const exmo::Plan direct = exmo::plan(program_from(stroke_program(two, mode, 0.002)));
    // At 1 ms, so that the nearest set point to a node is within 0.1 mm of the path's nearest.
    const exmo::Plan through = exmo::plan(program_from(stroke_program(six, mode, 0.002, "1 ms")));
    const double limit = mode == "pump" ? 1.30 : 1.15;
    EXPECT_LE(through.summary.duration, limit * direct.summary.duration)
        << mode << ": " << through.summary.duration << " s against " << direct.summary.duration;
    for (std::size_t k = 1; k + 1 < six.size(); ++k)
      EXPECT_LE(nearest_row(through, six[k]), 0.002 + 1e-4) << mode << " node " << k;
    EXPECT_LE(deviation_from_line(through), 0.5 * deviation_from_line(direct)) << mode;
    // And at 0 it stops at every node, as before (the rows pass the nodes nearly at rest): slower.
    const exmo::Plan stopping = exmo::plan(program_from(stroke_program(six, mode, 0.0)));
    EXPECT_GT(stopping.summary.duration, 1.2 * through.summary.duration) << mode;
    for (std::size_t k = 1; k + 1 < six.size(); ++k)
      EXPECT_LT(nearest_row(stopping, six[k]), 1e-4) << mode << " node " << k;
  }
}

//! The table's own limits checked independently of the validator: velocity from the position
//! differences, acceleration from their second differences, and the pump flow from the
//! velocities, each against the machine's limits with a margin for rounding.
void expect_within_limits(const exmo::Plan& plan, const std::string& what) {
  const auto& rows = plan.table.rows;
  const exmo::CylinderLimits& limits = plan.summary.limits;
  const double ts = plan.table.sample_time;
  for (std::size_t r = 1; r < rows.size(); ++r) {
    const Vec3 v = (rows[r].cylinders - rows[r - 1].cylinders) / ts;
    for (int i = 0; i < 3; ++i) {
      ASSERT_LE(std::abs(v[i]), limits.max_speed[i] * (1 + 1e-6) + 1e-9)
          << what << ": drive " << i << " at row " << r;
    }
    ASSERT_LE(limits.flow(v), limits.pump_flow_m3s * (1 + 1e-3) + 1e-12) << what << " row " << r;
    if (r + 1 < rows.size()) {
      const Vec3 a =
          (rows[r + 1].cylinders - 2.0 * rows[r].cylinders + rows[r - 1].cylinders) / (ts * ts);
      for (int i = 0; i < 3; ++i) {
        ASSERT_LE(std::abs(a[i]), limits.max_acceleration[i] * 1.02 + 1e-6)
            << what << ": drive " << i << " accelerates at row " << r;
      }
    }
  }
}

// Random linear and blend paths at random tolerances, in every timing mode that takes them, at
// 1 ms and 10 ms: each plans, passes every node within its tolerance, and breaks no limit.
TEST(NodeTolerance, RandomProgramsPassTheirNodesWithinLimits) {
  const exmo::Kinematics kinematics(exmo::load_machine("exact"));
  const exmo::Machine& machine = kinematics.machine();
  std::mt19937 random(20261216);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int planned = 0;
  for (int run = 0; run < random_programs(); ++run) {
    const int count = 3 + static_cast<int>(unit(random) * 5);
    std::vector<Vec3> nodes;
    while (static_cast<int>(nodes.size()) < count) {
      Vec3 q;
      for (int i = 0; i < 3; ++i) {
        const auto& stroke = machine.cylinders[i];
        q[i] = stroke.min_length +
               (0.1 + 0.8 * unit(random)) * (stroke.max_length - stroke.min_length);
      }
      Vec3 joints;
      if (kinematics.joints_from_cylinders(q, joints).ok()) nodes.push_back(q);
    }
    double shortest = 1e9;
    for (std::size_t k = 0; k + 1 < nodes.size(); ++k)
      shortest = std::min(shortest, (nodes[k + 1] - nodes[k]).norm());
    const double tolerance = std::min(0.5 * shortest, 0.0005 + 0.02 * unit(random));
    const std::string interpolation = unit(random) < 0.5 ? "linear" : "blend";
    // cylinder_speed is pump-blind by design (docs/formats.md), so it is left out here.
    for (const std::string mode : {"time_optimal", "pump", "trapezoid"}) {
      if (mode == "pump" && interpolation != "linear") continue;
      for (const std::string sample_time : {"1 ms", "10 ms"}) {
        std::string text = stroke_program(nodes, mode, tolerance, sample_time);
        text.replace(text.find("interpolation: linear"), 21, "interpolation: " + interpolation);
        const std::string what = fmt::format("run {} {} {} {} at {} m", run, interpolation, mode,
                                             sample_time, tolerance);
        exmo::Plan plan;
        try {
          plan = exmo::plan(program_from(text));
        } catch (const std::exception& error) {
          ADD_FAILURE() << what << ": " << error.what();
          continue;
        }
        ++planned;
        expect_within_limits(plan, what);
        if (sample_time == "1 ms") {
          // The nearest 1 ms set point is within half a period's travel of the path's nearest.
          const double travel = plan.summary.limits.max_speed.norm() * 0.0005;
          for (std::size_t k = 1; k + 1 < nodes.size(); ++k)
            EXPECT_LE(nearest_row(plan, nodes[k]), tolerance + travel) << what << " node " << k;
        }
      }
    }
  }
  EXPECT_GT(planned, 0);
}

// The online stepper with a tolerance is still O(1) and allocation-free, start() included.
TEST(NodeTolerance, TheStepperAllocatesNothing) {
  const exmo::Machine machine = exmo::load_machine("exact");
  const exmo::CylinderLimits limits = exmo::CylinderLimits::from(machine);
  const std::vector<Vec3> nodes = {{1.1, 1.3, 1.05}, {1.12, 1.1, 1.2}, {1.0, 1.15, 0.95}};
  exmo::OnlineStepper stepper(limits, 0.01);
  exmo::StepperOutput output;
  const std::size_t before = exmo::testing::allocations();
  ASSERT_EQ(stepper.start({1.0, 1.2, 1.0}, nodes, 0.002), exmo::StepperResult::Working);
  int steps = 0;
  while (stepper.step(output) == exmo::StepperResult::Working) ++steps;
  EXPECT_EQ(exmo::testing::allocations() - before, 0u);
  EXPECT_GT(steps, 10);
  EXPECT_GT(stepper.corner_speed(1), 0.0);
  EXPECT_EQ(output.position, nodes.back());
  EXPECT_EQ(stepper.start({1.0, 1.2, 1.0}, nodes, -0.001),
            exmo::StepperResult::NodeToleranceNotValid);
}

// The tolerance's bad values are refused in one line naming the key and the limit.
TEST(NodeTolerance, BadTolerancesAreNamed) {
  const exmo::Kinematics kinematics(exmo::load_machine("exact"));
  const auto nodes = stroke_nodes(kinematics, 6);
  const auto message = [&](double tolerance) {
    try {
      program_from(stroke_program(nodes, "time_optimal", tolerance));
    } catch (const exmo::Error& error) {
      return std::string(error.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(message(-0.001).find("node_tolerance: must be ≥ 0, got -0.001 m"), std::string::npos)
      << message(-0.001);
  const std::string wide = message(0.05);
  EXPECT_NE(wide.find("node_tolerance: 0.05 m is more than half the shortest segment, points["),
            std::string::npos)
      << wide;
  EXPECT_EQ(message(0.004), "accepted");
}

// Run through the simulated machine, the flowing stroke finishes without a stop, near its path.
TEST(NodeTolerance, TheFlowingStrokeRunsThroughTheSimulation) {
  const exmo::Kinematics kinematics(exmo::load_machine("exact"));
  const auto six = stroke_nodes(kinematics, 6);
  for (const std::string mode : {"time_optimal", "pump"}) {
    const exmo::Program program = program_from(stroke_program(six, mode, 0.002));
    const exmo::Plan plan = exmo::plan(program);
    const exmo::SimulationResult result = exmo::simulate_program(program, plan, {});
    EXPECT_FALSE(result.metrics.stop_time.has_value()) << mode;
    EXPECT_LE(result.metrics.path_deviation_max, 0.025) << mode;
    EXPECT_LE(result.metrics.final_error.cwiseAbs().maxCoeff(), 0.005) << mode;
  }
}

//! A triangle of PTP1 nodes on `exact` at one speed everywhere, corners included: the program the
//! docs once told users to slow by hand.
std::string corner_program(const std::string& total_time, double tolerance,
                           const std::string& sample_time = "10 ms") {
  return fmt::format(
      "machine: exact\nmethod: ptp1\nsample_time: {}\ntotal_time: {}\nnode_tolerance: {} m\n"
      "points:\n"
      "  - {{x: 2.60, y: -0.30, speed: 0.1, heading: -2.03, cutting_angle: 0.03}}\n"
      "  - {{x: 2.20, y: -1.10, speed: 0.1, heading: -2.59, cutting_angle: 0.35}}\n"
      "  - {{x: 1.50, y: -1.10, speed: 0.1, heading: 1.89, cutting_angle: 0.9}}\n"
      "  - {{x: 2.60, y: -0.30, speed: 0.1, heading: 0.63, cutting_angle: -2.63}}\n",
      sample_time, total_time, tolerance);
}

const std::vector<Vec2> corner_nodes = {{2.60, -0.30}, {2.20, -1.10}, {1.50, -1.10}, {2.60, -0.30}};

double distance_to_polyline(const Vec2& point, const std::vector<Vec2>& nodes) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k + 1 < nodes.size(); ++k) {
    const Vec2 chord = nodes[k + 1] - nodes[k];
    const double along = std::clamp((point - nodes[k]).dot(chord) / chord.squaredNorm(), 0.0, 1.0);
    best = std::min(best, (point - (nodes[k] + along * chord)).norm());
  }
  return best;
}

std::string plan_error(const std::string& text) {
  try {
    exmo::plan(program_from(text));
  } catch (const exmo::Error& error) {
    return error.what();
  }
  return "planned";
}

//! The minimum feasible time an error names, or NaN.
double named_minimum(const std::string& message) {
  const std::string marker = "the minimum feasible time is ";
  const std::size_t at = message.find(marker);
  return at == std::string::npos ? std::nan("") : std::stod(message.substr(at + marker.size()));
}

// The PTP1: corners at speed plan on the first try, within the tolerance of the polyline,
// passing each node within it; the stretches slowed for their corners are listed.
TEST(NodeTolerance, Ptp1CornersAtSpeedPlanOnTheFirstTry) {
  // Sharp corners (tolerance 0) are stops: they cost the time to brake and gather speed again,
  // not a slower motion everywhere, so 10 s is enough for them too.
  EXPECT_EQ(plan_error(corner_program("10 s", 0.0)), "planned");
  const exmo::Plan plan = exmo::plan(program_from(corner_program("10 s", 0.002, "1 ms")));
  EXPECT_NEAR(plan.summary.duration, 10.0, 0.002);
  expect_within_limits(plan, "ptp1 at 1 ms");
  double farthest = 0.0;
  for (const auto& row : plan.table.rows)
    farthest = std::max(farthest, distance_to_polyline({row.tool.x, row.tool.y}, corner_nodes));
  EXPECT_LE(farthest, 0.002 * (1.0 + 1e-6));
  EXPECT_GT(farthest, 0.001);  // the corners are rounded, not passed at the node
  for (std::size_t k = 1; k + 1 < corner_nodes.size(); ++k) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& row : plan.table.rows)
      nearest = std::min(nearest, (Vec2(row.tool.x, row.tool.y) - corner_nodes[k]).norm());
    EXPECT_LE(nearest, 0.002 + 1e-4) << "node " << k;
  }
  ASSERT_FALSE(plan.summary.slowed.empty());
  for (const auto& slowed : plan.summary.slowed) {
    EXPECT_TRUE(slowed.at == "node 1" || slowed.at == "node 2") << slowed.at;
    EXPECT_GT(slowed.added, 0.0);
    EXPECT_LT(slowed.from, slowed.to);
    EXPECT_FALSE(slowed.limit.empty());
  }
}

// An infeasible total time names a minimum that includes the corners; that minimum plans, a
// little less does not, and `total_time: min` finds the same.
TEST(NodeTolerance, Ptp1MinimumTimeIncludesTheCorners) {
  const std::string refused = plan_error(corner_program("3 s", 0.002));
  const double minimum = named_minimum(refused);
  ASSERT_TRUE(std::isfinite(minimum)) << refused;
  EXPECT_NE(refused.find("total_time 3.000 s is shorter than the limits allow along this path"),
            std::string::npos)
      << refused;
  EXPECT_EQ(plan_error(corner_program(fmt::format("{} s", minimum), 0.002)), "planned");
  EXPECT_NE(plan_error(corner_program(fmt::format("{} s", minimum - 0.05), 0.002)), "planned");
  const exmo::Plan fastest = exmo::plan(program_from(corner_program("min", 0.002)));
  EXPECT_NEAR(fastest.summary.duration, minimum, 0.011);
}

// Random PTP1 programs at random tolerances, each planned in its minimum time at 10 ms and in 1.3
// times that at 10 ms and at 1 ms: every table within the limits by the rows' own differences,
// the tip within the tolerance of its polyline, and every node passed within it.
TEST(NodeTolerance, RandomPtp1ProgramsFlowThroughTheirCornersWithinLimits) {
  const exmo::Kinematics kinematics(exmo::load_machine("exact"));
  const exmo::Machine& machine = kinematics.machine();
  std::mt19937 random(20261222);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int planned = 0;
  for (int run = 0; run < random_programs(); ++run) {
    const int count = 3 + static_cast<int>(unit(random) * 3);
    std::vector<exmo::ToolPose> poses;
    while (static_cast<int>(poses.size()) < count) {
      Vec3 q, joints;
      for (int i = 0; i < 3; ++i) {
        const auto& stroke = machine.cylinders[i];
        q[i] = stroke.min_length +
               (0.15 + 0.7 * unit(random)) * (stroke.max_length - stroke.min_length);
      }
      if (!kinematics.joints_from_cylinders(q, joints).ok()) continue;
      const exmo::ToolPose pose = kinematics.tool_from_joints(joints);
      if (!poses.empty() && std::hypot(pose.x - poses.back().x, pose.y - poses.back().y) < 0.2)
        continue;
      poses.push_back(pose);
    }
    std::vector<Vec2> tips;
    double shortest = 1e9;
    for (std::size_t k = 0; k < poses.size(); ++k) {
      tips.emplace_back(poses[k].x, poses[k].y);
      if (k > 0) shortest = std::min(shortest, (tips[k] - tips[k - 1]).norm());
    }
    const double tolerance = std::min(0.5 * shortest, 0.0005 + 0.02 * unit(random));
    std::string points;
    for (std::size_t k = 0; k < poses.size(); ++k) {
      // The conventional velocity along the direction of motion at the node (halfway round an
      // interior node's turn); the cutting angle, referred to it, makes φ the pose's own:
      // φ = direction + f − teeth_angle.
      const auto direction = [&](std::size_t j) {
        const Vec2 chord = tips[j + 1] - tips[j];
        return std::atan2(chord.y(), chord.x());
      };
      const double heading =
          k == 0 ? direction(0)
          : k + 1 == tips.size()
              ? direction(k - 1)
              : direction(k - 1) +
                    0.5 * std::remainder(direction(k) - direction(k - 1), 2.0 * std::numbers::pi);
      points += fmt::format(
          "  - {{x: {:.9f}, y: {:.9f}, speed: {:.3f}, heading: {:.9f}, cutting_angle: {:.9f}}}\n",
          poses[k].x, poses[k].y, 0.05 + 0.25 * unit(random), heading,
          poses[k].phi - heading + machine.teeth_angle);
    }
    const auto text = [&](const std::string& total_time, const std::string& sample_time) {
      return fmt::format(
          "machine: exact\nmethod: ptp1\nsample_time: {}\ntotal_time: {}\nnode_tolerance: {} "
          "m\npoints:\n{}",
          sample_time, total_time, tolerance, points);
    };
    // The minimum time is searched at 10 ms (a bisection over whole plans, which at 1 ms costs
    // minutes under the sanitizers); the 1 ms plan takes 1.3 times it, as the slower 10 ms one.
    const std::string where =
        fmt::format("run {} ({} nodes) at {} m", run, poses.size(), tolerance);
    exmo::Plan fastest;
    try {
      fastest = exmo::plan(program_from(text("min", "10 ms")));
    } catch (const exmo::PlanError& error) {
      // The bucket turning with the path may take it off its stroke between nodes whose own
      // poses are in it: that is the program's, and named as such.
      EXPECT_NE(std::string(error.what()).find("leaves the workspace"), std::string::npos)
          << where << ": " << error.what();
      continue;
    }
    const std::string slower_time = fmt::format("{:.3f} s", 1.3 * fastest.summary.duration);
    const std::array<std::pair<std::string, exmo::Plan>, 3> plans{
        std::pair{where + ", min, 10 ms", fastest},
        std::pair{where + ", 1.3 min, 10 ms", exmo::plan(program_from(text(slower_time, "10 ms")))},
        std::pair{where + ", 1.3 min, 1 ms", exmo::plan(program_from(text(slower_time, "1 ms")))}};
    ++planned;
    for (const auto& [what, plan] : plans) {
      expect_within_limits(plan, what);
      double farthest = 0.0;
      for (const auto& row : plan.table.rows)
        farthest = std::max(farthest, distance_to_polyline({row.tool.x, row.tool.y}, tips));
      EXPECT_LE(farthest, tolerance * (1.0 + 1e-6) + 1e-9) << what;
      // The nearest row is within half the tip's longest step between rows of the path's
      // nearest approach.
      double travel = 0.0;
      for (std::size_t r = 1; r < plan.table.rows.size(); ++r) {
        const auto& a = plan.table.rows[r - 1].tool;
        const auto& b = plan.table.rows[r].tool;
        travel = std::max(travel, 0.5 * std::hypot(b.x - a.x, b.y - a.y));
      }
      for (std::size_t k = 1; k + 1 < tips.size(); ++k) {
        double nearest = std::numeric_limits<double>::infinity();
        for (const auto& row : plan.table.rows)
          nearest = std::min(nearest, (Vec2(row.tool.x, row.tool.y) - tips[k]).norm());
        EXPECT_LE(nearest, tolerance + travel) << what << " node " << k;
      }
    }
  }
  // Turning with the path at each corner takes the bucket off its stroke in most of these (the
  // poses are drawn at random, not for a cut): 4 of the 20 of this seed plan.
  EXPECT_GE(planned, random_programs() / 6) << planned << " of " << random_programs();
}

TEST(NodeTolerance, MinimumTimeBelongsToPtp1) {
  const exmo::Kinematics kinematics(exmo::load_machine("exact"));
  std::string text = stroke_program(stroke_nodes(kinematics, 3), "trapezoid", 0.001);
  text.replace(text.find("{mode: trapezoid}"), 17, "{mode: trapezoid, total_time: min}");
  const std::string message = plan_error(text);
  EXPECT_NE(message.find("timing.total_time: 'min' is PTP1's shortest feasible time"),
            std::string::npos)
      << message;
}

// A cycle's moves between passes flow through their corners: shorter than stopping at each.
TEST(NodeTolerance, CycleMovesFlowThroughTheirCorners) {
  exmo::Program program = exmo::load_program(EXMO_SOURCE_DIR "/examples/cycle-trench.yaml");
  const double flowing = exmo::plan(program).summary.duration;
  program.cycle().node_tolerance = 0.0;
  const double stopping = exmo::plan(program).summary.duration;
  EXPECT_LT(flowing, stopping - 0.5) << flowing << " s against " << stopping << " s";
}

}  // namespace
