// Known answers for every timing mode (docs/formats.md) on straight cylinder-space paths of the
// `exact` preset, derived by hand, and the online PTP2 stepper's limits, stops and allocations.
//
// The `exact` preset's hydraulics (machines/exact.yaml):
//   max speed        v = (0.25, 0.30, 0.35) m/s      (boom, arm, bucket)
//   max acceleration a = (1.0, 1.2, 1.5) m/s²
//   pump             Q = 40 l/min = 6.6667e-4 m³/s
//   piston areas     π/4·0.063² = 3.11725e-3, π/4·0.063² = 3.11725e-3, π/4·0.050² = 1.96350e-3 m²
//   annulus areas    π/4·(0.063² − 0.035²) = 2.15513e-3 (boom, arm), π/4·(0.05² − 0.03²) =
//                    1.25664e-3 m² (bucket)
// On a straight segment L(s) = L0 + s·d (s ∈ [0, 1], L'' = 0) the path speed ṡ is capped by
// v_i/|d_i| and by Q / Σ A_i|d_i|, and s̈ by a_i/|d_i|. The offline laws take these caps exactly
// on a path straight in cylinder lengths (timing.hpp).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <random>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "allocation_counter.hpp"
#include "exmo/exmo.hpp"

namespace {

using exmo::ConfigurationDrivePath;
using exmo::ConfigurationPath;
using exmo::CylinderLimits;
using exmo::OnlineStepper;
using exmo::StepperOutput;
using exmo::StepperResult;
using exmo::TimeLaw;
using exmo::Vec3;

//! s, the sampling period of every table and of the stepper.
constexpr double sample_time = 0.01;
//! Relative slack on the hand-derived durations of the closed-form laws (pure rounding).
constexpr double exact_tolerance = 1e-9;
//! The accuracy target for time_optimal.
constexpr double optimum_tolerance = 0.005;
//! Relative slack on the stepper's limits (rounding only).
constexpr double stepper_slack = 1e-9;

// The preset's areas and pump, by hand from bore and rod.
const double boom_piston = std::numbers::pi / 4.0 * 0.063 * 0.063;  // 3.11725e-3 m²
const double boom_annulus = std::numbers::pi / 4.0 * (0.063 * 0.063 - 0.035 * 0.035);  // 2.15513e-3
const double bucket_piston = std::numbers::pi / 4.0 * 0.050 * 0.050;  // 1.96350e-3 m²
const double pump = 40e-3 / 60.0;                                     // 6.6667e-4 m³/s

const exmo::Machine& machine() {
  static const exmo::Machine preset = exmo::load_machine("exact");
  return preset;
}

const exmo::Kinematics& kinematics() {
  static const exmo::Kinematics solver(machine());
  return solver;
}

CylinderLimits limits() { return CylinderLimits::from(machine()); }

ConfigurationDrivePath cylinder_path(std::vector<Vec3> nodes) {
  return ConfigurationDrivePath(kinematics(), ConfigurationPath::linear(std::move(nodes)),
                                exmo::Space::Cylinders);
}

//! Samples the law into a table and runs the validator on it against `against`.
void expect_valid_table(const exmo::DrivePath& path, const TimeLaw& law,
                        const CylinderLimits& against) {
  const exmo::SetPointTable table = exmo::sample_table(kinematics(), path, law, sample_time);
  ASSERT_FALSE(table.rows.empty());
  EXPECT_GE(table.duration(), law.duration() - 1e-12);
  EXPECT_LT(table.duration(), law.duration() + sample_time);
  try {
    exmo::validate(table, machine(), against);
  } catch (const exmo::ValidationError& error) {
    ADD_FAILURE() << error.what();
  }
}

//! The rest-to-rest optimum of a straight segment of length 1: a trapezoid in ṡ with cruise
//! speed `cap` and ramps at `acceleration`, or a triangle when 1 < cap²/acceleration.
double straight_optimum(double cap, double acceleration) {
  if (cap * cap >= acceleration) return 2.0 / std::sqrt(acceleration);
  return 1.0 / cap + cap / acceleration;
}

//! The continuous caps of a straight chord d under the preset's limits: (ṡ cap, s̈ cap).
std::pair<double, double> chord_caps(const Vec3& chord, const CylinderLimits& with) {
  double cap = std::numeric_limits<double>::infinity();
  double acceleration = cap;
  double flow = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double magnitude = std::abs(chord[i]);
    if (magnitude == 0.0) continue;
    cap = std::min(cap, with.max_speed[i] / magnitude);
    acceleration = std::min(acceleration, with.max_acceleration[i] / magnitude);
    flow += (chord[i] > 0.0 ? with.extend_area[i] : with.retract_area[i]) * magnitude;
  }
  if (with.pump_flow_m3s > 0.0) cap = std::min(cap, with.pump_flow_m3s / flow);
  return {cap, acceleration};
}

