// Plans the machine can follow: planned under the utilization's reserve, run through the closed
// loop with time scaling and the default controller, they finish without a stop, near the path.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <random>
#include <string>

#include "allocation_counter.hpp"
#include "exmo/exmo.hpp"
#include "random_programs.hpp"

namespace {

using exmo::Vec3;

//! The targets of a nominal run (docs/simulation.md "Plans the machine can follow").
constexpr double max_path_deviation = 0.025;  //!< m
constexpr double max_final_error = 0.005;     //!< m
constexpr double settle_factor = 1.3, settle_allowance = 1.5;

//! Random programs simulated; EXMO_STRESS_PROGRAMS raises it for a long stress run.
int random_runs() {
  const char* text = std::getenv("EXMO_STRESS_PROGRAMS");
  return text ? std::max(1, std::atoi(text)) : 20;
}

//! Expects `result` of `plan` to be a nominal run: no stop, near the path, at its last set point
//! in the end, settled in time.
void expect_followed(const exmo::Plan& plan, const exmo::SimulationResult& result,
                     const std::string& what) {
  const exmo::SimulationMetrics& m = result.metrics;
  EXPECT_FALSE(m.stop_time.has_value())
      << what << ": stopped at " << m.stop_time.value_or(0.0) << " s: " << [&] {
           for (const auto& e : result.events)
             if (e.kind == "stop") return e.detail;
           return std::string();
         }();
  EXPECT_LE(m.path_deviation_max, max_path_deviation) << what;
  EXPECT_LE(m.final_error.cwiseAbs().maxCoeff(), max_final_error) << what;
  ASSERT_TRUE(m.settling_time.has_value()) << what;
  const double settled = m.motion_time + *m.settling_time;
  EXPECT_LE(settled, settle_factor * plan.summary.duration + settle_allowance)
      << what << ": the motion took " << m.motion_time << " s for " << plan.summary.duration;
}

exmo::SimulationResult run(const exmo::Program& program, const exmo::Plan& plan,
                           exmo::SimulationOptions options = {}) {
  return exmo::simulate_program(program, plan, options);
}

exmo::Program cycle_program(exmo::TimingMode mode) {
  exmo::Program program;
  program.machine = exmo::load_machine("exact");
  program.limits = program.machine.hydraulics;
  exmo::Ptp2Program ptp2;
  ptp2.points = {{1.0, 1.2, 1.0}, {1.2, 1.45, 1.15}, {1.1, 1.1, 0.9}, {1.0, 1.2, 1.0}};
  ptp2.timing.mode = mode;
  program.method = ptp2;
  return program;
}

// The four-node cycle that stopped on a tracking error when it was planned to 100% of the pump.
TEST(ExecutablePlans, TheFourNodeCycleRunsThroughInEveryControllerMode) {
  for (const auto mode : {exmo::TimingMode::Pump, exmo::TimingMode::TimeOptimal}) {
    const exmo::Program program = cycle_program(mode);
    const exmo::Plan plan = exmo::plan(program);
    expect_followed(plan, run(program, plan), std::string(exmo::name(mode)));
    // The paper's PI alone lags further off the path, but it too runs through.
    exmo::SimulationOptions pi;
    pi.velocity_feedforward = false;
    const auto result = run(program, plan, pi);
    EXPECT_FALSE(result.metrics.stop_time.has_value()) << exmo::name(mode) << " pi";
    EXPECT_LE(result.metrics.final_error.cwiseAbs().maxCoeff(), max_final_error);
  }
}

// Planned to the machine's full limits and run on the plan's own clock, the cycle stops: the
// reserve and the time scaling are what make it run through.
TEST(ExecutablePlans, WithoutReserveOrTimeScalingTheCycleStops) {
  exmo::Program program = cycle_program(exmo::TimingMode::TimeOptimal);
  program.utilization = {1.0, 1.0, 1.0};
  const exmo::Plan plan = exmo::plan(program);
  exmo::SimulationOptions options;
  options.velocity_feedforward = false;
  options.time_scaling.enabled = false;
  EXPECT_TRUE(run(program, plan, options).metrics.stop_time.has_value());
  options.time_scaling.enabled = true;
  EXPECT_FALSE(run(program, plan, options).metrics.stop_time.has_value());
}

TEST(ExecutablePlans, PlansUseThePlanningLimitsAndAreValidatedAgainstTheMachines) {
  const exmo::Program program = cycle_program(exmo::TimingMode::TimeOptimal);
  const exmo::Plan plan = exmo::plan(program);
  const exmo::CylinderLimits machine = exmo::limits_of(program);
  const exmo::PlanSummary& s = plan.summary;
  EXPECT_EQ(s.limits.max_speed, machine.max_speed);
  EXPECT_DOUBLE_EQ(s.planning_limits.pump_flow_m3s, 0.9 * machine.pump_flow_m3s);
  EXPECT_EQ(s.planning_limits.max_speed, 0.95 * machine.max_speed);
  EXPECT_EQ(s.planning_limits.max_acceleration, 0.9 * machine.max_acceleration);
  // Time-optimal reaches the planning limits (here the pump's), and no further.
  EXPECT_LE(s.peak_pump_flow, s.planning_limits.pump_flow_m3s * (1 + 1e-6));
  EXPECT_GT(s.peak_pump_flow, 0.98 * s.planning_limits.pump_flow_m3s);
  for (int i = 0; i < 3; ++i)
    EXPECT_LE(s.peak_speeds[i], s.planning_limits.max_speed[i] * 1.000001);
  // The same program at full utilization is faster, by about the reserve.
  exmo::Program full = program;
  full.utilization = {1.0, 1.0, 1.0};
  EXPECT_LT(exmo::plan(full).summary.duration, s.duration);
}

TEST(ExecutablePlans, UtilizationOutsideItsRangeIsNamed) {
  const std::string base =
      "machine: exact\nmethod: ptp2\npoints: [[1.0,1.2,1.0],[1.2,1.4,1.1]]\n"
      "timing: {mode: time_optimal}\n";
  for (const auto& [value, key] :
       {std::pair{"{pump: 0}", "utilization.pump"}, std::pair{"{speed: 1.2}", "utilization.speed"},
        std::pair{"{acceleration: -0.5}", "utilization.acceleration"}}) {
    try {
      exmo::parse_program(base + "utilization: " + value + "\n", EXMO_SOURCE_DIR, "p.yaml");
      ADD_FAILURE() << value << " was accepted";
    } catch (const exmo::ProgramError& error) {
      const std::string message = error.what();
      EXPECT_NE(message.find(std::string("p.yaml:5: ") + key + ": "), std::string::npos) << message;
      EXPECT_NE(message.find("outside (0, 1]"), std::string::npos) << message;
      EXPECT_EQ(error.context().key, key);
    }
  }
  try {
    exmo::parse_program(base + "utilization: {flow: 0.5}\n", EXMO_SOURCE_DIR, "p.yaml");
    ADD_FAILURE() << "an unknown key was accepted";
  } catch (const exmo::ProgramError& error) {
    EXPECT_NE(std::string(error.what()).find("utilization.flow: unknown key"), std::string::npos)
        << error.what();
  }
  const exmo::Program program =
      exmo::parse_program(base + "utilization: {pump: 1, speed: 0.5}\n", EXMO_SOURCE_DIR, "p.yaml");
  EXPECT_EQ(program.utilization.pump, 1.0);
  EXPECT_EQ(program.utilization.speed, 0.5);
  EXPECT_EQ(program.utilization.acceleration, exmo::Utilization{}.acceleration);
}

// Every example runs through with no stop and near its path.
TEST(ExecutablePlans, EveryExampleRunsThrough) {
  for (const char* name : {"ptp1-fig1", "ptp2-fig3", "ptp2-fig4", "cpc-fig7", "cycle-trench",
                           "cycle-slope", "teach-in-cycle"}) {
    const exmo::ProgramFile file =
        exmo::load_program_file(std::string(EXMO_SOURCE_DIR) + "/examples/" + name + ".yaml");
    const exmo::Plan plan = exmo::plan(file.program);
    exmo::SimulationOptions options = file.simulation;
    options.faults.clear();
    expect_followed(plan, run(file.program, plan, options), name);
    options.velocity_feedforward = false;
    const auto pi = run(file.program, plan, options);
    EXPECT_FALSE(pi.metrics.stop_time.has_value()) << name << " with the PI alone";
  }
}

//! The random programs of tests/random_programs.hpp, seed 2026.
class RandomRuns : public ::testing::Test, protected exmo::testing::RandomPrograms {};

TEST_F(RandomRuns, ProgramsAtTheirLimitsRunThroughWithNoStop) {
  const int count = random_runs();
  int simulated = 0;
  for (int n = 0; n < count; ++n) {
    exmo::Program program = pick(n);
    const auto plan = plan_at_limits(program);
    if (!plan) continue;
    expect_followed(*plan, run(program, *plan), describe(n, program, *plan));
    ++simulated;
  }
  EXPECT_GE(simulated, count / 2);
}

// A pump that loses half its flow mid-run slows the run; it does not stop it.
TEST(ExecutablePlans, APumpDropToHalfSlowsTheRunAndItStillEndsAtItsLastSetPoint) {
  const exmo::Program program = cycle_program(exmo::TimingMode::TimeOptimal);
  const exmo::Plan plan = exmo::plan(program);
  exmo::SimulationOptions options;
  options.faults.push_back(exmo::parse_fault("{kind: pump_drop, at: 1 s, fraction: 0.5}"));
  const auto result = run(program, plan, options);
  const auto& m = result.metrics;
  EXPECT_FALSE(m.stop_time.has_value());
  EXPECT_GT(m.motion_time, plan.summary.duration + 0.5);
  EXPECT_LT(m.min_rate, 0.7);
  EXPECT_LE(m.final_error.cwiseAbs().maxCoeff(), max_final_error);
  EXPECT_LE(m.path_deviation_max, max_path_deviation);
  const bool told = std::any_of(result.events.begin(), result.events.end(), [](const auto& e) {
    return e.kind == "time_scaling" && e.detail.find("flow sharing") != std::string::npos;
  });
  EXPECT_TRUE(told);
  // The clock never runs ahead of the plan, and it reaches the plan's end.
  for (const auto& sample : result.samples) EXPECT_LE(sample.plan_time, sample.t + 1e-9);
  EXPECT_NEAR(result.samples.back().plan_time, plan.summary.duration, 1e-9);
}

// A stuck valve: time scaling slows the set points, but does not hide the fault.
TEST(ExecutablePlans, AStuckValveStillStopsTheFixture) {
  const exmo::Program program = cycle_program(exmo::TimingMode::TimeOptimal);
  const exmo::Plan plan = exmo::plan(program);
  exmo::SimulationOptions options;
  options.faults.push_back(exmo::parse_fault("{kind: valve_stuck, drive: arm, at: 0.5 s}"));
  const auto result = run(program, plan, options);
  ASSERT_TRUE(result.metrics.stop_time.has_value());
  EXPECT_LT(*result.metrics.stop_time, 0.5 + 3.0);
  // After the stop the clock runs on at the plan's pace: the run ends with the plan and its
  // settling time, not at the cap on a clock that would wait for a fixture that has stopped.
  EXPECT_LT(result.metrics.motion_time, plan.summary.duration + 1.0);
  EXPECT_LE(result.samples.back().t, result.metrics.motion_time + options.settle_time + 0.02);
  EXPECT_EQ(result.samples.back().plan_time, plan.summary.duration);
}

TEST(ScaledSetPoints, AtFullRateTheyAreTheNominalSetPointsAndSlowerTheyInterpolate) {
  const std::vector<exmo::SetPoint> rows = [] {
    std::vector<exmo::SetPoint> r(5);
    for (int k = 0; k < 5; ++k) r[k].cylinders = Vec3(1.0 + 0.1 * k, 1.0, 1.0 - 0.05 * k);
    return r;
  }();
  exmo::TableSetPoints table(rows);
  exmo::ScaledSetPoints full(table);
  Vec3 point;
  for (int k = 0; k < 5; ++k) {
    EXPECT_EQ(full.next(point), k < 4) << k;
    EXPECT_EQ(point, rows[k].cylinders) << k;
  }
  exmo::TableSetPoints again(rows);
  exmo::ScaledSetPoints half(again);
  half.set_rate(0.5);
  std::vector<Vec3> given;
  while (half.next(point)) given.push_back(point);
  given.push_back(point);
  ASSERT_EQ(given.size(), 9u);
  EXPECT_TRUE(given[1].isApprox(0.5 * (rows[0].cylinders + rows[1].cylinders)));
  EXPECT_EQ(given[8], rows[4].cylinders);
  EXPECT_DOUBLE_EQ(half.clock(), 4.0);
}

TEST(TimeScaling, FallsWithFlowSharingAndRisesBackAtItsRate) {
  exmo::TimeScalingSettings settings;
  const double ts = 0.01;
  exmo::TimeScaling scaling(settings, Vec3::Constant(0.05), ts);
  // The pump gives 60% of the demand: the rate falls to it within fall_time.
  int k = 0;
  for (; k < 100 && scaling.rate() > 0.6 + 1e-9; ++k)
    scaling.update(Vec3::Zero(), Vec3::Zero(), 0.6);
  EXPECT_LE(k * ts, settings.fall_time + 1e-9);
  EXPECT_EQ(scaling.cause(), exmo::ScalingCause::FlowSharing);
  // Once the pump keeps up, it rises back no faster than 1 / rise_time.
  double last = scaling.rate();
  for (int j = 0; j < 200; ++j) {
    const double rate = scaling.update(Vec3::Zero(), Vec3::Zero(), 1.0);
    EXPECT_LE(rate - last, ts / settings.rise_time + 1e-12);
    last = rate;
  }
  EXPECT_EQ(last, 1.0);
  EXPECT_EQ(scaling.cause(), exmo::ScalingCause::None);
  // A tracking error past error_to of its bound holds the clock.
  for (int j = 0; j < 50; ++j) scaling.update(Vec3(0.0, 0.03, 0.0), Vec3::Zero(), 1.0);
  EXPECT_EQ(scaling.rate(), 0.0);
  EXPECT_EQ(scaling.cause(), exmo::ScalingCause::TrackingError);
  EXPECT_GT(scaling.held_for(), 0.0);
}

// The validator names the worst break, and lists every drive and quantity that breaks.
TEST(Validator, NamesTheWorstBreakAndListsEveryOne) {
  exmo::Program program = cycle_program(exmo::TimingMode::Trapezoid);
  const exmo::Plan plan = exmo::plan(program);
  exmo::CylinderLimits limits = exmo::limits_of(program);
  limits.max_speed[0] = plan.summary.peak_speeds[0] / 1.05;               // boom 1.05×
  limits.max_acceleration[2] = plan.summary.peak_accelerations[2] / 3.0;  // bucket 3×
  try {
    exmo::validate(plan.table, program.machine, limits);
    FAIL() << "the table passed";
  } catch (const exmo::ValidationError& error) {
    EXPECT_EQ(error.drive, exmo::Drive::Bucket);
    EXPECT_EQ(error.quantity, "acceleration");
    EXPECT_NEAR(error.value / error.limit, 3.0, 1e-6);
    const std::string message = error.what();
    EXPECT_NE(message.find("bucket cylinder velocity changes"), std::string::npos) << message;
    EXPECT_NE(message.find("every break: "), std::string::npos) << message;
    EXPECT_NE(message.find("boom speed 1.05×"), std::string::npos) << message;
    EXPECT_NE(message.find("bucket acceleration 3×"), std::string::npos) << message;
  }
  // One break alone is named with no list.
  limits = exmo::limits_of(program);
  limits.max_acceleration[1] = plan.summary.peak_accelerations[1] / 1.2;
  try {
    exmo::validate(plan.table, program.machine, limits);
    FAIL() << "the table passed";
  } catch (const exmo::ValidationError& error) {
    EXPECT_EQ(error.drive, exmo::Drive::Arm);
    EXPECT_EQ(std::string(error.what()).find("every break"), std::string::npos) << error.what();
  }
}

// What runs in the machine's loop each period allocates nothing.
TEST(TimeScaling, TheClockAndItsRateAllocateNothing) {
  std::vector<exmo::SetPoint> rows(300);
  for (std::size_t k = 0; k < rows.size(); ++k) rows[k].cylinders = Vec3::Constant(1.0 + 1e-3 * k);
  exmo::TableSetPoints table(rows);
  exmo::ScaledSetPoints clock(table);
  exmo::TimeScaling scaling({}, Vec3::Constant(0.05), 0.01);
  Vec3 point;
  const std::size_t before = exmo::testing::allocations();
  for (int k = 0; k < 400; ++k) {
    clock.set_rate(
        scaling.update(Vec3::Constant(0.0002 * (k % 30)), Vec3::Zero(), k % 50 < 10 ? 0.5 : 1.0));
    clock.next(point);
  }
  EXPECT_EQ(exmo::testing::allocations(), before);
  EXPECT_GT(clock.clock(), 100.0);
}

}  // namespace
