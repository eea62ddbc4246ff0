// PTP2 nodes given as tool poses (`space: tool`): solved by the inverse kinematics per node,
// an unreachable one named with the nearest bucket angle that reaches it; and the present
// position (`--current`) honoured or refused by every method, never ignored.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <string>

#include "exmo/exmo.hpp"

namespace {

using exmo::Vec3;

//! The tool pose at cylinder lengths `lengths` on exact.
exmo::ToolPose pose_at(const Vec3& lengths) {
  const exmo::Kinematics kinematics(exmo::load_machine("exact"));
  Vec3 joints;
  EXPECT_TRUE(kinematics.joints_from_cylinders(lengths, joints).ok());
  return kinematics.tool_from_joints(joints);
}

std::string node(const exmo::ToolPose& pose) {
  return fmt::format("[{:.12f}, {:.12f}, {:.12f}]", pose.x, pose.y, pose.phi);
}

const std::string head =
    "machine: exact\nmethod: ptp2\nspace: tool\ntiming: {mode: time_optimal}\n";

std::string load_error(const std::string& text) {
  try {
    exmo::parse_program(text, EXMO_SOURCE_DIR, "p.yaml");
  } catch (const exmo::ProgramError& error) {
    return error.what();
  }
  return "(no error)";
}

TEST(Ptp2ToolNodes, EveryNodeIsSolvedAndPassed) {
  const std::vector<Vec3> lengths{{1.0, 1.3, 1.0}, {1.15, 1.2, 0.95}, {1.1, 1.45, 1.15}};
  // At node_tolerance 0 the motion stops at each node, on it.
  std::string text = head + "node_tolerance: 0 m\npoints:\n";
  for (const Vec3& l : lengths) text += "  - " + node(pose_at(l)) + "\n";
  const exmo::Program program = exmo::parse_program(text, EXMO_SOURCE_DIR, "p.yaml");
  ASSERT_EQ(program.ptp2().points.size(), lengths.size());
  EXPECT_EQ(program.ptp2().space, exmo::Space::Cylinders);
  for (std::size_t k = 0; k < lengths.size(); ++k) {
    EXPECT_LT((program.ptp2().points[k] - lengths[k]).cwiseAbs().maxCoeff(), 1e-9) << "node " << k;
  }
  // Linear between the nodes, at rest at each: the table passes through every tool pose.
  const exmo::Plan plan = exmo::plan(program);
  for (std::size_t k = 0; k < lengths.size(); ++k) {
    const exmo::ToolPose target = pose_at(lengths[k]);
    double nearest = 1e9;
    for (const exmo::SetPoint& row : plan.table.rows) {
      nearest = std::min(nearest, std::hypot(row.tool.x - target.x, row.tool.y - target.y) +
                                      std::abs(row.tool.phi - target.phi));
    }
    EXPECT_LT(nearest, 1e-4) << "node " << k;
  }
}

//! The tip's nearest approach to (x, y) over a table's rows, less half the longest step the tip
//! takes between two rows: the most the sampling can hide of the continuous path's approach.
double nearest_approach(const exmo::Plan& plan, double x, double y) {
  double nearest = 1e9, longest_step = 0.0;
  for (std::size_t k = 0; k < plan.table.rows.size(); ++k) {
    const exmo::ToolPose& tool = plan.table.rows[k].tool;
    nearest = std::min(nearest, std::hypot(tool.x - x, tool.y - y));
    if (k > 0) {
      const exmo::ToolPose& before = plan.table.rows[k - 1].tool;
      longest_step = std::max(longest_step, std::hypot(tool.x - before.x, tool.y - before.y));
    }
  }
  return nearest - 0.5 * longest_step;
}

TEST(Ptp2ToolNodes, TheToleranceIsMetresOfTipAndEveryCornerIsPassedWithinIt) {
  // Four tool nodes with two corners, planned at 1 ms so that the rows resolve the corners.
  const std::vector<Vec3> lengths{
      {1.0, 1.3, 1.0}, {1.15, 1.2, 0.95}, {1.1, 1.45, 1.15}, {1.2, 1.4, 1.05}};
  for (const double tolerance : {0.002, 0.01}) {
    std::string text =
        head + fmt::format("sample_time: 1 ms\nnode_tolerance: {} m\npoints:\n", tolerance);
    for (const Vec3& l : lengths) text += "  - " + node(pose_at(l)) + "\n";
    const exmo::Program program = exmo::parse_program(text, EXMO_SOURCE_DIR, "p.yaml");
    // In the drives' units it is smaller: a cylinder millimetre moves the tip several.
    EXPECT_LT(program.ptp2().node_tolerance, tolerance);
    EXPECT_GT(program.ptp2().node_tolerance, 0.0);
    const exmo::Plan plan = exmo::plan(program);
    EXPECT_NO_THROW(exmo::validate(plan.table, program.machine, exmo::limits_of(program)));
    double farthest_approach = 0.0;
    for (std::size_t k = 1; k + 1 < lengths.size(); ++k) {
      const exmo::ToolPose target = pose_at(lengths[k]);
      const double approach = nearest_approach(plan, target.x, target.y);
      EXPECT_LE(approach, tolerance) << "node " << k << " at " << tolerance << " m";
      farthest_approach = std::max(farthest_approach, approach);
    }
    // The tolerance is used: a corner is rounded by a good part of it, not far less.
    EXPECT_GT(farthest_approach, 0.5 * tolerance) << tolerance << " m";
  }
  // Over half the shortest segment, measured between the tips.
  std::string text = head + "node_tolerance: 0.5 m\npoints:\n";
  for (const Vec3& l : lengths) text += "  - " + node(pose_at(l)) + "\n";
  EXPECT_NE(load_error(text).find("node_tolerance: 0.5 m is more than half the shortest segment"),
            std::string::npos)
      << load_error(text);
}

TEST(Ptp2ToolNodes, AnUnreachableNodeIsNamedWithTheNearestAngle) {
  const exmo::ToolPose reachable = pose_at({1.1, 1.3, 1.0});
  // 0.3 rad past the end of the bucket angles that reach (x, y): the nearest is that end.
  const exmo::Kinematics kinematics(exmo::load_machine("exact"));
  const auto intervals = kinematics.bucket_angle_intervals(reachable.x, reachable.y);
  ASSERT_EQ(intervals.size(), 1u);
  const exmo::ToolPose turned{reachable.x, reachable.y, intervals.front().high + 0.3};
  const std::string error =
      load_error(head + "points:\n  - " + node(reachable) + "\n  - " + node(turned) + "\n");
  const std::string start =
      fmt::format("p.yaml:7: points[1]: nodal point 1 ({:.3f}, {:.3f}) m at {:.3f} rad: ", turned.x,
                  turned.y, turned.phi);
  ASSERT_EQ(error.rfind(start, 0), 0u) << error;
  const std::string marker = "the nearest bucket angle that reaches it is ";
  const auto at = error.find(marker);
  ASSERT_NE(at, std::string::npos) << error;
  const double nearest = std::stod(error.substr(at + marker.size()));
  EXPECT_NEAR(nearest, intervals.front().high, 2e-3) << "to the search's 1 mrad and the rounding";
  const std::string far =
      load_error(head + "points:\n  - " + node(reachable) + "\n  - [6.0, 0.0, 0.0]\n");
  const std::string none = "; no bucket angle reaches it there";
  ASSERT_GE(far.size(), none.size()) << far;
  EXPECT_EQ(far.substr(far.size() - none.size()), none) << far;
}

TEST(Ptp2ToolNodes, BadToolNodes) {
  EXPECT_EQ(load_error(head + "points: [[1.0, -1.0]]\n"),
            "p.yaml:5: points[0]: expected a tool pose [x, y, phi] (m, m, rad)");
  const std::string two = "points:\n  - " + node(pose_at({1.0, 1.3, 1.0})) + "\n  - " +
                          node(pose_at({1.1, 1.3, 1.0})) + "\n";
  EXPECT_EQ(load_error("machine: exact\nmethod: ptp2\nspace: tool\ntiming: {mode: time_optimal}\n"
                       "interpolation: cubic\nderivatives: [[0, 0, 0], [0, 0, 0]]\n" +
                       two),
            "p.yaml:6: derivatives: space: tool takes no derivatives (they are in the drives' "
            "coordinates: give the nodes in cylinders or joints)");
}

TEST(CurrentPosition, HonouredOrRefusedNeverIgnored) {
  const Vec3 present(1.0, 1.2, 1.0);
  const exmo::Program cpc =
      exmo::load_program(std::string(EXMO_SOURCE_DIR) + "/examples/cpc-fig7.yaml");
  try {
    exmo::plan(cpc, present);
    FAIL() << "cpc ignored the present position";
  } catch (const exmo::PlanError& error) {
    EXPECT_EQ(std::string(error.what()),
              "current position: a cpc program starts where its own path starts, not at the "
              "fixture's present position (only ptp2's start: current does): leave it out");
  }
  exmo::Program ptp2 = exmo::parse_program(
      "machine: exact\nmethod: ptp2\ntiming: {mode: time_optimal}\npoints: [[1.0, 1.3, 1.0], "
      "[1.1, 1.3, 1.0]]\n",
      EXMO_SOURCE_DIR, "p.yaml");
  EXPECT_THROW(exmo::plan(ptp2, present), exmo::PlanError);
  EXPECT_NO_THROW(exmo::plan(ptp2));
  ptp2.ptp2().start_current = true;
  const exmo::Plan from_present = exmo::plan(ptp2, present);
  EXPECT_LT((from_present.table.rows.front().cylinders - present).norm(), 1e-12);
}

}  // namespace