// Segment A: (1.0, 1.2, 1.0) → (1.2, 1.4, 1.1), d = (0.2, 0.2, 0.1), every cylinder extends.
//   speed caps ṡ ≤ min(0.25/0.2, 0.30/0.2, 0.35/0.1) = 1.25 1/s;
//   pump: Σ A|d| = 0.2·3.11725e-3·2 + 0.1·1.96350e-3 = 1.44325e-3 m³, ṡ ≤ Q/1.44325e-3 = 0.461921;
//   acceleration s̈ ≤ min(1.0/0.2, 1.2/0.2, 1.5/0.1) = 5 1/s².
// The pump binds (0.4619 < 1.25); cap²/a = 0.0427 < 1, so the optimum is a trapezoid.
const Vec3 start_a{1.0, 1.2, 1.0};
const Vec3 end_a{1.2, 1.4, 1.1};
const double pump_cap_a = pump / (0.2 * boom_piston * 2.0 + 0.1 * bucket_piston);  // 0.461921
constexpr double speed_cap_a = 1.25;
constexpr double acceleration_cap_a = 5.0;

// Segment B: (1.2, 1.4, 1.1) → (1.1, 1.1, 1.2), d = (−0.1, −0.3, 0.1):
//   speed ṡ ≤ min(0.25/0.1, 0.30/0.3, 0.35/0.1) = 1 1/s; s̈ ≤ min(1/0.1, 1.2/0.3, 1.5/0.1) = 4;
//   pump: 0.1·2.15513e-3 + 0.3·2.15513e-3 + 0.1·1.96350e-3 = 1.05840e-3 m³ → ṡ ≤ 0.62988.
const Vec3 end_b{1.1, 1.1, 1.2};
constexpr double speed_cap_b = 1.0;
constexpr double acceleration_cap_b = 4.0;

// Segment T (triangle): (1.0, 1.2, 1.0) → (1.02, 1.2, 1.0), d = (0.02, 0, 0), boom only:
//   ṡ ≤ min(0.25/0.02 = 12.5, Q/(0.02·3.11725e-3) = 10.6932); s̈ ≤ 1/0.02 = 50.
//   cap²/a = 10.6932²/50 = 2.287 > 1: a triangle.
const Vec3 end_t{1.02, 1.2, 1.0};
constexpr double acceleration_cap_t = 50.0;

// ----------------------------------------------------------------------------------------------
// proportional

TEST(TimingProportional, DurationIsTotalTimeAndSIsLinearInT) {
  // s = S·t/T on segment A: S = 1, T = 25 s, so ṡ = 0.04 1/s from t = 0 to T. The boom then
  // starts at 0.2·0.04 = 0.008 m/s: a jump from rest of 0.8 m/s² over one 10 ms period, inside
  // its 1 m/s² (arm 0.8 < 1.2, bucket 0.4 < 1.5), so the table is valid.
  const ConfigurationDrivePath path = cylinder_path({start_a, end_a});
  const TimeLaw law = exmo::proportional_law(path, 25.0);
  EXPECT_DOUBLE_EQ(law.duration(), 25.0);
  for (const double t : {0.0, 1.0, 6.25, 12.5, 20.0, 25.0}) {
    const TimeLaw::Sample sample = law.evaluate(t);
    EXPECT_NEAR(sample.s, t / 25.0, 1e-15) << "t = " << t;
    EXPECT_NEAR(sample.sdot, 1.0 / 25.0, 1e-15) << "t = " << t;
    EXPECT_EQ(sample.sddot, 0.0) << "t = " << t;
  }
  expect_valid_table(path, law, limits());
}

TEST(TimingProportional, SpansEverySegmentAtOnePace) {
  // Three collinear segments (chords e, 2e, e with e = (0.05, 0.05, 0.05)): S = 3 in T = 40 s
  // is ṡ = 0.075 1/s throughout, so node 1 is passed at t = 40/3 s and node 2 at 80/3 s. Every
  // cylinder runs at 0.075·0.05 = 0.00375 m/s, then 0.0075, then 0.00375: steps of 0.375 m/s²
  // over one period, inside every limit.
  const Vec3 e{0.05, 0.05, 0.05};
  const ConfigurationDrivePath path =
      cylinder_path({start_a, start_a + e, start_a + 3.0 * e, start_a + 4.0 * e});
  const TimeLaw law = exmo::proportional_law(path, 40.0);
  EXPECT_DOUBLE_EQ(law.duration(), 40.0);
  EXPECT_NEAR(law.evaluate(40.0 / 3.0).s, 1.0, 1e-12);
  EXPECT_NEAR(law.evaluate(80.0 / 3.0).s, 2.0, 1e-12);
  EXPECT_NEAR(law.evaluate(17.3).s, 0.075 * 17.3, 1e-12);
  EXPECT_NEAR(law.evaluate(40.0).s, 3.0, 1e-12);
  expect_valid_table(path, law, limits());
}

TEST(TimingProportional, NonPositiveTotalTimeIsAnError) {
  const ConfigurationDrivePath path = cylinder_path({start_a, end_a});
  EXPECT_THROW(exmo::proportional_law(path, 0.0), std::invalid_argument);
  EXPECT_THROW(exmo::proportional_law(path, -1.0), std::invalid_argument);
}

// ----------------------------------------------------------------------------------------------
// conventional

