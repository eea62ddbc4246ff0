// time_optimal on PTP2's own paths (linear, blend, cubic in cylinder space) against an
// independent reference: a phase-plane solve of the same piecewise polynomial by numerical
// integration (the forward and backward passes of Bobrow's method) on a fine grid with points
// at every node and blend end, the derivatives taken from the side of each interval. The
// reference shares no code with the reachability solver: its acceleration bound is found by
// bisection on ṡ², its passes integrate the extreme s̈ explicitly.
//
// EXMO_TIME_OPTIMAL_REPORT=1 prints every path's durations and the largest ratios to the
// limits found between the samples.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "exmo/exmo.hpp"

namespace {

using exmo::ConfigurationDrivePath;
using exmo::ConfigurationPath;
using exmo::CylinderLimits;
using exmo::Interpolation;
using exmo::PathPoint;
using exmo::Side;
using exmo::TimeLaw;
using exmo::Vec3;

//! The accuracy target against the reference.
constexpr double optimum_tolerance = 0.005;
//! The reference's own discretization error is below this (it converges as 1/points).
constexpr double reference_slack = 0.002;
//! Reference grid points per unit s between events.
constexpr int reference_points_per_unit = 3000;
constexpr int random_paths = 20;
//! Relative slack on the continuous-time limit checks: rounding only.
constexpr double continuous_tolerance = 1e-7;

const exmo::Machine& machine() {
  static const exmo::Machine preset = exmo::load_machine("exact");
  return preset;
}

const exmo::Kinematics& kinematics() {
  static const exmo::Kinematics solver(machine());
  return solver;
}

bool report() { return std::getenv("EXMO_TIME_OPTIMAL_REPORT") != nullptr; }

//! Where the reference puts grid points on both sides: nodes, and the ends of each blend.
std::vector<double> events_of(const ConfigurationPath& path, double half_width) {
  std::vector<double> events{0.0};
  for (int k = 1; k < path.segments(); ++k) {
    if (path.interpolation() == Interpolation::Blend) {
      events.insert(events.end(), {k - half_width, k + half_width});
    } else {
      events.push_back(k);
    }
  }
  events.push_back(path.segments());
  events.erase(std::unique(events.begin(), events.end()), events.end());
  return events;
}

//! The range of s̈ that keeps every |L_i' s̈ + L_i'' x| ≤ a_i; empty (lo > hi) when none does.
void acceleration_range(const PathPoint& p, double x, const CylinderLimits& limits, double& lo,
                        double& hi) {
  lo = -std::numeric_limits<double>::infinity();
  hi = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    const double a = limits.max_acceleration[i];
    const double bias = p.ddq[i] * x;
    if (std::abs(p.dq[i]) < 1e-12) {
      if (std::abs(bias) > a) lo = std::numeric_limits<double>::infinity();
      continue;
    }
    const double one = (a - bias) / p.dq[i], other = (-a - bias) / p.dq[i];
    lo = std::max(lo, std::min(one, other));
    hi = std::min(hi, std::max(one, other));
  }
}

//! The largest ṡ² at a point: speed, pump, and (by bisection) some admissible s̈.
double velocity_limit(const PathPoint& p, const CylinderLimits& limits) {
  double bound = std::numeric_limits<double>::infinity();
  double flow = 0.0;
  for (int i = 0; i < 3; ++i) {
    if (p.dq[i] != 0.0) bound = std::min(bound, std::pow(limits.max_speed[i] / p.dq[i], 2));
    flow += (p.dq[i] > 0.0 ? limits.extend_area[i] : limits.retract_area[i]) * std::abs(p.dq[i]);
  }
  if (limits.pump_flow_m3s > 0.0 && flow > 0.0) {
    bound = std::min(bound, std::pow(limits.pump_flow_m3s / flow, 2));
  }
  double lo = 0.0, hi = std::isfinite(bound) ? bound : 1e6;
  double u_lo = 0.0, u_hi = 0.0;
  acceleration_range(p, hi, limits, u_lo, u_hi);
  if (u_lo <= u_hi) return hi;
  for (int iteration = 0; iteration < 60; ++iteration) {
    const double middle = 0.5 * (lo + hi);
    acceleration_range(p, middle, limits, u_lo, u_hi);
    (u_lo <= u_hi ? lo : hi) = middle;
  }
  return lo;
}

