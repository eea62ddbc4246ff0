// Issue 27's faults while moving: each fault kind on each drive, at the start, mid-motion and
// while the fixture holds its last set point, is caught by its own name within the time and
// before the tool leaves its path by the distance docs/simulation.md's table states.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "exmo/exmo.hpp"

namespace {

//! The motion of docs/simulation.md's table: 6 s of PTP2 moving all three cylinders, then 3 s
//! holding the last set point.
const char* const moving_program = R"(machine: exact
method: ptp2
points: [[1.00, 1.15, 0.95], [1.20, 1.45, 1.15]]
interpolation: cubic
timing: {mode: proportional, total_time: 6 s}
simulation: {settle_time: 3 s}
)";

struct Outcome {
  std::optional<double> delay;  //!< s from the fault to the stop
  std::string cause;            //!< the stop's cause, as its event names it
  double excursion{0.0};        //!< m, the tool's furthest distance from the planned path
};

//! The first stop or estop after the fault, and how far the actual tool got from the planned
//! tool path (its nearest planned point) from the fault to the end of the run.
Outcome outcome(const exmo::Plan& plan, const exmo::SimulationResult& result, double at) {
  Outcome o;
  for (const auto& event : result.events) {
    if ((event.kind == "stop" || event.kind == "estop") && event.time >= at - 1e-9) {
      o.delay = event.time - at;
      if (event.kind == "estop") {
        o.cause = "estop";
      } else {
        const auto open = event.detail.find('('), close = event.detail.find(')');
        o.cause = event.detail.substr(open + 1, close - open - 1);
      }
      break;
    }
  }
  for (const auto& sample : result.samples) {
    if (sample.t < at - 1e-9) continue;
    double nearest = std::numeric_limits<double>::infinity();
    for (const auto& row : plan.table.rows) {
      nearest =
          std::min(nearest, std::hypot(sample.tool.x - row.tool.x, sample.tool.y - row.tool.y));
    }
    o.excursion = std::max(o.excursion, nearest);
  }
  return o;
}

struct Case {
  exmo::FaultKind kind;
  double at;               //!< s: 0 the start, 2 moving, 7 holding
  std::string cause;       //!< the stop's cause; empty: no stop
  double max_delay;        //!< s, docs/simulation.md's bound
  double max_excursion;    //!< m, the same
  double fraction{0.0};    //!< pump_drop's share left
  bool every_drive{true};  //!< a drive's fault, run on each drive
};

//! docs/simulation.md's table of bounds, "Measured: when each fault is caught".
const std::vector<Case> documented = {
    {exmo::FaultKind::ValveStuck, 0.0, "valve_stuck", 0.25, 0.010},
    {exmo::FaultKind::ValveStuck, 2.0, "valve_stuck", 0.5, 0.050},
    {exmo::FaultKind::ValveStuck, 7.0, "", 0.0, 0.001},
    {exmo::FaultKind::SensorJump, 0.0, "sensor_jump", 0.0, 0.005},
    {exmo::FaultKind::SensorJump, 2.0, "sensor_jump", 0.0, 0.005},
    {exmo::FaultKind::SensorJump, 7.0, "sensor_jump", 0.0, 0.005},
    {exmo::FaultKind::SensorFreeze, 0.0, "stale_sensor", 0.2, 0.005},
    {exmo::FaultKind::SensorFreeze, 2.0, "stale_sensor", 0.15, 0.050},
    {exmo::FaultKind::SensorFreeze, 7.0, "stale_sensor", 0.5, 0.001},
    {exmo::FaultKind::PumpDrop, 0.0, "pump_drop", 2.5, 0.001, 0.0, false},
    {exmo::FaultKind::PumpDrop, 2.0, "pump_drop", 0.3, 0.001, 0.0, false},
    {exmo::FaultKind::PumpDrop, 7.0, "", 0.0, 0.001, 0.0, false},
    {exmo::FaultKind::PumpDrop, 2.0, "", 0.0, 0.005, 0.2, false},
    {exmo::FaultKind::PumpDrop, 7.0, "", 0.0, 0.001, 0.2, false},
    {exmo::FaultKind::EmergencyStop, 2.0, "estop", 0.0, 0.005, 0.0, false},
    {exmo::FaultKind::EmergencyStop, 7.0, "estop", 0.0, 0.001, 0.0, false},
};

//! One run of the table's motion with `c` on `drive`, checked against its bounds; prints the
//! row docs/simulation.md quotes.
void check(const Case& c, exmo::Drive drive) {
  const exmo::ProgramFile file =
      exmo::parse_program_file(moving_program, EXMO_SOURCE_DIR, "moving.yaml");
  const exmo::Plan plan = exmo::plan(file.program);
  exmo::SimulationOptions options = file.simulation;
  exmo::Fault fault;
  fault.kind = c.kind;
  fault.at = c.at;
  fault.drive = drive;
  if (c.kind == exmo::FaultKind::PumpDrop) fault.fraction = c.fraction;
  options.faults = {fault};
  options.seed = 1;
  const exmo::SimulationResult result = exmo::simulate_program(file.program, plan, options);
  const Outcome o = outcome(plan, result, c.at);
  std::string fault_name(exmo::name(c.kind));
  if (c.kind == exmo::FaultKind::PumpDrop) {
    fault_name += fmt::format(" to {:.0f}%", c.fraction * 100.0);
  }
  if (c.kind == exmo::FaultKind::SensorJump) fault_name += " 50 mm";
  const std::string drive_name = c.every_drive ? std::string(exmo::name(drive)) : "—";
  const char* when = c.at == 0.0 ? "start (0 s)" : c.at == 2.0 ? "moving (2 s)" : "holding (7 s)";
  std::printf("| %s | %s | %s | %s | %s | %.1f mm |\n", fault_name.c_str(), drive_name.c_str(),
              when, o.delay ? fmt::format("{:.2f} s", *o.delay).c_str() : "no stop",
              o.cause.c_str(), o.excursion * 1e3);
  const std::string what = fmt::format("{} on the {} at {} s", fault_name, drive_name, c.at);
  if (c.cause.empty()) {
    EXPECT_FALSE(o.delay) << what << ": stopped as " << o.cause;
    EXPECT_TRUE(exmo::reached_end(result.metrics)) << what;
  } else {
    ASSERT_TRUE(o.delay) << what << ": no stop";
    EXPECT_EQ(o.cause, c.cause) << what;
    EXPECT_LE(*o.delay, c.max_delay + 1e-9) << what;
  }
  EXPECT_LE(o.excursion, c.max_excursion) << what;
}

TEST(FaultsMoving, EachFaultIsCaughtByItsNameWithinTheDocumentedBounds) {
  for (const Case& c : documented) {
    if (!c.every_drive) {
      check(c, exmo::Drive::Boom);
      continue;
    }
    for (const exmo::Drive drive : exmo::drives) check(c, drive);
  }
}

}  // namespace