TEST(TimedPathConventional, NodeTimesFollowChordOverMeanSpeed) {
  // Nodes q0, q0 + e, q0 + 3e, q0 + 4e with e = (0.05, 0.05, 0.05), |e| = c = 0.0866025 m, on one
  // straight path s ∈ [0, 1] (nodes at s = 0, 1/4, 3/4, 1): chords c, 2c, c. Node speeds
  // (0, 0.04, 0.02, 0) m/s give mean speeds 0.02, 0.03, 0.01 and weights w = c/0.02, 2c/0.03,
  // c/0.01 = 4.3301, 5.7735, 8.6603 s (Σw = 18.7639 s). With T = 13 s the segments take
  // 13·w/Σw = 3, 4 and 6 s: nodes at t = 0, 3, 7, 13. The common scale is Σw/T = 1.44338, so the
  // speeds at the nodes are 1.44338·(0, 0.04, 0.02, 0) m/s and ṡ = speed / 4c:
  //   segment 0: 0 → 1/6 1/s; segment 1: 1/6 → 1/12; segment 2: 1/12 → 0,
  // linear in time in each (the paper's conventional law). No limit binds.
  const Vec3 e{0.05, 0.05, 0.05};
  const ConfigurationDrivePath path = cylinder_path({start_a, start_a + 4.0 * e});
  const double per_speed = 1.0 / (4.0 * e.norm());  // ṡ per m/s of speed
  const std::vector<double> speeds{0.0, 0.04 * per_speed, 0.02 * per_speed, 0.0};
  const exmo::SpeedProgram program =
      exmo::SpeedProgram::conventional({0.0, 0.25, 0.75, 1.0}, speeds, speeds, 0.1, 0.1);
  const exmo::TimedPath timed(path, limits(), program);
  const std::optional<exmo::TimedPath::Fitted> fitted = timed.fit(13.0);
  ASSERT_TRUE(fitted);
  const TimeLaw& law = fitted->law;
  EXPECT_NEAR(law.duration(), 13.0, 1e-9);
  EXPECT_TRUE(timed.slowed(law, fitted->factor).empty());
  const std::vector<double> node_times{0.0, 3.0, 7.0, 13.0}, node_s{0.0, 0.25, 0.75, 1.0};
  const std::vector<std::pair<double, double>> ends{
      {0.0, 1.0 / 6.0}, {1.0 / 6.0, 1.0 / 12.0}, {1.0 / 12.0, 0.0}};
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(law.evaluate(node_times[k]).s, node_s[k], 1e-9) << "node " << k;
    const double t0 = node_times[k], t1 = node_times[k + 1];
    const auto [start, end] = ends[k];
    for (const double fraction : {0.0, 0.1, 0.25, 0.5, 0.8, 1.0}) {
      const double t = t0 + fraction * (t1 - t0);
      EXPECT_NEAR(law.evaluate(t).sdot, start + fraction * (end - start), 1e-9)
          << "segment " << k << " at t = " << t;
    }
  }
  expect_valid_table(path, law, limits());
}

// A trapezoid's speed and acceleration as caps, scaled as a whole to a total time: segment A in
// T = 4 s with ramps of f = 25% of it, caps ṡ ≤ v and s̈ ≤ v²(1 − f)/(f·S) (S = 1): each ramp
// lasts fT = 1 s, the cruise ṡ = S/(T(1 − f)) = 1/3 1/s lasts 2 s, the ramps accelerate at
// 1/3 1/s². No limit binds there (the pump's cap is 0.46 1/s, the acceleration's 5 1/s²).
TEST(TimedPathTrapezoid, CapsScaledToATotalTime) {
  const ConfigurationDrivePath path = cylinder_path({start_a, end_a});
  const double f = 0.25;
  const exmo::TimedPath timed(path, limits(),
                              exmo::SpeedProgram::constant(1.0, 1.0, (1.0 - f) / f));
  const std::optional<exmo::TimedPath::Fitted> fitted = timed.fit(4.0);
  ASSERT_TRUE(fitted);
  const TimeLaw& law = fitted->law;
  EXPECT_NEAR(law.duration(), 4.0, 1e-6);
  EXPECT_NEAR(law.evaluate(0.5).sdot, 1.0 / 6.0, 1e-6);
  EXPECT_NEAR(law.evaluate(0.5).sddot, 1.0 / 3.0, 1e-6);
  EXPECT_NEAR(law.evaluate(2.0).sdot, 1.0 / 3.0, 1e-6);
  EXPECT_NEAR(law.evaluate(2.0).sddot, 0.0, 1e-6);
  EXPECT_NEAR(law.evaluate(3.5).sdot, 1.0 / 6.0, 1e-6);
  EXPECT_NEAR(law.evaluate(3.5).sddot, -1.0 / 3.0, 1e-6);
  expect_valid_table(path, law, limits());
  // Below the fastest the limits allow, no fit: the time named then plans.
  EXPECT_FALSE(timed.fit(0.5 * timed.fastest().duration()));
  EXPECT_TRUE(timed.fit(std::ceil(timed.fastest().duration() * 1e3) / 1e3));
}