//! The reference duration: rest to rest, and at rest at every node of a linear path.
double reference_duration(const ConfigurationPath& path, double half_width,
                          const CylinderLimits& limits) {
  const std::vector<double> events = events_of(path, half_width);
  const bool stops = path.interpolation() == Interpolation::Linear;
  std::vector<double> s;
  std::vector<PathPoint> points;
  std::vector<double> bound;
  for (std::size_t e = 0; e + 1 < events.size(); ++e) {
    const double start = events[e], end = events[e + 1];
    const int n = std::max(50, static_cast<int>(reference_points_per_unit * (end - start)));
    for (int j = 0; j <= n; ++j) {
      const double at = j == n ? end : start + (end - start) * j / n;
      s.push_back(at);
      points.push_back(path.at(at, j == n ? Side::Before : Side::After));
      const bool rest =
          (j == 0 && (e == 0 || stops)) || (j == n && (e + 2 == events.size() || stops));
      bound.push_back(rest ? 0.0 : velocity_limit(points.back(), limits));
    }
  }
  // Forward: the greatest s̈ from each point; backward: the least s̈ into each point.
  const std::size_t n = s.size();
  std::vector<double> x = bound;
  x[0] = 0.0;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const double delta = s[k + 1] - s[k];
    if (delta == 0.0) {
      x[k + 1] = std::min(x[k + 1], x[k]);
      continue;
    }
    double lo = 0.0, hi = 0.0;
    acceleration_range(points[k], x[k], limits, lo, hi);
    x[k + 1] = std::min(x[k + 1], std::max(0.0, x[k] + 2.0 * delta * hi));
  }
  for (std::size_t k = n - 1; k-- > 0;) {
    const double delta = s[k + 1] - s[k];
    if (delta == 0.0) {
      x[k] = std::min(x[k], x[k + 1]);
      continue;
    }
    double lo = 0.0, hi = 0.0;
    acceleration_range(points[k + 1], x[k + 1], limits, lo, hi);
    x[k] = std::min(x[k], std::max(0.0, x[k + 1] - 2.0 * delta * lo));
  }
  double duration = 0.0;
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const double delta = s[k + 1] - s[k];
    if (delta > 0.0) duration += 2.0 * delta / (std::sqrt(x[k]) + std::sqrt(x[k + 1]));
  }
  return duration;
}

//! A random PTP2 program's nodes: 3 to 8 points inside the strokes, no two alike.
std::vector<Vec3> random_nodes(std::mt19937_64& random) {
  const Vec3 low = machine().min_coordinates(), high = machine().max_coordinates();
  std::uniform_int_distribution<int> count(3, 8);
  std::uniform_real_distribution<double> unit(0.1, 0.9);
  std::vector<Vec3> nodes(count(random));
  for (Vec3& node : nodes) {
    for (int i = 0; i < 3; ++i) node[i] = low[i] + unit(random) * (high[i] - low[i]);
  }
  return nodes;
}

ConfigurationPath make_path(Interpolation interpolation, const std::vector<Vec3>& nodes) {
  switch (interpolation) {
    case Interpolation::Blend:
      return ConfigurationPath::blend(nodes);
    case Interpolation::Cubic:
      return ConfigurationPath::cubic(nodes);
    case Interpolation::Linear:
      break;
  }
  return ConfigurationPath::linear(nodes);
}

//! The largest ratios to the limits along the law, every `step` of time, with the path's exact
//! derivatives from the side the law is moving into: acceleration, and speed or pump.
void continuous_ratios(const ConfigurationPath& path, const TimeLaw& law,
                       const CylinderLimits& limits, double step, double& acceleration,
                       double& speed) {
  acceleration = speed = 0.0;
  const int steps = static_cast<int>(std::ceil(law.duration() / step));
  for (int j = 0; j <= steps; ++j) {
    const TimeLaw::Sample sample = law.evaluate(std::min(j * step, law.duration()));
    const PathPoint p = path.at(sample.s);
    const Vec3 rates = p.dq * sample.sdot;
    for (int i = 0; i < 3; ++i) {
      const double a = p.dq[i] * sample.sddot + p.ddq[i] * sample.sdot * sample.sdot;
      acceleration = std::max(acceleration, std::abs(a) / limits.max_acceleration[i]);
      speed = std::max(speed, std::abs(rates[i]) / limits.max_speed[i]);
    }
    if (limits.pump_flow_m3s > 0.0) {
      speed = std::max(speed, limits.flow(rates) / limits.pump_flow_m3s);
    }
  }
}

