#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <stdexcept>
#include <string>

#include "exmo/exmo.hpp"

namespace {

using exmo::CylinderLimits;
using exmo::PathGrid;
using exmo::TimeLaw;
using exmo::Vec3;

//! Relative tolerance of the closed-form durations (the accuracy target).
constexpr double optimum_tolerance = 0.005;
//! Relative tolerance of every limit check along a law.
constexpr double limit_tolerance = 1e-9;
//! s, the step of the dense limit checks.
constexpr double check_step = 1e-3;
constexpr int random_paths = 200;

//! dL/ds and d²L/ds² at any s: the path the test knows exactly.
using Derivatives = std::function<void(double s, Vec3& first, Vec3& second)>;

CylinderLimits test_limits(double pump_flow_m3s = 0.0) {
  CylinderLimits limits;
  limits.max_speed = {0.25, 0.30, 0.35};
  limits.max_acceleration = {1.0, 1.2, 1.5};
  limits.pump_flow_m3s = pump_flow_m3s;
  limits.extend_area = {3e-3, 2e-3, 1e-3};
  limits.retract_area = {2e-3, 1.5e-3, 0.8e-3};
  return limits;
}

PathGrid sample(const Derivatives& derivatives, double length, int points) {
  PathGrid grid;
  for (int k = 0; k < points; ++k) {
    const double s = length * k / (points - 1);
    Vec3 first, second;
    derivatives(s, first, second);
    grid.s.push_back(s);
    grid.first.push_back(first);
    grid.second.push_back(second);
  }
  return grid;
}

Derivatives straight(const Vec3& direction) {
  return [direction](double, Vec3& first, Vec3& second) {
    first = direction;
    second.setZero();
  };
}

//! L_i(s) = c_i + r_i sin(w_i s + p_i).
Derivatives sine_path(const Vec3& amplitude, const Vec3& frequency, const Vec3& phase) {
  return [=](double s, Vec3& first, Vec3& second) {
    for (int i = 0; i < 3; ++i) {
      const double angle = frequency[i] * s + phase[i];
      first[i] = amplitude[i] * frequency[i] * std::cos(angle);
      second[i] = -amplitude[i] * frequency[i] * frequency[i] * std::sin(angle);
    }
  };
}

//! The largest ratio of cylinder speed, pump flow and acceleration to their limits along the
//! law, every check_step and at the end, with the path's exact derivatives.
double worst_limit_ratio(const TimeLaw& law, const Derivatives& derivatives,
                         const CylinderLimits& limits) {
  double worst = 0.0;
  const int steps = static_cast<int>(std::ceil(law.duration() / check_step));
  for (int j = 0; j <= steps; ++j) {
    const TimeLaw::Sample sample = law.evaluate(std::min(j * check_step, law.duration()));
    Vec3 first, second;
    derivatives(sample.s, first, second);
    double flow = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double speed = first[i] * sample.sdot;
      const double acceleration = first[i] * sample.sddot + second[i] * sample.sdot * sample.sdot;
      worst = std::max(worst, std::abs(speed) / limits.max_speed[i]);
      worst = std::max(worst, std::abs(acceleration) / limits.max_acceleration[i]);
      flow += (speed > 0.0 ? limits.extend_area[i] : limits.retract_area[i]) * std::abs(speed);
    }
    if (limits.pump_flow_m3s > 0.0) worst = std::max(worst, flow / limits.pump_flow_m3s);
  }
  return worst;
}

//! The closed-form optimum of a straight segment of length S with speed cap v, acceleration a
//! and boundary speeds v0, v1 (all in s units).
double straight_optimum(double length, double v, double a, double v0 = 0.0, double v1 = 0.0) {
  const double peak_squared = a * length + 0.5 * (v0 * v0 + v1 * v1);  // triangle's peak²
  if (peak_squared <= v * v) {
    const double peak = std::sqrt(peak_squared);
    return (2.0 * peak - v0 - v1) / a;
  }
  const double ramps = (2.0 * v * v - v0 * v0 - v1 * v1) / (2.0 * a);
  return (2.0 * v - v0 - v1) / a + (length - ramps) / v;
}