// A corner slows only the stretch around it: through a tight rounded corner at a constant cap,
// the law is at the cap in the middle of both segments and below it at the corner, which the
// stretch names with the limit that binds.
TEST(TimedPathSlowed, ACornerSlowsOnlyTheStretchAroundIt) {
  const ConfigurationDrivePath path(kinematics(),
                                    ConfigurationPath::rounded({start_a, end_a, end_b}, 0.001),
                                    exmo::Space::Cylinders);
  const double cap = 0.3;
  const exmo::TimedPath timed(path, limits(), exmo::SpeedProgram::constant(2.0, cap, 1e9));
  const TimeLaw law = timed.law();
  const auto sdot_at = [&](double s) {
    for (std::size_t k = 0; k < law.grid().size(); ++k) {
      if (law.grid()[k] >= s) return std::sqrt(law.sdot_squared()[k]);
    }
    return 0.0;
  };
  EXPECT_NEAR(sdot_at(0.5), cap, 1e-9);
  EXPECT_NEAR(sdot_at(1.5), cap, 1e-9);
  EXPECT_LT(sdot_at(1.0), 0.9 * cap);
  // Three stretches: the ramps from and to rest (this program has none of its own, so the
  // acceleration limits make them) and the corner's, which lies within the corner's segments.
  const std::vector<exmo::SlowedStretch> slowed = timed.slowed(law, 1.0);
  ASSERT_EQ(slowed.size(), 3u);
  EXPECT_EQ(slowed[0].from_s, 0.0);
  EXPECT_EQ(slowed[2].to_s, 2.0);
  const exmo::SlowedStretch& corner = slowed[1];
  EXPECT_LT(corner.from_s, 1.0);
  EXPECT_GT(corner.to_s, 1.0);
  EXPECT_GT(corner.from_s, 0.5);
  EXPECT_LT(corner.to_s, 1.5);
  EXPECT_GT(corner.added_time, 0.0);
  EXPECT_NE(corner.limit.find("acceleration"), std::string::npos) << corner.limit;
  expect_valid_table(path, law, limits());
}

// cylinder_speed: each segment as fast as its slowest cylinder allows, the pump left out.
// Segments A then B at their chords' caps: A: ṡ ≤ 1.25, s̈ ≤ 5: 0.8 + 0.25 = 1.05 s; B: ṡ ≤ 1,
// s̈ ≤ 4: 1 + 0.25 = 1.25 s; at rest at s = 1. The pump would bind on both; the validator sees it.
TEST(TimedPathCylinderSpeed, WithoutThePumpStopsAtEveryNode) {
  const ConfigurationDrivePath path = cylinder_path({start_a, end_a, end_b});
  CylinderLimits no_pump = limits();
  no_pump.pump_flow_m3s = 0.0;
  const TimeLaw law = exmo::TimedPath(path, no_pump, exmo::SpeedProgram::none(2.0)).law();
  EXPECT_GE(law.duration(), 2.3 * (1.0 - 1e-9));
  EXPECT_LE(law.duration(), 2.3 * (1.0 + optimum_tolerance));
  const auto stop = std::find(law.grid().begin(), law.grid().end(), 1.0);
  ASSERT_NE(stop, law.grid().end());
  EXPECT_EQ(law.sdot_squared()[static_cast<std::size_t>(stop - law.grid().begin())], 0.0);
  const exmo::SetPointTable table = exmo::sample_table(kinematics(), path, law, sample_time);
  try {
    exmo::validate(table, machine(), limits());
    ADD_FAILURE() << "the validator let the pump's flow pass";
  } catch (const exmo::ValidationError& error) {
    EXPECT_EQ(error.quantity, "pump flow") << error.what();
  }
  expect_valid_table(path, law, no_pump);
}

// ----------------------------------------------------------------------------------------------
// time_optimal

TEST(TimingTimeOptimal, PumpBoundTrapezoidMatchesTheClosedForm) {
  // Segment A: trapezoid at the pump's cap 0.461921 1/s, ramps at 5 1/s²:
  // T* = 1/0.461921 + 0.461921/5 = 2.164871 + 0.092384 = 2.257256 s.
  const ConfigurationDrivePath path = cylinder_path({start_a, end_a});
  const double optimum = straight_optimum(pump_cap_a, acceleration_cap_a);
  EXPECT_NEAR(optimum, 2.257256, 1e-6);
  const TimeLaw law = exmo::time_optimal_law(path, limits(), 1000);
  EXPECT_GE(law.duration(), optimum * (1.0 - 1e-9));
  EXPECT_LE(law.duration(), optimum * (1.0 + optimum_tolerance));
  EXPECT_NEAR(law.evaluate(0.5 * law.duration()).sdot, pump_cap_a, 1e-3 * pump_cap_a);
  expect_valid_table(path, law, limits());
}

TEST(TimingTimeOptimal, ShortSegmentIsATriangle) {
  // Segment T: s̈ ≤ 50, cap 10.69 never reached: T* = 2/√50 = 0.282843 s.
  const ConfigurationDrivePath path = cylinder_path({start_a, end_t});
  const double optimum = straight_optimum(pump / (0.02 * boom_piston), acceleration_cap_t);
  EXPECT_NEAR(optimum, 0.282843, 1e-6);
  const TimeLaw law = exmo::time_optimal_law(path, limits(), 1000);
  EXPECT_GE(law.duration(), optimum * (1.0 - 1e-9));
  EXPECT_LE(law.duration(), optimum * (1.0 + optimum_tolerance));
  expect_valid_table(path, law, limits());
}