std::string validation_failure(const ConfigurationDrivePath& drive, const TimeLaw& law,
                               double sample_time, const CylinderLimits& limits) {
  try {
    const exmo::SetPointTable table = exmo::sample_table(kinematics(), drive, law, sample_time);
    exmo::validate(table, machine(), limits);
  } catch (const exmo::Error& error) {
    return error.what();
  }
  return "";
}

class RandomPtp2Paths : public ::testing::TestWithParam<Interpolation> {};

TEST_P(RandomPtp2Paths, WithinHalfAPercentOfTheReferenceAndNoLimitBrokenBetweenSamples) {
  const Interpolation interpolation = GetParam();
  const CylinderLimits limits = CylinderLimits::from(machine());
  std::mt19937_64 random(20261216);
  double worst_gap = 0.0, worst_acceleration = 0.0, worst_speed = 0.0;
  for (int trial = 0; trial < random_paths; ++trial) {
    const std::vector<Vec3> nodes = random_nodes(random);
    const ConfigurationPath path = make_path(interpolation, nodes);
    const ConfigurationDrivePath drive(kinematics(), path, exmo::Space::Cylinders);
    const TimeLaw law = exmo::time_optimal_law(drive, limits, 1000);
    const double reference = reference_duration(path, ConfigurationPath::default_blend, limits);
    const double gap = law.duration() / reference - 1.0;
    worst_gap = std::max(worst_gap, gap);
    EXPECT_LE(gap, optimum_tolerance)
        << "trial " << trial << ": " << law.duration() << " s vs " << reference << " s";
    EXPECT_GE(gap, -reference_slack) << "trial " << trial << ": faster than the reference";
    // Between the samples of a 1 ms table, every 0.05 ms.
    double acceleration = 0.0, speed = 0.0;
    continuous_ratios(path, law, limits, 5e-5, acceleration, speed);
    worst_acceleration = std::max(worst_acceleration, acceleration);
    worst_speed = std::max(worst_speed, speed);
    EXPECT_LE(acceleration, 1.0 + continuous_tolerance) << "trial " << trial;
    EXPECT_LE(speed, 1.0 + continuous_tolerance) << "trial " << trial;
    for (const double sample_time : {1e-3, 1e-2}) {
      EXPECT_EQ(validation_failure(drive, law, sample_time, limits), "")
          << "trial " << trial << " at " << sample_time << " s";
    }
    if (report()) {
      std::cout << name(interpolation) << " trial " << trial << ": " << nodes.size()
                << " nodes, exmo " << law.duration() << " s, reference " << reference << " s, gap "
                << 100.0 * gap << " %, acceleration ratio " << acceleration << ", speed/pump ratio "
                << speed << "\n";
    }
  }
  if (report()) {
    std::cout << name(interpolation) << ": worst gap " << 100.0 * worst_gap
              << " %, worst acceleration ratio " << worst_acceleration
              << ", worst speed/pump ratio " << worst_speed << "\n";
  }
}

INSTANTIATE_TEST_SUITE_P(Interpolations, RandomPtp2Paths,
                         ::testing::Values(Interpolation::Linear, Interpolation::Blend,
                                           Interpolation::Cubic),
                         [](const ::testing::TestParamInfo<Interpolation>& info) {
                           return std::string(name(info.param));
                         });

TEST(TimeOptimalPaths, CoarseGridsBreakNoLimitBetweenSamples) {
  // Long intervals: cylinders turn back inside them (the pump's flow changes its cubic there)
  // and the margins the constraints keep for what lies between the grid points are wide, some
  // so wide that the coarse bound x ≤ limit² / max p² replaces them. The law must still break
  // no limit between samples and be no faster than the optimum. A weaker pump than the
  // preset's makes the flow bind on most of each path.
  CylinderLimits limits = CylinderLimits::from(machine());
  limits.pump_flow_m3s *= 0.3;
  std::mt19937_64 random(20261217);
  for (int trial = 0; trial < 6; ++trial) {
    const ConfigurationPath path = ConfigurationPath::cubic(random_nodes(random));
    const ConfigurationDrivePath drive(kinematics(), path, exmo::Space::Cylinders);
    const double reference = reference_duration(path, ConfigurationPath::default_blend, limits);
    for (const int grid_points : {40, 150}) {
      const TimeLaw law = exmo::time_optimal_law(drive, limits, grid_points);
      EXPECT_GE(law.duration() / reference - 1.0, -reference_slack)
          << "trial " << trial << ", " << grid_points << " points: faster than the optimum";
      double acceleration = 0.0, speed = 0.0;
      continuous_ratios(path, law, limits, 5e-5, acceleration, speed);
      EXPECT_LE(acceleration, 1.0 + continuous_tolerance)
          << "trial " << trial << ", " << grid_points << " points";
      EXPECT_LE(speed, 1.0 + continuous_tolerance)
          << "trial " << trial << ", " << grid_points << " points";
    }
  }
}

