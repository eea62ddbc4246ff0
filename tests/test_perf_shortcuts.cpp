// The shortcuts taken for speed give what the longer way gives: cylinders_from_tool, which skips
// the joint angles it does not return, against joints_from_tool (the same failures, naming the
// same angle) and cylinders_from_joints of its angles (the same lengths), and sample_table's
// forward walk over the law against TimeLaw::evaluate at every sample.
#include <gtest/gtest.h>

#include <random>

#include "exmo/exmo.hpp"

namespace {

using exmo::Kinematics;
using exmo::KinematicsResult;
using exmo::Vec3;

class PerfShortcuts : public ::testing::TestWithParam<std::string> {};

TEST_P(PerfShortcuts, CylindersFromToolMatchesTheTwoStepSolveAndItsFailures) {
  const Kinematics kinematics(exmo::load_machine(GetParam()));
  std::mt19937_64 random(20261222);
  // Poses over and past the reach, with any heading: most are refused, by every kind of failure.
  std::uniform_real_distribution<double> coordinate(-8.0, 8.0), heading(-4.0, 4.0);
  int solved = 0, refused = 0;
  for (int n = 0; n < 20000; ++n) {
    const exmo::ToolPose pose{coordinate(random), coordinate(random), heading(random)};
    Vec3 lengths;
    const KinematicsResult direct = kinematics.cylinders_from_tool(pose, lengths);
    Vec3 joints;
    const KinematicsResult named = kinematics.joints_from_tool(pose, joints);
    ASSERT_EQ(direct.status, named.status) << exmo::describe(named);
    EXPECT_EQ(exmo::describe(direct), exmo::describe(named));
    if (direct.ok()) {
      ++solved;
      Vec3 from_joints;
      ASSERT_TRUE(kinematics.cylinders_from_joints(joints, from_joints).ok());
      EXPECT_LT((lengths - from_joints).cwiseAbs().maxCoeff(), 1e-9);
    } else {
      ++refused;
    }
  }
  EXPECT_GT(solved, 100);
  EXPECT_GT(refused, 100);
}

INSTANTIATE_TEST_SUITE_P(Presets, PerfShortcuts, ::testing::ValuesIn(exmo::preset_names()));

TEST(PerfShortcutsSampling, TheForwardWalkIsTimeLawEvaluate) {
  const Kinematics kinematics(exmo::load_machine("exact"));
  const exmo::CylinderLimits limits = exmo::CylinderLimits::from(kinematics.machine());
  // Blend breaks put zero-length intervals in the law, which the walk must step over.
  const exmo::ConfigurationDrivePath path(
      kinematics,
      exmo::ConfigurationPath::blend(
          {{1.0, 1.2, 1.0}, {1.2, 1.45, 1.15}, {0.98, 1.15, 0.95}, {1.15, 1.3, 1.1}}),
      exmo::Space::Cylinders);
  const exmo::TimeLaw law = exmo::time_optimal_law(path, limits, 400);
  for (const double sample_time : {0.001, 0.01, 0.0137}) {
    const exmo::SetPointTable table = exmo::sample_table(kinematics, path, law, sample_time);
    ASSERT_GT(table.rows.size(), 10u);
    for (std::size_t k = 0; k < table.rows.size(); ++k) {
      ASSERT_EQ(table.rows[k].s, law.evaluate(k * sample_time).s) << "row " << k;
    }
    EXPECT_NEAR(table.rows.back().s, path.length(), 1e-9);
  }
}

}  // namespace