TEST(TimingTimeOptimal, StopsAtCornersOfALinearPath) {
  // Segments A then B, each rest to rest under the pump: B's caps are 0.629880 (pump) and 4,
  // T*_B = 1/0.629880 + 0.629880/4 = 1.587604 + 0.157470 = 1.745074 s; total 4.002330 s.
  const ConfigurationDrivePath path = cylinder_path({start_a, end_a, end_b});
  const double pump_cap_b = pump / (0.4 * boom_annulus + 0.1 * bucket_piston);
  const double optimum = straight_optimum(pump_cap_a, acceleration_cap_a) +
                         straight_optimum(pump_cap_b, acceleration_cap_b);
  EXPECT_NEAR(optimum, 4.002330, 1e-6);
  const TimeLaw law = exmo::time_optimal_law(path, limits(), 1000);
  EXPECT_GE(law.duration(), optimum * (1.0 - 1e-9));
  EXPECT_LE(law.duration(), optimum * (1.0 + optimum_tolerance));
  const auto stop = std::find(law.grid().begin(), law.grid().end(), 1.0);
  ASSERT_NE(stop, law.grid().end());
  EXPECT_EQ(law.sdot_squared()[static_cast<std::size_t>(stop - law.grid().begin())], 0.0);
  expect_valid_table(path, law, limits());
}

// ----------------------------------------------------------------------------------------------
// OnlineStepper

//! Everything one stepper run produced, after start().
struct StepperRun {
  StepperResult start{StepperResult::NotStarted};
  StepperResult last{StepperResult::NotStarted};
  std::vector<StepperOutput> outputs;  //!< one per step, the first at t = Ts
};

StepperRun run(const CylinderLimits& with, const Vec3& current, const std::vector<Vec3>& nodes,
               int max_steps = 100000) {
  StepperRun result;
  OnlineStepper stepper(with, sample_time);
  result.start = stepper.start(current, nodes);
  if (result.start != StepperResult::Working) return result;
  StepperOutput output;
  do {
    result.last = stepper.step(output);
    result.outputs.push_back(output);
  } while (result.last == StepperResult::Working &&
           static_cast<int>(result.outputs.size()) < max_steps);
  return result;
}

//! Every step within speed, acceleration (velocity change per period, from rest before the
//! first step) and pump limits, and reported pump flow equal to Σ A·|v|.
void expect_within_limits(const StepperRun& motion, const CylinderLimits& with) {
  Vec3 previous = Vec3::Zero();
  for (std::size_t k = 0; k < motion.outputs.size(); ++k) {
    const StepperOutput& out = motion.outputs[k];
    double flow = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double v = out.velocity[i];
      EXPECT_LE(std::abs(v), with.max_speed[i] * (1.0 + stepper_slack)) << "step " << k << " " << i;
      EXPECT_LE(std::abs(v - previous[i]) / sample_time,
                with.max_acceleration[i] * (1.0 + stepper_slack))
          << "step " << k << " cylinder " << i;
      flow += (v >= 0.0 ? with.extend_area[i] : with.retract_area[i]) * std::abs(v);
    }
    if (with.pump_flow_m3s > 0.0) {
      EXPECT_LE(flow, with.pump_flow_m3s * (1.0 + stepper_slack)) << "step " << k;
    }
    EXPECT_NEAR(out.pump_flow, flow, 1e-15) << "step " << k;
    previous = out.velocity;
  }
  EXPECT_EQ(previous, Vec3::Zero());  // the motion ends at rest
}

TEST(StepperOnline, SingleSegmentIsCloseToTheContinuousOptimum) {
  // Segment A under the stepper's own caps (no widening): T* = 2.257256 s (see
  // TimingTimeOptimal). The stepper ramps in whole periods and brakes onto the node, so it may
  // take a few periods more, never fewer than T*/Ts − 1.
  const StepperRun motion = run(limits(), start_a, {end_a});
  ASSERT_EQ(motion.start, StepperResult::Working);
  ASSERT_EQ(motion.last, StepperResult::Finished);
  const double optimum = straight_optimum(pump_cap_a, acceleration_cap_a);
  const double duration = static_cast<double>(motion.outputs.size()) * sample_time;
  EXPECT_GE(duration, optimum - sample_time);
  EXPECT_LE(duration, optimum + 3.0 * sample_time);
  // Cruising at the pump's cap mid-way.
  const StepperOutput& middle = motion.outputs[motion.outputs.size() / 2];
  EXPECT_NEAR(middle.state.sdot, pump_cap_a, 1e-12);
  EXPECT_NEAR(middle.pump_flow, pump, 1e-15);
  expect_within_limits(motion, limits());
  // It ends exactly on the node, at rest.
  const StepperOutput& last = motion.outputs.back();
  EXPECT_EQ(last.position, end_a);
  EXPECT_EQ(last.velocity, Vec3::Zero());
  EXPECT_EQ(last.state.s, 1.0);
  EXPECT_EQ(last.state.sdot, 0.0);
}