std::string error_of(const PathGrid& grid, const CylinderLimits& limits, double start, double end) {
  try {
    exmo::time_optimal(grid, limits, start, end);
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "no error";
}

// d = (0.2, -0.1, 0.05) per unit s: v_eff = min(0.25/0.2, 0.3/0.1, 0.35/0.05) = 1.25 1/s,
// a_eff = min(1/0.2, 1.2/0.1, 1.5/0.05) = 5 1/s². The trapezoid needs S >= v²/a = 0.3125.
const Vec3 direction{0.2, -0.1, 0.05};
constexpr double v_eff = 1.25;
constexpr double a_eff = 5.0;

TEST(TimeOptimalStraight, LongSegmentIsATrapezoid) {
  const double length = 1.0;
  const TimeLaw law = exmo::time_optimal(sample(straight(direction), length, 1000), test_limits());
  EXPECT_NEAR(law.duration(), length / v_eff + v_eff / a_eff, optimum_tolerance * 1.05);
  EXPECT_NEAR(law.duration() / straight_optimum(length, v_eff, a_eff), 1.0, optimum_tolerance);
  EXPECT_NEAR(law.evaluate(0.5 * law.duration()).sdot, v_eff, 1e-3 * v_eff);
  EXPECT_NEAR(law.evaluate(0.1).sddot, a_eff, 1e-3 * a_eff);
  EXPECT_EQ(law.evaluate(0.0).sdot, 0.0);
  EXPECT_NEAR(law.evaluate(law.duration()).s, length, 1e-12);
  EXPECT_NEAR(law.evaluate(law.duration()).sdot, 0.0, 1e-9);
}

TEST(TimeOptimalStraight, ShortSegmentIsATriangle) {
  const double length = 0.2;
  const TimeLaw law = exmo::time_optimal(sample(straight(direction), length, 1000), test_limits());
  const double expected = 2.0 * std::sqrt(length / a_eff);
  EXPECT_NEAR(law.duration() / expected, 1.0, optimum_tolerance);
  EXPECT_NEAR(law.duration() / straight_optimum(length, v_eff, a_eff), 1.0, optimum_tolerance);
  EXPECT_NEAR(law.evaluate(0.5 * law.duration()).sdot, std::sqrt(a_eff * length), 1e-2);
}

TEST(TimeOptimalStraight, PumpLimitBinds) {
  // The bucket stands still (L' = 0). Flow per unit sdot: 3e-3·0.2 (boom extends, piston)
  // + 1.5e-3·0.1 (arm retracts, annulus) = 7.5e-4 m³, so Q = 3e-4 m³/s caps sdot at 0.4,
  // below the speed cap 1.25.
  const Vec3 d{0.2, -0.1, 0.0};
  const double pump_cap = 3e-4 / 7.5e-4;
  const double length = 1.0;
  const CylinderLimits limits = test_limits(3e-4);
  const TimeLaw law = exmo::time_optimal(sample(straight(d), length, 1000), limits);
  EXPECT_NEAR(law.duration() / (length / pump_cap + pump_cap / a_eff), 1.0, optimum_tolerance);
  EXPECT_NEAR(law.evaluate(0.5 * law.duration()).sdot, pump_cap, 1e-3 * pump_cap);
  EXPECT_LE(worst_limit_ratio(law, straight(d), limits), 1.0 + limit_tolerance);
}

TEST(TimeOptimalStraight, NonZeroBoundarySpeeds) {
  const double length = 1.0;
  const double v0 = 0.5;
  const double v1 = 1.0;
  const TimeLaw law =
      exmo::time_optimal(sample(straight(direction), length, 1000), test_limits(), v0, v1);
  // (1.25 − 0.5)/5 + (1.25 − 1)/5 + (1 − 0.13125 − 0.05625)/1.25 = 0.85 s.
  EXPECT_NEAR(law.duration() / 0.85, 1.0, optimum_tolerance);
  EXPECT_NEAR(law.duration() / straight_optimum(length, v_eff, a_eff, v0, v1), 1.0,
              optimum_tolerance);
  EXPECT_NEAR(law.evaluate(0.0).sdot, v0, 1e-4 * v0);
  EXPECT_NEAR(law.evaluate(law.duration()).sdot, v1, 1e-4 * v1);
  // A short segment with a fast start: a triangle from v0 to a peak and down to rest.
  const TimeLaw short_law =
      exmo::time_optimal(sample(straight(direction), 0.1, 1000), test_limits(), v0, 0.0);
  EXPECT_NEAR(short_law.duration() / straight_optimum(0.1, v_eff, a_eff, v0, 0.0), 1.0,
              optimum_tolerance);
}

TEST(TimeOptimalErrors, InfeasibleBoundarySpeedsAreNamed) {
  const PathGrid grid = sample(straight(direction), 0.1, 200);
  const CylinderLimits limits = test_limits();
  // Stopping from sdot = 1.2 at a = 5 takes 1.44/10 = 0.144 > 0.1.
  const std::string too_fast = error_of(grid, limits, 1.2, 0.0);
  EXPECT_NE(too_fast.find("start speed sdot = 1.2"), std::string::npos) << too_fast;
  EXPECT_NE(too_fast.find("too fast to slow down"), std::string::npos) << too_fast;
  // Reaching sdot = 1.2 from rest needs 0.144 as well.
  const std::string unreachable = error_of(grid, limits, 0.0, 1.2);
  EXPECT_NE(unreachable.find("end speed sdot = 1.2"), std::string::npos) << unreachable;
  EXPECT_NE(unreachable.find("cannot be reached from the start speed"), std::string::npos)
      << unreachable;
  // Above the speed cap 1.25 at the boundary itself.
  const std::string above = error_of(grid, limits, 0.0, 2.0);
  EXPECT_NE(above.find("end speed sdot = 2 exceeds the largest admissible sdot = 1.25"),
            std::string::npos)
      << above;
  EXPECT_NE(error_of(grid, limits, 2.0, 0.0).find("start speed sdot = 2 exceeds"),
            std::string::npos);
  // A forced stop in the middle that the end speed cannot be regained after.
  PathGrid stop = grid;
  stop.max_sdot_squared.assign(stop.s.size(), 1e9);
  stop.max_sdot_squared[150] = 0.0;
  const std::string regain = error_of(stop, limits, 0.0, 1.0);
  EXPECT_NE(regain.find("end speed sdot = 1 at s = 0.1 cannot be reached: at grid point"),
            std::string::npos)
      << regain;
}

TEST(TimeOptimalErrors, MalformedInputIsNamed) {
  PathGrid grid = sample(straight(direction), 1.0, 10);
  grid.second.pop_back();
  EXPECT_NE(error_of(grid, test_limits(), 0, 0).find("10 points but 10 first and 9 second"),
            std::string::npos);
  grid = sample(straight(direction), 1.0, 10);
  std::swap(grid.s[3], grid.s[4]);
  EXPECT_NE(error_of(grid, test_limits(), 0, 0).find("the grid decreases"), std::string::npos);
  CylinderLimits limits = test_limits();
  limits.max_acceleration[1] = 0.0;
  EXPECT_NE(error_of(sample(straight(direction), 1.0, 10), limits, 0, 0)
                .find("the arm cylinder's max_acceleration is 0"),
            std::string::npos);
  const PathGrid still = sample(straight(Vec3::Zero()), 1.0, 10);
  EXPECT_NE(error_of(still, test_limits(), 0, 0).find("nothing bounds sdot"), std::string::npos);
  EXPECT_NE(error_of(sample(straight(direction), 1.0, 10), test_limits(), -1.0, 0)
                .find("start speed sdot = -1 is not >= 0"),
            std::string::npos);
}

TEST(TimeOptimalCorner, ForcedStopMakesSdotReachZero) {
  const int points = 1001;
  PathGrid grid = sample(straight(direction), 1.0, points);
  grid.max_sdot_squared.assign(points, std::numeric_limits<double>::infinity());
  grid.max_sdot_squared[500] = 0.0;
  const TimeLaw law = exmo::time_optimal(grid, test_limits());
  EXPECT_EQ(law.sdot_squared()[500], 0.0);
  EXPECT_EQ(law.evaluate(law.times()[500]).sdot, 0.0);
  // Two rest-to-rest halves of length 0.5, each a trapezoid (0.5 >= 0.3125).
  EXPECT_NEAR(law.duration() / (2.0 * straight_optimum(0.5, v_eff, a_eff)), 1.0, optimum_tolerance);
}

TEST(TimeOptimalCorner, PolylineCornerAsTwoPointsWithTheSameS) {
  // L' is d1 on s in [0, 0.5] and d2 on [0.5, 1]; the corner is two grid points at s = 0.5.
  const Vec3 d1{0.2, -0.1, 0.05};
  const Vec3 d2{-0.05, 0.25, 0.1};  // v_eff = min(5, 1.2, 3.5) = 1.2, a_eff = min(20, 4.8, 15)
  PathGrid grid;
  for (int k = 0; k <= 500; ++k) {
    grid.s.push_back(0.5 * k / 500);
    grid.first.push_back(d1);
  }
  for (int k = 0; k <= 500; ++k) {
    grid.s.push_back(0.5 + 0.5 * k / 500);
    grid.first.push_back(d2);
  }
  grid.second.assign(grid.s.size(), Vec3::Zero());
  grid.max_sdot_squared.assign(grid.s.size(), std::numeric_limits<double>::infinity());
  grid.max_sdot_squared[500] = grid.max_sdot_squared[501] = 0.0;
  const TimeLaw law = exmo::time_optimal(grid, test_limits());
  const double expected = straight_optimum(0.5, 1.25, 5.0) + straight_optimum(0.5, 1.2, 4.8);
  EXPECT_NEAR(law.duration() / expected, 1.0, optimum_tolerance);
  const Derivatives polyline = [&](double s, Vec3& first, Vec3& second) {
    first = s < 0.5 ? d1 : d2;
    second.setZero();
  };
  EXPECT_LE(worst_limit_ratio(law, polyline, test_limits()), 1.0 + limit_tolerance);
  // Without the forced stop the two points are a break: ṡ goes on through it, unchanged.
  grid.max_sdot_squared[500] = grid.max_sdot_squared[501] = 1.0;
  const TimeLaw through = exmo::time_optimal(grid, test_limits());
  EXPECT_GT(through.sdot_squared()[500], 0.0);
  EXPECT_EQ(through.sdot_squared()[500], through.sdot_squared()[501]);
  EXPECT_EQ(through.times()[500], through.times()[501]);
}

TEST(TimeOptimalLimits, CurvedPathBreaksNoLimitBetweenGridPoints) {
  const Derivatives path = sine_path({0.15, 0.2, 0.18}, {3.0, 5.0, 7.0}, {0.3, -1.0, 2.0});
  const exmo::Machine machine = exmo::load_machine("exact");
  for (const CylinderLimits& limits :
       {test_limits(), test_limits(2e-4), CylinderLimits::from(machine)}) {
    const TimeLaw law = exmo::time_optimal(sample(path, 1.0, 1000), limits);
    EXPECT_LE(worst_limit_ratio(law, path, limits), 1.0 + limit_tolerance);
    // Near optimal: a 4x finer grid is faster by well under 0.5%.
    const TimeLaw fine = exmo::time_optimal(sample(path, 1.0, 4000), limits);
    EXPECT_NEAR(law.duration() / fine.duration(), 1.0, optimum_tolerance);
  }
}

TEST(TimeOptimalRandom, RandomSmoothPathsBreakNoLimit) {
  std::mt19937_64 random(20240603);
  std::uniform_real_distribution<double> amplitude(0.02, 0.25);
  std::uniform_real_distribution<double> frequency(0.5, 8.0);
  std::uniform_real_distribution<double> phase(-3.1, 3.1);
  std::uniform_real_distribution<double> pump(1e-4, 1e-3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < random_paths; ++trial) {
    const Derivatives path = sine_path({amplitude(random), amplitude(random), amplitude(random)},
                                       {frequency(random), frequency(random), frequency(random)},
                                       {phase(random), phase(random), phase(random)});
    const CylinderLimits limits = test_limits(unit(random) < 0.3 ? 0.0 : pump(random));
    const TimeLaw law = exmo::time_optimal(sample(path, 1.0, 500), limits);
    ASSERT_LE(worst_limit_ratio(law, path, limits), 1.0 + limit_tolerance) << "trial " << trial;
    // Speed-only lower bound: ∫ ds / sdot_max(s), midpoint rule on a fine grid.
    double lower_bound = 0.0;
    constexpr int quadrature = 20000;
    for (int j = 0; j < quadrature; ++j) {
      Vec3 first, second;
      path((j + 0.5) / quadrature, first, second);
      double rate = 0.0;  // 1/sdot_max
      double flow = 0.0;
      for (int i = 0; i < 3; ++i) {
        rate = std::max(rate, std::abs(first[i]) / limits.max_speed[i]);
        flow +=
            (first[i] > 0 ? limits.extend_area[i] : limits.retract_area[i]) * std::abs(first[i]);
      }
      if (limits.pump_flow_m3s > 0.0) rate = std::max(rate, flow / limits.pump_flow_m3s);
      lower_bound += rate / quadrature;
    }
    ASSERT_GE(law.duration(), lower_bound * (1.0 - 1e-6)) << "trial " << trial;
  }
}

}  // namespace
