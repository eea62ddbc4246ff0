#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "allocation_counter.hpp"
#include "exmo/exmo.hpp"

namespace {

using exmo::Kinematics;
using exmo::KinematicsStatus;
using exmo::Vec3;

constexpr int random_configurations = 10000;
constexpr double identity_tolerance = 1e-9;

class PresetKinematics : public ::testing::TestWithParam<std::string> {
 protected:
  Kinematics kinematics{exmo::load_machine(GetParam())};
  std::mt19937_64 random{20261213};

  Vec3 random_lengths() {
    Vec3 lengths;
    for (int i = 0; i < 3; ++i) {
      const auto& cylinder = kinematics.machine().cylinders[i];
      lengths[i] =
          std::uniform_real_distribution<double>(cylinder.min_length, cylinder.max_length)(random);
    }
    return lengths;
  }
};

TEST(ExactKinematics, MatchesThePublishedModelAtEqualLengths) {
  const Kinematics kinematics(exmo::load_machine("exact"));
  Vec3 joints;
  ASSERT_TRUE(kinematics.joints_from_cylinders({1.2, 1.2, 1.2}, joints).ok());
  EXPECT_NEAR(joints[0], 0.571757665, 1e-8);
  EXPECT_NEAR(joints[1], -1.151316019, 1e-8);
  EXPECT_NEAR(joints[2], -1.760996484, 1e-8);
  const exmo::ToolPose pose = kinematics.tool_from_joints(joints);
  EXPECT_NEAR(pose.x, 2.207879386, 1e-8);
  EXPECT_NEAR(pose.y, 0.127089697, 1e-8);
  EXPECT_NEAR(pose.phi, -2.340554838, 1e-8);
}

TEST_P(PresetKinematics, CylindersJointsRoundTrip) {
  for (int n = 0; n < random_configurations; ++n) {
    const Vec3 lengths = random_lengths();
    Vec3 joints, back;
    ASSERT_TRUE(kinematics.joints_from_cylinders(lengths, joints).ok());
    ASSERT_TRUE(kinematics.cylinders_from_joints(joints, back).ok()) << lengths.transpose();
    ASSERT_LT((back - lengths).cwiseAbs().maxCoeff(), identity_tolerance) << lengths.transpose();
  }
}

TEST_P(PresetKinematics, FusedForwardSolveMatchesTheTwoSteps) {
  for (int n = 0; n < random_configurations; ++n) {
    const Vec3 lengths = random_lengths();
    Vec3 joints, fused_joints;
    exmo::ToolPose fused;
    ASSERT_TRUE(kinematics.joints_from_cylinders(lengths, joints).ok());
    ASSERT_TRUE(kinematics.tool_from_cylinders(lengths, fused_joints, fused).ok());
    const exmo::ToolPose pose = kinematics.tool_from_joints(joints);
    ASSERT_EQ(fused_joints, joints);
    ASSERT_NEAR(fused.x, pose.x, 1e-12);
    ASSERT_NEAR(fused.y, pose.y, 1e-12);
    ASSERT_NEAR(fused.phi, pose.phi, 1e-12);
  }
}

TEST_P(PresetKinematics, StateSolvesMatchTheSeparateCalls) {
  for (int n = 0; n < random_configurations; ++n) {
    const Vec3 lengths = random_lengths();
    exmo::LinkageState from_lengths, from_joints;
    ASSERT_TRUE(kinematics.state_from_cylinders(lengths, from_lengths).ok());
    ASSERT_TRUE(kinematics.state_from_joints(from_lengths.joints, from_joints).ok());
    Vec3 joints;
    ASSERT_TRUE(kinematics.joints_from_cylinders(lengths, joints).ok());
    const exmo::ToolPose pose = kinematics.tool_from_joints(joints);
    for (const exmo::LinkageState* state : {&from_lengths, &from_joints}) {
      ASSERT_LT((state->joints - joints).cwiseAbs().maxCoeff(), 1e-12);
      ASSERT_LT((state->lengths - lengths).cwiseAbs().maxCoeff(), 1e-9);
      ASSERT_NEAR(state->tool.x, pose.x, 1e-12);
      ASSERT_NEAR(state->tool.y, pose.y, 1e-12);
      ASSERT_NEAR(state->tool.phi, pose.phi, 1e-12);
      ASSERT_LT((state->length_rates - kinematics.cylinder_jacobian(joints).diagonal())
                    .cwiseAbs()
                    .maxCoeff(),
                1e-9);
      ASSERT_LT((state->length_curvatures - kinematics.cylinder_second_derivatives(joints))
                    .cwiseAbs()
                    .maxCoeff(),
                1e-9);
      ASSERT_LT((state->tool_jacobian - kinematics.tool_jacobian(joints)).cwiseAbs().maxCoeff(),
                1e-12);
    }
  }
}

TEST_P(PresetKinematics, IkOfFkIsIdentity) {
  for (int n = 0; n < random_configurations; ++n) {
    const Vec3 lengths = random_lengths();
    Vec3 joints;
    ASSERT_TRUE(kinematics.joints_from_cylinders(lengths, joints).ok());
    const exmo::ToolPose pose = kinematics.tool_from_joints(joints);
    Vec3 solved_joints, solved_lengths;
    const auto result = kinematics.joints_from_tool(pose, solved_joints);
    ASSERT_TRUE(result.ok()) << exmo::describe(result);
    ASSERT_LT((solved_joints - joints).cwiseAbs().maxCoeff(), identity_tolerance);
    ASSERT_TRUE(kinematics.cylinders_from_tool(pose, solved_lengths).ok());
    ASSERT_LT((solved_lengths - lengths).cwiseAbs().maxCoeff(), identity_tolerance);
  }
}

TEST_P(PresetKinematics, FkOfIkIsIdentity) {
  for (int n = 0; n < random_configurations; ++n) {
    Vec3 joints;
    ASSERT_TRUE(kinematics.joints_from_cylinders(random_lengths(), joints).ok());
    const exmo::ToolPose target = kinematics.tool_from_joints(joints);
    Vec3 solved;
    ASSERT_TRUE(kinematics.joints_from_tool(target, solved).ok());
    const exmo::ToolPose reached = kinematics.tool_from_joints(solved);
    ASSERT_NEAR(reached.x, target.x, identity_tolerance);
    ASSERT_NEAR(reached.y, target.y, identity_tolerance);
    ASSERT_NEAR(reached.phi, target.phi, identity_tolerance);
  }
}

TEST_P(PresetKinematics, JacobiansAgreeWithFiniteDifferences) {
  constexpr double step = 1e-6;
  for (int n = 0; n < random_configurations; ++n) {
    // Keep a step's margin from the stroke ends so that central differences stay inside.
    Vec3 joints;
    ASSERT_TRUE(kinematics.joints_from_cylinders(random_lengths(), joints).ok());
    const exmo::Mat3 dl_dtheta = kinematics.cylinder_jacobian(joints);
    const exmo::Mat3 dtheta_dl = kinematics.joint_jacobian(joints);
    const exmo::Mat3 dpose_dtheta = kinematics.tool_jacobian(joints);
    EXPECT_LT((dl_dtheta * dtheta_dl - exmo::Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-9);
    for (int j = 0; j < 3; ++j) {
      Vec3 plus = joints, minus = joints;
      plus[j] += step;
      minus[j] -= step;
      Vec3 lengths_plus, lengths_minus;
      if (!kinematics.cylinders_from_joints(plus, lengths_plus).ok() ||
          !kinematics.cylinders_from_joints(minus, lengths_minus).ok()) {
        continue;  // at a stroke end; the analytic value is checked at the other samples
      }
      const Vec3 numeric_lengths = (lengths_plus - lengths_minus) / (2 * step);
      ASSERT_LT((numeric_lengths - dl_dtheta.col(j)).cwiseAbs().maxCoeff(), 1e-6)
          << "dL/dtheta column " << j;
      const exmo::ToolPose pose_plus = kinematics.tool_from_joints(plus);
      const exmo::ToolPose pose_minus = kinematics.tool_from_joints(minus);
      const Vec3 numeric_pose = (Vec3(pose_plus.x, pose_plus.y, pose_plus.phi) -
                                 Vec3(pose_minus.x, pose_minus.y, pose_minus.phi)) /
                                (2 * step);
      ASSERT_LT((numeric_pose - dpose_dtheta.col(j)).cwiseAbs().maxCoeff(), 1e-6)
          << "d(x,y,phi)/dtheta column " << j;
    }
  }
}

TEST_P(PresetKinematics, SecondDerivativesAgreeWithFiniteDifferencesOfTheJacobians) {
  constexpr double step = 1e-6;
  for (int n = 0; n < random_configurations; ++n) {
    Vec3 joints;
    ASSERT_TRUE(kinematics.joints_from_cylinders(random_lengths(), joints).ok());
    const Vec3 curvature = kinematics.cylinder_second_derivatives(joints);
    Vec3 rates = Vec3::Random();
    // Tool acceleration bias: d/dt of tool_jacobian(θ)·θ̇ at constant θ̇.
    const Vec3 numeric_bias = (kinematics.tool_jacobian(joints + step * rates) * rates -
                               kinematics.tool_jacobian(joints - step * rates) * rates) /
                              (2 * step);
    ASSERT_LT(
        (numeric_bias - kinematics.tool_acceleration_bias(joints, rates)).cwiseAbs().maxCoeff(),
        1e-6);
    for (int j = 0; j < 3; ++j) {
      Vec3 plus = joints, minus = joints, lengths;
      plus[j] += step;
      minus[j] -= step;
      if (!kinematics.cylinders_from_joints(plus, lengths).ok() ||
          !kinematics.cylinders_from_joints(minus, lengths).ok()) {
        continue;
      }
      const double numeric =
          (kinematics.cylinder_jacobian(plus)(j, j) - kinematics.cylinder_jacobian(minus)(j, j)) /
          (2 * step);
      ASSERT_NEAR(numeric, curvature[j], 1e-6) << "d2L/dtheta2 of drive " << j;
    }
  }
}

TEST_P(PresetKinematics, JointRangesAreTheStrokeEnds) {
  const auto& m = kinematics.machine();
  for (const Vec3& lengths : {m.min_lengths(), m.max_lengths()}) {
    Vec3 joints;
    ASSERT_TRUE(kinematics.joints_from_cylinders(lengths, joints).ok());
    for (int i = 0; i < 3; ++i) {
      EXPECT_TRUE(std::abs(joints[i] - kinematics.min_joints()[i]) < 1e-12 ||
                  std::abs(joints[i] - kinematics.max_joints()[i]) < 1e-12);
    }
  }
}

TEST_P(PresetKinematics, BucketAngleIntervalsContainReachedAnglesAndEndAtLimits) {
  for (int n = 0; n < 50; ++n) {
    Vec3 joints;
    ASSERT_TRUE(kinematics.joints_from_cylinders(random_lengths(), joints).ok());
    const exmo::ToolPose pose = kinematics.tool_from_joints(joints);
    const auto intervals = kinematics.bucket_angle_intervals(pose.x, pose.y);
    ASSERT_FALSE(intervals.empty());
    bool contained = false;
    for (const auto& interval : intervals) {
      const double phi = interval.low + std::remainder(pose.phi - interval.low, 2 * M_PI);
      const double wrapped = phi < interval.low ? phi + 2 * M_PI : phi;
      contained |= wrapped >= interval.low - 1e-9 && wrapped <= interval.high + 1e-9;
      Vec3 solution;
      // Each end is reachable, and just beyond it is not.
      EXPECT_TRUE(kinematics.joints_from_tool({pose.x, pose.y, interval.low}, solution).ok());
      EXPECT_TRUE(kinematics.joints_from_tool({pose.x, pose.y, interval.high}, solution).ok());
      EXPECT_FALSE(
          kinematics.joints_from_tool({pose.x, pose.y, interval.low - 1e-6}, solution).ok());
      EXPECT_FALSE(
          kinematics.joints_from_tool({pose.x, pose.y, interval.high + 1e-6}, solution).ok());
    }
    EXPECT_TRUE(contained) << pose.phi;
  }
}

TEST_P(PresetKinematics, SolvesAndJacobiansDoNotAllocate) {
  std::vector<Vec3> lengths;
  for (int n = 0; n < 1000; ++n) lengths.push_back(random_lengths());
  const std::size_t before = exmo::testing::allocations();
  double checksum = 0.0;
  for (const Vec3& l : lengths) {
    Vec3 joints, back;
    exmo::ToolPose pose;
    kinematics.tool_from_cylinders(l, joints, pose);
    kinematics.cylinders_from_tool(pose, back);
    kinematics.joints_from_tool(pose, joints);
    kinematics.cylinders_from_joints(joints, back);
    exmo::LinkageState state;
    kinematics.state_from_cylinders(l, state);
    kinematics.state_from_joints(joints, state);
    checksum += state.length_curvatures.sum() + state.tool_jacobian.sum();
    checksum += kinematics.cylinder_jacobian(joints).sum() +
                kinematics.tool_jacobian(joints).sum() + kinematics.joint_jacobian(joints).sum() +
                back.sum();
  }
  EXPECT_EQ(exmo::testing::allocations(), before);
  EXPECT_TRUE(std::isfinite(checksum));
}

INSTANTIATE_TEST_SUITE_P(Presets, PresetKinematics, ::testing::ValuesIn(exmo::preset_names()));

TEST(KinematicsErrors, CylinderOutsideItsStrokeIsNamed) {
  const Kinematics kinematics(exmo::load_machine("exact"));
  Vec3 joints;
  const auto result = kinematics.joints_from_cylinders({1.2, 1.7, 1.0}, joints);
  EXPECT_EQ(result.status, KinematicsStatus::CylinderOutOfRange);
  EXPECT_EQ(result.drive, exmo::Drive::Arm);
  EXPECT_EQ(exmo::describe(result),
            "arm cylinder would be 1.700000 m, outside its stroke [1.046000, 1.556000] m");
}

TEST(KinematicsErrors, FarPoseIsOutOfReachWithTheReach) {
  const Kinematics kinematics(exmo::load_machine("exact"));
  Vec3 joints;
  const auto result = kinematics.joints_from_tool({5.0, 0.0, 0.0}, joints);
  EXPECT_EQ(result.status, KinematicsStatus::OutOfReach);
  EXPECT_EQ(exmo::describe(result),
            "out of reach: the bucket pin would be 4.433000 m from the boom foot, and boom and "
            "arm reach only [1.000000, 3.100000] m");
}

TEST(KinematicsErrors, ReachablePinButCylinderBeyondStrokeNamesTheCylinder) {
  const Kinematics kinematics(exmo::load_machine("exact"));
  Vec3 joints;
  // Bucket pin within boom+arm reach (3.1 m), but the arm so nearly straight (θ_arm ≈ −0.2 rad)
  // that its cylinder would have to be shorter than its stroke allows.
  const auto result = kinematics.joints_from_tool({3.08 + 0.567, 0.0, 0.0}, joints);
  EXPECT_EQ(result.status, KinematicsStatus::CylinderOutOfRange);
  EXPECT_EQ(result.drive, exmo::Drive::Arm);
  EXPECT_LT(result.value, 1.046);  // this arm cylinder retracts as the arm opens
  EXPECT_NE(exmo::describe(result).find("arm cylinder would be"), std::string::npos);
  EXPECT_FALSE(std::isnan(result.value));
}

TEST(KinematicsErrors, MirrorJointAngleIsOutOfRange) {
  const Kinematics kinematics(exmo::load_machine("exact"));
  Vec3 lengths;
  const auto result = kinematics.cylinders_from_joints({0.5, 1.0, -1.7}, lengths);
  EXPECT_EQ(result.status, KinematicsStatus::JointOutOfRange);
  EXPECT_EQ(result.drive, exmo::Drive::Arm);
  EXPECT_NE(exmo::describe(result).find("arm joint angle 1.000000 rad is outside"),
            std::string::npos);
}

TEST(KinematicsErrors, NanInputIsRejectedNotPropagated) {
  const Kinematics kinematics(exmo::load_machine("exact"));
  Vec3 joints;
  EXPECT_FALSE(kinematics.joints_from_cylinders({NAN, 1.2, 1.2}, joints).ok());
  EXPECT_FALSE(kinematics.joints_from_tool({NAN, 0.0, 0.0}, joints).ok());
}

}  // namespace