TEST(StepperOnline, StartsFromCurrentAndReachesEveryNodeAtRest) {
  // current → A's end → B's end (twice: the repeat is skipped) → (0.95, 1.3, 0.9).
  const Vec3 end_c{0.95, 1.3, 0.9};
  const std::vector<Vec3> nodes{end_a, end_b, end_b, end_c};
  const std::vector<Vec3> distinct{start_a, end_a, end_b, end_c};
  OnlineStepper stepper(limits(), sample_time);
  ASSERT_EQ(stepper.start(start_a, nodes), StepperResult::Working);
  EXPECT_EQ(stepper.nodes(), 4);  // current plus three distinct nodes
  const StepperRun motion = run(limits(), start_a, nodes);
  ASSERT_EQ(motion.last, StepperResult::Finished);
  // The first set point is one acceleration step away from `current`.
  const Vec3 first_step = motion.outputs.front().position - start_a;
  EXPECT_LE(first_step.norm(), (end_a - start_a).norm());
  EXPECT_GT(first_step.norm(), 0.0);
  EXPECT_NEAR(first_step.normalized().dot((end_a - start_a).normalized()), 1.0, 1e-12);
  // Each node is reached exactly and at rest, in order, and the segments take about their
  // continuous optimum each.
  double optimum = 0.0;
  std::vector<int> arrivals;
  for (std::size_t k = 0; k < motion.outputs.size(); ++k) {
    const StepperOutput& out = motion.outputs[k];
    if (out.state.s == std::floor(out.state.s) &&
        out.state.s > static_cast<double>(arrivals.size())) {
      const int node = static_cast<int>(out.state.s);
      arrivals.push_back(node);
      EXPECT_EQ(out.position, distinct[node]) << "node " << node;
      EXPECT_EQ(out.velocity, Vec3::Zero()) << "node " << node;
      EXPECT_EQ(out.state.sdot, 0.0) << "node " << node;
    }
  }
  EXPECT_EQ(arrivals, (std::vector<int>{1, 2, 3}));
  for (int k = 0; k < 3; ++k) {
    const auto [cap, acceleration] = chord_caps(distinct[k + 1] - distinct[k], limits());
    optimum += straight_optimum(cap, acceleration);
  }
  const double duration = static_cast<double>(motion.outputs.size()) * sample_time;
  EXPECT_GE(duration, optimum - 3.0 * sample_time);
  EXPECT_LE(duration, optimum + 3.0 * 3.0 * sample_time);
  expect_within_limits(motion, limits());
  // Its states, sampled along the same linear path, make a table that passes the validator.
  std::vector<TimeLaw::Sample> states{TimeLaw::Sample{}};
  for (const StepperOutput& out : motion.outputs) states.push_back(out.state);
  const ConfigurationDrivePath path = cylinder_path(distinct);
  const exmo::SetPointTable table = exmo::sample_table(kinematics(), path, states, sample_time);
  for (std::size_t k = 0; k < motion.outputs.size(); ++k) {
    EXPECT_LT((table.rows[k + 1].cylinders - motion.outputs[k].position).norm(), 1e-12) << k;
  }
  try {
    exmo::validate(table, machine(), limits());
  } catch (const exmo::ValidationError& error) {
    ADD_FAILURE() << error.what();
  }
}

TEST(StepperOnline, ArrivesExactlyOnNodesSpanningMoreThanAFactorOfTwo) {
  // a + (b − a) rounds back to b when a and b lie within a factor of 2 of each other (both
  // presets' strokes do), but not in general: on lengths between 0.3 and 1.9 m it misses in about
  // one arrival in six. The stepper must still land on each node bit for bit.
  std::mt19937 random(7);
  std::uniform_real_distribution<double> length(0.3, 1.9);
  const auto point = [&] { return Vec3(length(random), length(random), length(random)); };
  int arrivals = 0;
  for (int motion = 0; motion < 200; ++motion) {
    const Vec3 current = point();
    const std::vector<Vec3> nodes{point(), point(), point()};
    const StepperRun result = run(limits(), current, nodes);
    ASSERT_EQ(result.last, StepperResult::Finished);
    for (const StepperOutput& out : result.outputs) {
      if (out.state.sdot == 0.0 && out.state.s == std::floor(out.state.s) && out.state.s > 0.0) {
        EXPECT_EQ(out.position, nodes[static_cast<std::size_t>(out.state.s) - 1])
            << "motion " << motion << ", node " << out.state.s;
        ++arrivals;
      }
    }
  }
  EXPECT_EQ(arrivals, 600);
}

TEST(StepperOnline, PumpLimitBindsOnlyWhenGiven) {
  // Segment A without a pump limit: the boom's speed caps ṡ at 1.25 1/s, and the motion takes
  // T* = 1/1.25 + 1.25/5 = 1.05 s instead of 2.257 s.
  CylinderLimits no_pump = limits();
  no_pump.pump_flow_m3s = 0.0;
  const StepperRun motion = run(no_pump, start_a, {end_a});
  ASSERT_EQ(motion.last, StepperResult::Finished);
  const double optimum = straight_optimum(speed_cap_a, acceleration_cap_a);
  EXPECT_NEAR(optimum, 1.05, 1e-12);
  const double duration = static_cast<double>(motion.outputs.size()) * sample_time;
  EXPECT_GE(duration, optimum - sample_time);
  EXPECT_LE(duration, optimum + 3.0 * sample_time);
  EXPECT_NEAR(motion.outputs[motion.outputs.size() / 2].velocity[0], 0.25, 1e-12);
  expect_within_limits(motion, no_pump);
}