TEST(TimeOptimalPaths, CuspWhereEveryCylinderTurnsBack) {
  // Every coordinate turns back at node 1, so the cubic's dL/ds is zero there for all three
  // cylinders: only the curvature bounds ṡ, |L''| ṡ² ≤ a.
  const std::vector<Vec3> nodes{{1.0, 1.2, 1.0}, {1.15, 1.35, 1.1}, {1.05, 1.25, 1.02}};
  const ConfigurationPath path = ConfigurationPath::cubic(nodes);
  ASSERT_EQ(path.at(1.0).dq, Vec3::Zero());
  const ConfigurationDrivePath drive(kinematics(), path, exmo::Space::Cylinders);
  const CylinderLimits limits = CylinderLimits::from(machine());
  const TimeLaw law = exmo::time_optimal_law(drive, limits, 1000);
  const double reference = reference_duration(path, ConfigurationPath::default_blend, limits);
  EXPECT_NEAR(law.duration() / reference, 1.0, optimum_tolerance);
  double acceleration = 0.0, speed = 0.0;
  continuous_ratios(path, law, limits, 5e-5, acceleration, speed);
  EXPECT_LE(acceleration, 1.0 + continuous_tolerance);
  EXPECT_LE(speed, 1.0 + continuous_tolerance);
  EXPECT_EQ(validation_failure(drive, law, 1e-3, limits), "");
}

TEST(TimeOptimalPaths, OneSidedDerivativesAtNodesAndBlendEnds) {
  const std::vector<Vec3> nodes{{1.0, 1.2, 1.0}, {1.2, 1.3, 1.1}, {1.1, 1.5, 1.05}};
  const ConfigurationPath cubic = ConfigurationPath::cubic(nodes);
  // At the node the cubic's dq is continuous and its ddq jumps; Before is the first segment's
  // end, After the second's start.
  const PathPoint before = cubic.at(1.0, Side::Before), after = cubic.at(1.0, Side::After);
  EXPECT_LT((before.dq - after.dq).norm(), 1e-12);
  EXPECT_GT((before.ddq - after.ddq).norm(), 0.1);
  EXPECT_LT((before.ddq - cubic.at(1.0 - 1e-9).ddq).norm(), 1e-6);
  EXPECT_LT((after.ddq - cubic.at(1.0 + 1e-9).ddq).norm(), 1e-6);
  EXPECT_EQ(cubic.breaks(), std::vector<double>({1.0}));
  const ConfigurationPath blend = ConfigurationPath::blend(nodes, 0.25);
  EXPECT_EQ(blend.breaks(), std::vector<double>({0.75, 1.25}));
  EXPECT_EQ(blend.at(0.75, Side::Before).ddq, Vec3::Zero());
  EXPECT_NE(blend.at(0.75, Side::After).ddq, Vec3::Zero());
  EXPECT_NE(blend.at(1.25, Side::Before).ddq, Vec3::Zero());
  EXPECT_EQ(blend.at(1.25, Side::After).ddq, Vec3::Zero());
  // A half-width of 0.5 makes one break between two blends.
  EXPECT_EQ(ConfigurationPath::blend({nodes[0], nodes[1], nodes[2], {1.3, 1.4, 1.0}}, 0.5).breaks(),
            std::vector<double>({0.5, 1.5, 2.5}));
  const ConfigurationPath linear = ConfigurationPath::linear(nodes);
  EXPECT_EQ(linear.at(1.0, Side::Before).dq, nodes[1] - nodes[0]);
  EXPECT_EQ(linear.at(1.0, Side::After).dq, nodes[2] - nodes[1]);
}

}  // namespace
