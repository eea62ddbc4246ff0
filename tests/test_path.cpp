#include <gtest/gtest.h>

#include <random>

#include "allocation_counter.hpp"
#include "exmo/exmo.hpp"

namespace {

using exmo::ConfigurationPath;
using exmo::Vec2;
using exmo::Vec3;

const std::vector<Vec3> nodes{
    {1.00, 1.20, 1.00}, {1.20, 1.40, 1.10}, {1.10, 1.45, 0.90}, {0.95, 1.30, 1.05}};

TEST(CubicCoefficients, MatchEquationThreeOnAHandWorkedCase) {
  // Q(0) = 1, Q(2) = 2, Q'(0) = 0.5, Q'(2) = −0.5 on l_k = 2:
  // a2 = 3/4·1 − 2/2·0.5 − 1/2·(−0.5) = 0.5 and a3 = −2/8·1 + 1/4·(0.5 − 0.5) = −0.25.
  const exmo::CubicCoefficients c = exmo::cubic_coefficients(1.0, 2.0, 0.5, -0.5, 2.0);
  EXPECT_DOUBLE_EQ(c.a0, 1.0);
  EXPECT_DOUBLE_EQ(c.a1, 0.5);
  EXPECT_DOUBLE_EQ(c.a2, 0.5);
  EXPECT_DOUBLE_EQ(c.a3, -0.25);
  EXPECT_DOUBLE_EQ(c.a0 + 2 * c.a1 + 4 * c.a2 + 8 * c.a3, 2.0);
  EXPECT_DOUBLE_EQ(c.a1 + 4 * c.a2 + 12 * c.a3, -0.5);
}

std::vector<ConfigurationPath> all_paths() {
  return {ConfigurationPath::linear(nodes), ConfigurationPath::blend(nodes),
          ConfigurationPath::cubic(nodes),
          ConfigurationPath::cubic(
              nodes, {Vec3::Zero(), {0.1, 0.2, -0.1}, {-0.1, 0.0, 0.0}, Vec3::Zero()})};
}

TEST(ConfigurationPath, LinearAndCubicPassThroughEveryNode) {
  for (const auto& path : {ConfigurationPath::linear(nodes), ConfigurationPath::cubic(nodes)}) {
    for (int k = 0; k < 4; ++k) {
      EXPECT_LT((path.at(k).q - nodes[k]).norm(), 1e-14) << "node " << k;
    }
  }
}

TEST(ConfigurationPath, BlendPassesNearInteriorNodesByTheParabolasOffset) {
  const double half_width = 0.2;
  const auto path = ConfigurationPath::blend(nodes, half_width);
  EXPECT_LT((path.at(0).q - nodes[0]).norm(), 1e-14);
  EXPECT_LT((path.at(3).q - nodes[3]).norm(), 1e-14);
  for (int k = 1; k < 3; ++k) {
    // At the node the parabola lies (Δ_k − Δ_{k−1})·b/4 from the corner.
    const Vec3 offset = (nodes[k + 1] - nodes[k] - (nodes[k] - nodes[k - 1])) * half_width / 4;
    EXPECT_LT((path.at(k).q - (nodes[k] + offset)).norm(), 1e-14);
  }
}

TEST(ConfigurationPath, DerivativesAreExact) {
  std::mt19937_64 random(7);
  constexpr double step = 1e-6;
  for (const auto& path : all_paths()) {
    for (int n = 0; n < 2000; ++n) {
      const double s = std::uniform_real_distribution<double>(step, path.length() - step)(random);
      if (path.stops_at_nodes() && std::abs(s - std::round(s)) < 2 * step) continue;
      const auto point = path.at(s);
      const Vec3 numeric_first = (path.at(s + step).q - path.at(s - step).q) / (2 * step);
      const Vec3 numeric_second = (path.at(s + step).dq - path.at(s - step).dq) / (2 * step);
      ASSERT_LT((numeric_first - point.dq).cwiseAbs().maxCoeff(), 1e-8) << s;
      ASSERT_LT((numeric_second - point.ddq).cwiseAbs().maxCoeff(), 1e-6) << s;
    }
  }
}

TEST(ConfigurationPath, BlendAndCubicAreContinuouslyDifferentiable) {
  for (const auto& path : {ConfigurationPath::blend(nodes), ConfigurationPath::cubic(nodes)}) {
    for (const double s : {0.8, 1.0, 1.2, 1.8, 2.0, 2.2}) {
      const double eps = 1e-10;
      EXPECT_LT((path.at(s - eps).dq - path.at(s + eps).dq).norm(), 1e-8) << s;
    }
  }
  const auto linear = ConfigurationPath::linear(nodes);
  EXPECT_TRUE(linear.stops_at_nodes());
  EXPECT_GT((linear.at(1 - 1e-9).dq - linear.at(1 + 1e-9).dq).norm(), 0.1);
}

TEST(ConfigurationPath, ChosenCubicDerivativesRestAtTheEndsAndNeverOvershoot) {
  const auto path = ConfigurationPath::cubic(nodes);
  EXPECT_EQ(path.at(0).dq, Vec3::Zero());
  EXPECT_EQ(path.at(3).dq, Vec3::Zero());
  for (int k = 0; k < 3; ++k) {
    const Vec3 low = nodes[k].cwiseMin(nodes[k + 1]), high = nodes[k].cwiseMax(nodes[k + 1]);
    for (int j = 0; j <= 100; ++j) {
      const Vec3 q = path.at(k + j / 100.0).q;
      EXPECT_TRUE((q.array() >= low.array() - 1e-12).all() &&
                  (q.array() <= high.array() + 1e-12).all())
          << "segment " << k << " at " << j;
    }
  }
}

TEST(ConfigurationPath, BadInputIsNamed) {
  EXPECT_THROW(ConfigurationPath::linear({nodes[0]}), std::invalid_argument);
  EXPECT_THROW(ConfigurationPath::blend(nodes, 0.7), std::invalid_argument);
  try {
    ConfigurationPath::cubic(nodes, {Vec3::Zero()});
    FAIL();
  } catch (const std::invalid_argument& error) {
    EXPECT_STREQ(error.what(), "derivatives: 1 given for 4 nodal points; give one per node");
  }
}

TEST(ToolPath, LinePolylineAndArcGeometry) {
  const auto line = exmo::ToolPath::line({2.5, -1.2}, {1.7, -1.2});
  EXPECT_DOUBLE_EQ(line.length(), 0.8);
  EXPECT_LT((line.at(0.3).position - Vec2(2.2, -1.2)).norm(), 1e-14);
  EXPECT_LT((line.at(0.3).tangent - Vec2(-1, 0)).norm(), 1e-14);

  const auto polyline = exmo::ToolPath::polyline({{0, 0}, {1, 0}, {1, 1}, {1, 2}});
  EXPECT_DOUBLE_EQ(polyline.length(), 3.0);
  EXPECT_EQ(polyline.corners(), std::vector<double>{1.0});  // (1, 1) is straight on
  EXPECT_LT((polyline.at(1.5).position - Vec2(1, 0.5)).norm(), 1e-14);

  const auto arc = exmo::ToolPath::arc({2, -1}, 0.5, 0.0, M_PI / 2);
  EXPECT_NEAR(arc.length(), M_PI / 4, 1e-15);
  const auto mid = arc.at(arc.length() / 2);
  EXPECT_LT((mid.position - Vec2(2 + 0.5 * std::sqrt(0.5), -1 + 0.5 * std::sqrt(0.5))).norm(),
            1e-14);
  EXPECT_DOUBLE_EQ(mid.curvature, 2.0);
  const double step = 1e-6;
  const Vec2 numeric_tangent =
      (arc.at(0.3 + step).position - arc.at(0.3 - step).position) / (2 * step);
  EXPECT_LT((numeric_tangent - arc.at(0.3).tangent).norm(), 1e-9);
  EXPECT_THROW(exmo::ToolPath::polyline({{0, 0}, {0, 0}}), std::invalid_argument);
  EXPECT_THROW(exmo::ToolPath::arc({0, 0}, 0.0, 0, 1), std::invalid_argument);
}

TEST(ToolMotion, CylinderDerivativesMatchFiniteDifferencesOfTheIk) {
  const exmo::Kinematics kinematics(exmo::load_machine("exact"));
  // A straight dig stroke with the bucket angle turning linearly along it.
  const auto path = exmo::ToolPath::line({2.6, -0.6}, {1.8, -0.9});
  const double phi_start = -2.2, phi_rate = 0.4;  // rad, rad per metre
  const auto motion_at = [&](double l) {
    const auto point = path.at(l);
    return exmo::ToolMotion{{point.position.x(), point.position.y(), phi_start + phi_rate * l},
                            {point.tangent.x(), point.tangent.y(), phi_rate},
                            Vec3::Zero()};
  };
  const auto lengths_at = [&](double l) {
    Vec3 lengths;
    EXPECT_TRUE(kinematics.cylinders_from_tool(motion_at(l).pose, lengths).ok());
    return lengths;
  };
  constexpr double step = 1e-4;
  for (double l = 0.1; l < path.length() - 0.1; l += 0.1) {
    exmo::PathPoint cylinders, joints;
    ASSERT_TRUE(exmo::cylinders_from_tool_motion(kinematics, motion_at(l), cylinders, joints).ok());
    const Vec3 numeric_first = (lengths_at(l + step) - lengths_at(l - step)) / (2 * step);
    const Vec3 numeric_second =
        (lengths_at(l + step) - 2 * lengths_at(l) + lengths_at(l - step)) / (step * step);
    EXPECT_LT((cylinders.q - lengths_at(l)).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((numeric_first - cylinders.dq).cwiseAbs().maxCoeff(), 1e-7) << l;
    EXPECT_LT((numeric_second - cylinders.ddq).cwiseAbs().maxCoeff(), 1e-4) << l;
  }
}

}  // namespace

namespace {

TEST(PathEvaluation, DoesNotAllocate) {
  const exmo::Kinematics kinematics(exmo::load_machine("exact"));
  const auto cubic = ConfigurationPath::cubic(nodes);
  const auto blend = ConfigurationPath::blend(nodes);
  const auto line = exmo::ToolPath::polyline({{2.4, -1.1}, {2.0, -1.1}, {1.6, -1.1}});
  const exmo::ConfigurationDrivePath drive(kinematics, ConfigurationPath::cubic(nodes),
                                           exmo::Space::Cylinders);
  const exmo::ToolDrivePath tool(kinematics, line, {0.0, 0.8}, {-2.2, -2.3}, false);
  const std::size_t before = exmo::testing::allocations();
  double checksum = 0.0;
  for (int n = 0; n <= 1000; ++n) {
    const double s = 3.0 * n / 1000;
    exmo::DrivePoint point;
    drive.evaluate(s, point);
    tool.evaluate(0.8 * n / 1000, point);
    checksum += cubic.at(s).q.sum() + blend.at(s).dq.sum() + line.at(0.8 * n / 1000).position.x() +
                point.cylinders.ddq.sum();
  }
  EXPECT_EQ(exmo::testing::allocations(), before);
  EXPECT_TRUE(std::isfinite(checksum));
}

}  // namespace