TEST(StepperOnline, StepCountIsDurationOverSamplePeriod) {
  // One step per period whatever the motion: a long motion (back and forth 20 times along A)
  // takes as many steps as its duration in periods, each segment close to its optimum.
  std::vector<Vec3> nodes;
  for (int k = 0; k < 20; ++k) nodes.push_back(k % 2 == 0 ? end_a : start_a);
  const StepperRun motion = run(limits(), start_a, nodes);
  ASSERT_EQ(motion.last, StepperResult::Finished);
  double optimum = 0.0;
  for (int k = 0; k < 20; ++k) {
    const Vec3 chord = k % 2 == 0 ? Vec3(end_a - start_a) : Vec3(start_a - end_a);
    const auto [cap, acceleration] = chord_caps(chord, limits());
    optimum += straight_optimum(cap, acceleration);
  }
  const double steps = static_cast<double>(motion.outputs.size());
  EXPECT_GE(steps, optimum / sample_time - 20.0);
  EXPECT_LE(steps, optimum / sample_time + 3.0 * 20.0);
  expect_within_limits(motion, limits());
  EXPECT_EQ(motion.outputs.back().position, start_a);
}

TEST(StepperOnline, NodeEqualToCurrentIsSkipped) {
  OnlineStepper stepper(limits(), sample_time);
  // Only the present position: nothing to do.
  ASSERT_EQ(stepper.start(start_a, std::vector<Vec3>{start_a}), StepperResult::Finished);
  StepperOutput output;
  EXPECT_EQ(stepper.step(output), StepperResult::Finished);
  EXPECT_EQ(output.position, start_a);
  EXPECT_EQ(output.velocity, Vec3::Zero());
  // The present position first, then a real node: the same motion as without it.
  const StepperRun with = run(limits(), start_a, {start_a, end_a});
  const StepperRun without = run(limits(), start_a, {end_a});
  ASSERT_EQ(with.outputs.size(), without.outputs.size());
  for (std::size_t k = 0; k < with.outputs.size(); ++k) {
    EXPECT_EQ(with.outputs[k].position, without.outputs[k].position) << k;
  }
}

TEST(StepperOnline, HoldsUpToMaxNodesAndRefusesOneMore) {
  OnlineStepper stepper(limits(), sample_time);
  std::vector<Vec3> nodes;
  for (int k = 0; k < OnlineStepper::max_nodes - 1; ++k)
    nodes.push_back(k % 2 == 0 ? end_a : start_a);
  EXPECT_EQ(stepper.start(start_a, nodes), StepperResult::Working);  // 127 nodes + current
  EXPECT_EQ(stepper.nodes(), OnlineStepper::max_nodes);
  nodes.push_back(end_b);
  EXPECT_EQ(stepper.start(start_a, nodes), StepperResult::TooManyNodes);  // 128 nodes
  EXPECT_EQ(stepper.nodes(), 0);
}

//! One input start() refuses, and the code it must refuse it with.
struct Refusal {
  const char* what;
  CylinderLimits limits;
  double sample_time;
  Vec3 current;
  std::vector<Vec3> nodes;
  StepperResult expected;
  const char* name;
  const char* description;
};

TEST(StepperOnline, EachRefusalHasItsOwnCodeNameAndDescription) {
  CylinderLimits no_speed = limits();
  no_speed.max_speed[1] = 0.0;
  CylinderLimits nan_speed = limits();
  nan_speed.max_speed[2] = NAN;
  CylinderLimits no_acceleration = limits();
  no_acceleration.max_acceleration[0] = -1.0;
  const std::vector<Vec3> too_many(OnlineStepper::max_nodes, end_a);
  const std::vector<Refusal> refusals{
      {"no nodes",
       limits(),
       sample_time,
       start_a,
       {},
       StepperResult::NoNodes,
       "no_nodes",
       "no nodal point to move to"},
      {"128 nodes", limits(), sample_time, start_a, too_many, StepperResult::TooManyNodes,
       "too_many_nodes", "more nodal points than the stepper holds"},
      {"infinite current",
       limits(),
       sample_time,
       Vec3(INFINITY, 1.0, 1.0),
       {end_a},
       StepperResult::CurrentNotFinite,
       "current_not_finite",
       "the present cylinder lengths are not finite"},
      {"NaN node",
       limits(),
       sample_time,
       start_a,
       {end_a, Vec3(NAN, 1.0, 1.0)},
       StepperResult::NodeNotFinite,
       "node_not_finite",
       "a nodal point is not finite"},
      {"zero sample time",
       limits(),
       0.0,
       start_a,
       {end_a},
       StepperResult::SampleTimeNotPositive,
       "sample_time_not_positive",
       "the sample time is not positive"},
      {"NaN sample time",
       limits(),
       NAN,
       start_a,
       {end_a},
       StepperResult::SampleTimeNotPositive,
       "sample_time_not_positive",
       "the sample time is not positive"},
      {"zero arm speed",
       no_speed,
       sample_time,
       start_a,
       {end_a},
       StepperResult::SpeedLimitNotPositive,
       "speed_limit_not_positive",
       "a cylinder's speed limit is not positive"},
      {"NaN bucket speed",
       nan_speed,
       sample_time,
       start_a,
       {end_a},
       StepperResult::SpeedLimitNotPositive,
       "speed_limit_not_positive",
       "a cylinder's speed limit is not positive"},
      {"negative boom acceleration",
       no_acceleration,
       sample_time,
       start_a,
       {end_a},
       StepperResult::AccelerationLimitNotPositive,
       "acceleration_limit_not_positive",
       "a cylinder's acceleration limit is not positive"},
  };
  for (const Refusal& refusal : refusals) {
    OnlineStepper stepper(refusal.limits, refusal.sample_time);
    const StepperResult result = stepper.start(refusal.current, refusal.nodes);
    EXPECT_EQ(result, refusal.expected) << refusal.what;
    EXPECT_TRUE(exmo::failed(result)) << refusal.what;
    EXPECT_EQ(exmo::name(result), refusal.name) << refusal.what;
    EXPECT_EQ(exmo::describe(result), refusal.description) << refusal.what;
    EXPECT_EQ(stepper.nodes(), 0) << refusal.what;
    StepperOutput output;
    EXPECT_EQ(stepper.step(output), StepperResult::NotStarted) << refusal.what;
  }
}

