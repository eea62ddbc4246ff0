// Issue 19's faults where they hide: a sensor that freezes while the fixture is commanded to
// hold (at t = 0, or at rest after a motion) is caught within 0.5 s and before the cylinder
// drifts 10 mm, on each drive; faults timed after the run are told, not dropped.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "exmo/exmo.hpp"

namespace {

using exmo::Vec3;

exmo::Fault freeze(exmo::Drive drive, double at) {
  exmo::Fault fault;
  fault.kind = exmo::FaultKind::SensorFreeze;
  fault.drive = drive;
  fault.at = at;
  return fault;
}

//! A table that holds `position` for `seconds`.
exmo::SetPointTable holding(const exmo::Machine& machine, const Vec3& position, double seconds) {
  exmo::SetPointTable table;
  table.sample_time = 0.01;
  const exmo::Kinematics kinematics(machine);
  exmo::SetPoint row;
  row.cylinders = row.q = position;
  kinematics.joints_from_cylinders(position, row.joints);
  row.tool = kinematics.tool_from_joints(row.joints);
  const int samples = static_cast<int>(std::lround(seconds / table.sample_time));
  for (int k = 0; k <= samples; ++k) {
    row.t = k * table.sample_time;
    table.rows.push_back(row);
  }
  return table;
}

struct Caught {
  double delay{-1.0};  //!< s from the fault to the stop; −1: no stop
  double drift{0.0};   //!< m, the most the frozen drive moved from where it was at the fault
};

Caught caught(const exmo::SimulationResult& result, const exmo::Fault& fault) {
  Caught c;
  for (const auto& event : result.events) {
    if (event.kind == "stop" && event.time >= fault.at - 1e-9) {
      EXPECT_NE(event.detail.find("stale_sensor"), std::string::npos) << event.detail;
      c.delay = event.time - fault.at;
      break;
    }
  }
  const int i = exmo::index(fault.drive);
  const exmo::TrackingSample* at_fault = nullptr;
  for (const auto& sample : result.samples) {
    if (sample.t < fault.at - 1e-9) continue;
    if (!at_fault) at_fault = &sample;
    c.drift = std::max(c.drift, std::abs(sample.actual[i] - at_fault->actual[i]));
  }
  return c;
}

exmo::SimulationResult simulate_holding(const exmo::Machine& machine, const exmo::Fault& fault,
                                        bool gravity) {
  exmo::SimulationOptions options;
  options.faults = {fault};
  options.load.gravity = gravity;
  const Vec3 middle = 0.5 * (machine.min_lengths() + machine.max_lengths());
  return exmo::simulate(machine, holding(machine, middle, 4.0), exmo::CylinderLimits::from(machine),
                        options);
}

TEST(FaultsAtRest, AFreezeAtTZeroWhileHoldingIsCaughtWithinHalfASecondOnEachDrive) {
  const exmo::Machine machine = exmo::load_machine("exact");
  for (const bool gravity : {false, true}) {
    for (const exmo::Drive drive : exmo::drives) {
      const exmo::Fault fault = freeze(drive, 0.0);
      const Caught c = caught(simulate_holding(machine, fault, gravity), fault);
      const std::string what = fmt::format("{}, gravity {}", exmo::name(drive), gravity);
      EXPECT_GE(c.delay, 0.0) << what << ": no stop";
      EXPECT_LE(c.delay, 0.5) << what;
      EXPECT_LT(c.drift, 0.010) << what;
    }
  }
}

TEST(FaultsAtRest, AFreezeWhileHoldingAfterAMotionIsCaughtOnEachDrive) {
  // A 6 s motion, then the 2 s settling window in which the fixture holds its last set point:
  // the bucket moved 173 mm and the arm 71.5 mm before a stop 5.17 s and 2.64 s late.
  const exmo::ProgramFile file = exmo::parse_program_file(
      "machine: exact\nmethod: ptp2\npoints: [[1.00, 1.15, 0.95], [1.20, 1.45, 1.15]]\n"
      "interpolation: cubic\ntiming: {mode: proportional, total_time: 6 s}\n",
      EXMO_SOURCE_DIR, "hold.yaml");
  const exmo::Plan plan = exmo::plan(file.program);
  for (const exmo::Drive drive : exmo::drives) {
    for (const double at : {6.2, 7.0}) {
      exmo::SimulationOptions options = file.simulation;
      options.faults = {freeze(drive, at)};
      options.settle_time = 3.0;
      const exmo::SimulationResult result = exmo::simulate_program(file.program, plan, options);
      const Caught c = caught(result, options.faults.front());
      const std::string what = fmt::format("{} at {} s", exmo::name(drive), at);
      EXPECT_GE(c.delay, 0.0) << what << ": no stop";
      EXPECT_LE(c.delay, 0.5) << what;
      EXPECT_LT(c.drift, 0.010) << what;
    }
  }
}

TEST(FaultsAtRest, WithoutSensorNoiseAFrozenReadingIsCaughtByTheMotionItHides) {
  // No noise to go missing: what gives the freeze away is the motion the commands would have
  // made. Held at mid-stroke under gravity, frozen at 0.5 s, the drift stays under 10 mm.
  exmo::Machine machine = exmo::load_machine("exact");
  machine.hydraulics.sensor_noise = 0.0;
  for (const exmo::Drive drive : exmo::drives) {
    const exmo::Fault fault = freeze(drive, 0.5);
    const exmo::SimulationResult result = simulate_holding(machine, fault, true);
    const Caught c = caught(result, fault);
    EXPECT_LT(c.drift, 0.010) << exmo::name(drive);
    if (c.drift > 0.003) {
      EXPECT_GE(c.delay, 0.0) << exmo::name(drive) << " drifted " << c.drift << " m unstopped";
    }
  }
}

TEST(FaultsAtRest, AJumpIsNamedAboveItsStatedThresholdAndCaughtBelow) {
  // Above max_sensor_step no valve can have taken the cylinder there in one sample: a sensor
  // jump. Below it the drive model still sees a reading its valve does not explain (issue 27),
  // but cannot tell it from a valve that moved the cylinder: valve_stuck. 3 mm is under the
  // threshold on every drive of `exact`.
  const exmo::Machine machine = exmo::load_machine("exact");
  const exmo::SupervisionLimits limits = exmo::default_supervision(
      exmo::plant_parameters(machine), exmo::CylinderLimits::from(machine), 0.01);
  for (const exmo::Drive drive : exmo::drives) {
    const double threshold = limits.max_sensor_step[exmo::index(drive)];
    std::printf("%s: a jump is a sensor_jump above %.2f mm\n",
                std::string(exmo::name(drive)).c_str(), threshold * 1e3);
    EXPECT_GT(threshold, 0.003);
    for (const double offset : {0.003, 0.8 * threshold, 1.2 * threshold}) {
      exmo::Fault jump;
      jump.kind = exmo::FaultKind::SensorJump;
      jump.drive = drive;
      jump.at = 1.0;
      jump.offset = offset;
      exmo::SimulationOptions options;
      options.faults = {jump};
      const Vec3 middle = 0.5 * (machine.min_lengths() + machine.max_lengths());
      const exmo::SimulationResult result = exmo::simulate(
          machine, holding(machine, middle, 2.0), exmo::CylinderLimits::from(machine), options);
      const auto stop = std::find_if(result.events.begin(), result.events.end(),
                                     [](const auto& e) { return e.kind == "stop"; });
      const std::string what = fmt::format("{} jump of {:.2f} mm", exmo::name(drive), offset * 1e3);
      ASSERT_NE(stop, result.events.end()) << what;
      EXPECT_DOUBLE_EQ(stop->time, 1.0) << what;
      const char* cause = offset > threshold ? "(sensor_jump)" : "(valve_stuck)";
      EXPECT_NE(stop->detail.find(cause), std::string::npos) << what << ": " << stop->detail;
    }
  }
}

TEST(FaultsAtRest, AFaultTimedAfterTheRunIsToldNotDropped) {
  const exmo::Machine machine = exmo::load_machine("exact");
  exmo::SimulationOptions options;
  exmo::Fault late = freeze(exmo::Drive::Arm, 60.0);
  options.faults = {late};
  const Vec3 middle = 0.5 * (machine.min_lengths() + machine.max_lengths());
  const exmo::SimulationResult result = exmo::simulate(
      machine, holding(machine, middle, 1.0), exmo::CylinderLimits::from(machine), options);
  const auto warning = std::find_if(result.events.begin(), result.events.end(),
                                    [](const auto& event) { return event.kind == "warning"; });
  ASSERT_NE(warning, result.events.end());
  EXPECT_EQ(warning->detail,
            fmt::format("a fault at 60.000 s was not applied: the run ended at {:.3f} s "
                        "(sensor_freeze: the arm sensor repeats its last reading)",
                        result.samples.back().t));
  EXPECT_FALSE(result.metrics.stop_time);
}

}  // namespace