TEST(StepperOnline, SettingsAreCheckedBeforeTheMotion) {
  // A stepper that can run nothing says so whatever it is given; then the count of nodes comes
  // before the present position, and that before the nodes themselves.
  EXPECT_EQ(OnlineStepper(limits(), 0.0).start(Vec3(NAN, 1.0, 1.0), std::vector<Vec3>{}),
            StepperResult::SampleTimeNotPositive);
  CylinderLimits no_speed = limits();
  no_speed.max_speed[0] = 0.0;
  no_speed.max_acceleration[0] = 0.0;
  EXPECT_EQ(OnlineStepper(no_speed, sample_time).start(start_a, std::vector<Vec3>{}),
            StepperResult::SpeedLimitNotPositive);
  OnlineStepper stepper(limits(), sample_time);
  EXPECT_EQ(stepper.start(Vec3(NAN, 1.0, 1.0), std::vector<Vec3>{}), StepperResult::NoNodes);
  EXPECT_EQ(stepper.start(Vec3(NAN, 1.0, 1.0), std::vector<Vec3>{Vec3(NAN, 1.0, 1.0)}),
            StepperResult::CurrentNotFinite);
}

TEST(StepperOnline, WorkingFinishedAndNotStartedHaveNamesToo) {
  EXPECT_FALSE(exmo::failed(StepperResult::Working));
  EXPECT_FALSE(exmo::failed(StepperResult::Finished));
  EXPECT_TRUE(exmo::failed(StepperResult::NotStarted));
  EXPECT_EQ(exmo::name(StepperResult::Working), "working");
  EXPECT_EQ(exmo::name(StepperResult::Finished), "finished");
  EXPECT_EQ(exmo::name(StepperResult::NotStarted), "not_started");
  EXPECT_EQ(exmo::describe(StepperResult::NotStarted), "no motion was started");
}

TEST(StepperOnline, StepAfterAFailedStartReportsNotStartedAndMovesNothing) {
  // A failed start() must not leave a motion behind: step() reports NotStarted and leaves the
  // set point where it was, rather than jumping to a node of the rejected (or a previous) motion.
  OnlineStepper stepper(limits(), sample_time);
  StepperOutput output;
  output.position = start_a;
  EXPECT_EQ(stepper.step(output), StepperResult::NotStarted);  // never started
  EXPECT_EQ(output.position, start_a);
  ASSERT_EQ(stepper.start(start_a, std::vector<Vec3>{end_b}), StepperResult::Working);
  while (stepper.step(output) == StepperResult::Working) {
  }
  EXPECT_EQ(output.position, end_b);
  // Now at end_b, a motion whose second node is not finite is refused.
  EXPECT_EQ(stepper.start(end_b, std::vector<Vec3>{end_a, Vec3(NAN, 1.0, 1.0)}),
            StepperResult::NodeNotFinite);
  EXPECT_EQ(stepper.step(output), StepperResult::NotStarted);
  EXPECT_EQ(output.position, end_b);
  EXPECT_EQ(output.velocity, Vec3::Zero());
}

TEST(StepperOnline, StepMakesNoHeapAllocation) {
  std::vector<Vec3> nodes;
  for (int k = 0; k < 40; ++k) nodes.push_back(k % 2 == 0 ? end_a : end_b);
  OnlineStepper stepper(limits(), sample_time);
  ASSERT_EQ(stepper.start(start_a, nodes), StepperResult::Working);
  StepperOutput output;
  int steps = 0;
  StepperResult result = StepperResult::Working;
  const std::size_t before = exmo::testing::allocations();
  while (result == StepperResult::Working && steps < 100000) {
    result = stepper.step(output);
    ++steps;
  }
  const std::size_t after = exmo::testing::allocations();
  EXPECT_EQ(after - before, 0u) << "over " << steps << " steps";
  EXPECT_EQ(result, StepperResult::Finished);
  EXPECT_GT(steps, 1000);
}

}  // namespace
