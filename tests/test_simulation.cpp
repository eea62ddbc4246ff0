// The closed loop (simulation.hpp): every example tracked within bounds, every fault detected and
// the fixture stopped inside its strokes, and a taught cycle recorded and reproduced.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <string>

#include "../src/sim/events.hpp"  // the simulation's private event builders
#include "exmo/exmo.hpp"

namespace {

using exmo::Vec3;

//! A PTP2 motion that moves all three cylinders for 6 s, well inside the limits.
const std::string moving_program = R"(machine: exact
method: ptp2
points: [[1.00, 1.15, 0.95], [1.20, 1.45, 1.15]]
interpolation: cubic
timing: {mode: proportional, total_time: 6 s}
)";

struct Simulated {
  exmo::Plan plan;
  exmo::SimulationResult result;
};

Simulated run(const std::string& text, const std::vector<exmo::Fault>& faults = {}) {
  const exmo::ProgramFile file = exmo::parse_program_file(text, EXMO_SOURCE_DIR, "test.yaml");
  Simulated r{exmo::plan(file.program), {}};
  exmo::SimulationOptions options = file.simulation;
  options.faults.insert(options.faults.end(), faults.begin(), faults.end());
  r.result = exmo::simulate_program(file.program, r.plan, options);
  return r;
}

const exmo::SimulationEvent* find_event(const exmo::SimulationResult& result,
                                        const std::string& kind) {
  for (const auto& event : result.events) {
    if (event.kind == kind) return &event;
  }
  return nullptr;
}

//! No cylinder left its stroke, and once at rest after a stop nothing moved again.
void expect_safe(const Simulated& r) {
  const exmo::Machine& m = r.plan.machine;
  const auto& metrics = r.result.metrics;
  EXPECT_TRUE((metrics.min_length.array() >= m.min_lengths().array()).all());
  EXPECT_TRUE((metrics.max_length.array() <= m.max_lengths().array()).all());
  if (!metrics.rest_time) return;
  const Vec3* rest = nullptr;
  for (const auto& s : r.result.samples) {
    if (s.t < *metrics.rest_time - 1e-9) continue;
    if (!rest) rest = &s.actual;
    EXPECT_EQ(s.actual, *rest) << "moved after coming to rest, at " << s.t << " s";
  }
}

TEST(Simulation, PlainMotionTracksAndSettles) {
  const Simulated r = run(moving_program);
  const auto& m = r.result.metrics;
  EXPECT_FALSE(m.stop_time);
  ASSERT_TRUE(m.settling_time);
  EXPECT_LT(*m.settling_time, 1.5);
  EXPECT_LT(m.max_error.maxCoeff(), 0.01);
  EXPECT_GT(m.rms_error.minCoeff(), 0.0) << "a PI lags a moving set point";
  EXPECT_EQ(m.flow_sharing_periods, 0);
  EXPECT_GT(m.peak_pump_flow, 0.0);
  EXPECT_LE(m.peak_pump_flow, r.result.plant.pump_flow * (1 + 1e-12));
  expect_safe(r);
  // tracking.csv and metrics.json carry the contract's columns and keys.
  std::ostringstream csv;
  exmo::write_tracking_csv(r.result, csv);
  EXPECT_EQ(csv.str().substr(0, csv.str().find('\n')),
            "t,boom_set,arm_set,bucket_set,boom,arm,bucket,boom_u,arm_u,bucket_u,x_set,y_set,"
            "phi_set,x,y,phi,pump_flow,flow_shared,plan_t,rate");
  const auto metrics = exmo::metrics_json(r.result);
  for (const char* key : {"rms_error", "max_error", "path_deviation_max", "peak_pump_flow",
                          "events", "settling_time", "flow_sharing"}) {
    EXPECT_TRUE(metrics.contains(key)) << key;
  }
  EXPECT_DOUBLE_EQ(metrics["max_error"]["arm"].get<double>(), m.max_error[1]);
  // The report carries Fig. 6's series.
  const auto data = exmo::report_data_json(r.plan, &r.result);
  EXPECT_EQ(data["simulation"]["series"]["t"].size(), r.result.samples.size());
  EXPECT_TRUE(data["simulation"]["series"]["output_percent"].contains("bucket"));
}

TEST(Simulation, ARunEndingFarFromItsLastSetPointDidNotReachItsEnd) {
  // The PI alone, given 0.1 s after the last set point: the arm lags 13 mm behind at the end.
  const std::string text =
      "machine: exact\nmethod: ptp2\nspace: cylinders\npoints:\n"
      "  - [1.089781, 1.194685, 1.052883]\n  - [1.089811, 1.371385, "
      "1.084743]\ntiming: {mode: time_optimal}\n"
      "simulation: {settle_time: 0.1 s, controller: pi}\n";
  const Simulated r = run(text);
  const auto& m = r.result.metrics;
  EXPECT_FALSE(m.stop_time);
  ASSERT_TRUE(m.missed_end);
  EXPECT_EQ(m.missed_end->drive, exmo::Drive::Arm);
  EXPECT_NEAR(m.missed_end->distance, std::abs(m.final_error[1]), 1e-12);
  EXPECT_GT(m.missed_end->distance, 0.01);
  EXPECT_DOUBLE_EQ(m.missed_end->limit, 0.01);  // 10 × the settle tolerance of 1 mm
  EXPECT_FALSE(exmo::reached_end(m));
  const auto* event = find_event(r.result, "not_reached");
  ASSERT_NE(event, nullptr);
  EXPECT_DOUBLE_EQ(event->time, r.result.samples.back().t);
  EXPECT_EQ(event->detail,
            fmt::format("the run did not reach its end: the arm cylinder ended {:.1f} mm from its "
                        "last set point, more than 10.0 mm (10 × the settle tolerance of 1.0 mm)",
                        m.missed_end->distance * 1e3));
  // The bound is ten times the tolerance: at 5 mm the same run ends within its 50 mm.
  const exmo::ProgramFile file = exmo::parse_program_file(text, EXMO_SOURCE_DIR, "test.yaml");
  exmo::SimulationOptions loose = file.simulation;
  loose.settle_tolerance = 5e-3;
  const auto within = exmo::simulate_program(file.program, r.plan, loose);
  EXPECT_FALSE(within.metrics.missed_end);
  EXPECT_TRUE(exmo::reached_end(within.metrics));
  EXPECT_EQ(find_event(within, "not_reached"), nullptr);
  // A stopped run is told by its stop, not also as short of its end.
  const Simulated stopped = run(text, {exmo::Fault{exmo::FaultKind::EmergencyStop, 0.5}});
  EXPECT_TRUE(stopped.result.metrics.stop_time);
  EXPECT_FALSE(stopped.result.metrics.missed_end);
}

TEST(Simulation, FeedforwardTracksCloserThanPiAlone) {
  const Simulated pi = run(moving_program + "simulation: {controller: pi}\n");
  const Simulated ff = run(moving_program);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LT(ff.result.metrics.max_error[i], 0.5 * pi.result.metrics.max_error[i]) << i;
  }
}

TEST(Simulation, GravityAndCuttingLoadsSlowTheMotion) {
  const Simulated free = run(moving_program);
  const Simulated loaded =
      run(moving_program + "simulation: {load: {gravity: true, cutting_resistance: 20 kN/m}}\n");
  EXPECT_GT(loaded.result.metrics.rms_error[0], free.result.metrics.rms_error[0])
      << "lifting the fixture's weight costs the boom flow";
}

TEST(Simulation, OnlineStepperDrivesThePumpTimedPtp2) {
  const std::string text = R"(machine: exact
method: ptp2
points: [[1.00, 1.15, 0.95], [1.20, 1.45, 1.15], [1.05, 1.30, 1.00]]
timing: {mode: pump}
simulation: {time_scaling: false}
)";
  const exmo::Program program = exmo::parse_program(text, EXMO_SOURCE_DIR, "test.yaml");
  ASSERT_TRUE(exmo::runs_online(program));
  const Simulated r = run(text);
  // The stepper gives the same set points the plan sampled from it.
  ASSERT_GE(r.result.samples.size(), r.plan.table.rows.size());
  for (std::size_t k = 0; k < r.plan.table.rows.size(); ++k) {
    EXPECT_NEAR((r.result.samples[k].set_point - r.plan.table.rows[k].cylinders).norm(), 0.0, 1e-9)
        << "sample " << k;
  }
  EXPECT_TRUE(r.result.metrics.settling_time);
}

//! What simulate_program says when the online stepper refuses the motion of a program that
//! planned, after `spoil` changed the program or its plan.
template <typename Spoil>
std::string online_refusal(Spoil spoil) {
  const std::string text = R"(machine: exact
method: ptp2
points: [[1.00, 1.15, 0.95], [1.20, 1.45, 1.15], [1.05, 1.30, 1.00]]
timing: {mode: pump}
)";
  const exmo::ProgramFile file = exmo::parse_program_file(text, EXMO_SOURCE_DIR, "test.yaml");
  exmo::Program program = file.program;
  exmo::Plan plan = exmo::plan(program);
  spoil(program, plan);
  try {
    exmo::simulate_program(program, plan, file.simulation);
  } catch (const std::invalid_argument& error) {
    return error.what();
  }
  return "no error";
}

TEST(Simulation, OnlineStepperRefusalsNameTheirCause) {
  const std::string prefix = "the online stepper cannot start this program's motion ";
  EXPECT_EQ(
      online_refusal([](exmo::Program& program, exmo::Plan&) { program.ptp2().points.resize(1); }),
      prefix + "(no_nodes): no nodal point to move to");
  EXPECT_EQ(online_refusal([](exmo::Program& program, exmo::Plan&) {
              program.ptp2().points.resize(exmo::OnlineStepper::max_nodes + 1, Vec3(1.1, 1.3, 1.0));
            }),
            prefix +
                "(too_many_nodes): more nodal points than the stepper holds, 128 after the "
                "start, at most 127");
  EXPECT_EQ(online_refusal([](exmo::Program&, exmo::Plan& plan) {
              plan.table.rows.front().cylinders[1] = NAN;
            }),
            prefix + "(current_not_finite): the present cylinder lengths are not finite");
  EXPECT_EQ(online_refusal([](exmo::Program& program, exmo::Plan&) {
              program.ptp2().points[2][0] = INFINITY;
            }),
            prefix + "(node_not_finite): a nodal point is not finite: points[2]");
  EXPECT_EQ(online_refusal([](exmo::Program&, exmo::Plan& plan) { plan.table.sample_time = 0.0; }),
            prefix + "(sample_time_not_positive): the sample time is not positive");
  EXPECT_EQ(online_refusal([](exmo::Program&, exmo::Plan& plan) {
              plan.summary.planning_limits.max_speed[0] = 0.0;
            }),
            prefix + "(speed_limit_not_positive): a cylinder's speed limit is not positive");
  EXPECT_EQ(online_refusal([](exmo::Program&, exmo::Plan& plan) {
              plan.summary.planning_limits.max_acceleration[2] = -1.0;
            }),
            prefix +
                "(acceleration_limit_not_positive): a cylinder's acceleration limit is not "
                "positive");
}

struct ExampleBound {
  const char* file;
  double max_error;  //!< m, on any cylinder; measured values are in docs/simulation.md
};

class EveryExample : public testing::TestWithParam<ExampleBound> {};

TEST_P(EveryExample, TracksWithinItsBoundAndNeverStops) {
  const exmo::ProgramFile file = exmo::load_program_file(std::filesystem::path(EXMO_SOURCE_DIR) /
                                                         "examples" / GetParam().file);
  const exmo::Plan plan = exmo::plan(file.program);
  const Simulated r{plan, exmo::simulate_program(file.program, plan, file.simulation)};
  const auto& m = r.result.metrics;
  EXPECT_FALSE(find_event(r.result, "stop")) << find_event(r.result, "stop")->detail;
  EXPECT_LT(m.max_error.maxCoeff(), GetParam().max_error);
  EXPECT_GT(m.max_error.maxCoeff(), 0.0);
  EXPECT_LT(m.final_error.cwiseAbs().maxCoeff(), 0.005);
  expect_safe(r);
}

INSTANTIATE_TEST_SUITE_P(Examples, EveryExample,
                         testing::Values(ExampleBound{"ptp1-fig1.yaml", 0.025},
                                         ExampleBound{"ptp2-fig3.yaml", 0.045},
                                         ExampleBound{"ptp2-fig4.yaml", 0.025},
                                         ExampleBound{"teach-in-cycle.yaml", 0.03},
                                         ExampleBound{"cpc-fig7.yaml", 0.025},
                                         ExampleBound{"cycle-trench.yaml", 0.03},
                                         ExampleBound{"cycle-slope.yaml", 0.03}),
                         [](const auto& info) {
                           std::string name = info.param.file;
                           name = name.substr(0, name.find('.'));
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

exmo::Fault fault(exmo::FaultKind kind, double at, exmo::Drive drive = exmo::Drive::Boom) {
  exmo::Fault f;
  f.kind = kind;
  f.at = at;
  f.drive = drive;
  return f;
}

TEST(Faults, EmergencyStopClosesTheValvesAtOnce) {
  const Simulated r = run(moving_program, {fault(exmo::FaultKind::EmergencyStop, 2.0)});
  const auto* estop = find_event(r.result, "estop");
  ASSERT_TRUE(estop);
  EXPECT_DOUBLE_EQ(estop->time, 2.0);
  ASSERT_TRUE(r.result.metrics.rest_time);
  EXPECT_LE(*r.result.metrics.rest_time - 2.0, 0.011) << "the unloaded pump stops every cylinder";
  expect_safe(r);
}

TEST(Faults, StuckValveIsCaughtByItsDriveModelAndThePumpUnloaded) {
  const Simulated r =
      run(moving_program, {fault(exmo::FaultKind::ValveStuck, 2.0, exmo::Drive::Bucket)});
  const auto* stop = find_event(r.result, "stop");
  ASSERT_TRUE(stop) << "a stuck valve must end in a stop";
  EXPECT_NE(stop->detail.find("(valve_stuck)"), std::string::npos) << stop->detail;
  // The spool stuck open keeps the bucket at its speed of 2 s while the set point speeds up:
  // the cylinder falls behind what its valve's command should give, long before the tracking
  // bound (42 mm, reached only at 6.2 s).
  EXPECT_LE(stop->time - 2.0, 1.0);
  ASSERT_TRUE(r.result.metrics.rest_time);
  EXPECT_LE(*r.result.metrics.rest_time - stop->time, 0.26 + 0.011) << "the stop ramp, then rest";
  expect_safe(r);
}

TEST(Faults, FrozenSensorIsStaleAndStops) {
  const Simulated r =
      run(moving_program, {fault(exmo::FaultKind::SensorFreeze, 2.0, exmo::Drive::Arm)});
  const auto* stop = find_event(r.result, "stop");
  ASSERT_TRUE(stop);
  EXPECT_NE(stop->detail.find("stale_sensor"), std::string::npos) << stop->detail;
  EXPECT_LE(stop->time - 2.0, 0.12);
  ASSERT_TRUE(r.result.metrics.rest_time);
  EXPECT_LE(*r.result.metrics.rest_time - stop->time, 0.27);
  expect_safe(r);
}

TEST(Faults, JumpingSensorIsASensorJumpAndStops) {
  exmo::Fault jump = fault(exmo::FaultKind::SensorJump, 2.0, exmo::Drive::Boom);
  jump.offset = 0.05;
  const Simulated r = run(moving_program, {jump});
  const auto* stop = find_event(r.result, "stop");
  ASSERT_TRUE(stop);
  EXPECT_NE(stop->detail.find("(sensor_jump)"), std::string::npos) << stop->detail;
  EXPECT_DOUBLE_EQ(stop->time, 2.0);
  expect_safe(r);
}

// A cut to 99.6% of the demand once read "to 100% at most"; whole percents elsewhere.
TEST(Faults, FlowSharingEventsNeverRoundACutUpTo100Percent) {
  const double pump = 40.0 / 60000.0;  // m³/s
  for (const auto& [ratio, written] : std::vector<std::pair<double, std::string>>{
           {0.996, "to 99.6% at most"}, {0.9999, "to 99.9% at most"}, {0.962, "to 96% at most"}}) {
    std::vector<exmo::SimulationEvent> events;
    exmo::detail::FlowSharingEvents sharing;
    sharing.sample(0.0, true, ratio, pump, events);
    sharing.sample(0.01, false, 1.0, pump, events);
    ASSERT_EQ(events.size(), 1u);
    EXPECT_NE(events[0].detail.find(written), std::string::npos) << events[0].detail;
  }
}

// The flow-sharing events once quoted the pump's nominal flow after a pump_drop had lowered it.
TEST(Faults, FlowSharingEventsQuoteTheFlowThePumpGaveThen) {
  exmo::Fault half = fault(exmo::FaultKind::PumpDrop, 1.0);
  half.fraction = 0.5;
  exmo::Fault fifth = fault(exmo::FaultKind::PumpDrop, 2.0);
  fifth.fraction = 0.2;
  const Simulated r = run(moving_program, {half, fifth});
  const double nominal = r.result.plant.pump_flow;
  const auto quoted = [](double flow) {  // as the event words it, in l/min
    return fmt::format("({:.1f} l/min)", flow * 60e3);
  };
  int after_each_drop[2] = {0, 0};
  for (const auto& event : r.result.events) {
    if (event.kind != "flow_sharing" || !event.detail.starts_with("until ")) continue;
    const double until = std::stod(event.detail.substr(6));
    double fraction = 1.0, next_drop = 1.0;
    if (event.time >= 2.0 - 1e-9) {
      fraction = 0.2;
      next_drop = INFINITY;
      ++after_each_drop[1];
    } else if (event.time >= 1.0 - 1e-9) {
      fraction = 0.5;
      next_drop = 2.0;
      ++after_each_drop[0];
    }
    EXPECT_NE(event.detail.find(quoted(fraction * nominal)), std::string::npos)
        << event.time << " s: " << event.detail;
    // An interval ends where the pump's flow changes: none spans a drop.
    EXPECT_LE(until, next_drop + 0.005) << event.time << " s: " << event.detail;
  }
  EXPECT_GT(after_each_drop[0], 0) << "half the flow shares it in this motion";
  EXPECT_GT(after_each_drop[1], 0) << "a fifth of the flow shares it in this motion";
}

TEST(Faults, PumpDropToAFifthSlowsTheRunToThePumpsPace) {
  exmo::Fault drop = fault(exmo::FaultKind::PumpDrop, 2.0);
  drop.fraction = 0.2;
  const Simulated r = run(moving_program, {drop});
  const double left = 0.2 * r.result.plant.pump_flow;
  for (const auto& s : r.result.samples) {
    if (s.t > 2.0) {
      EXPECT_LE(s.pump_flow, left * (1 + 1e-9)) << s.t;
    }
  }
  EXPECT_TRUE(find_event(r.result, "flow_sharing"));
  // Time scaling slows the set points to what a fifth of the flow can feed: the run goes on,
  // slower, along its path, and ends where it was planned to.
  const auto& m = r.result.metrics;
  EXPECT_FALSE(find_event(r.result, "stop"));
  EXPECT_GT(m.motion_time, 1.5 * m.plan_duration);
  EXPECT_LT(m.path_deviation_max, 0.01);
  EXPECT_LT(m.final_error.cwiseAbs().maxCoeff(), 0.005);
  // Without time scaling, the lag grows past the tracking bound and the fixture stops.
  const Simulated fixed =
      run(moving_program + "simulation: {time_scaling: false, controller: pi}\n", {drop});
  const auto* stop = find_event(fixed.result, "stop");
  ASSERT_TRUE(stop) << "a fifth of the flow cannot keep up with this motion on its own clock";
  EXPECT_NE(stop->detail.find("tracking_error"), std::string::npos);
  expect_safe(r);
  expect_safe(fixed);
}

TEST(Faults, ProgramAndCommandLineFormsAreRead) {
  const exmo::ProgramFile program = exmo::parse_program_file(
      moving_program +
          "faults: [{kind: pump_drop, at: 2 s, fraction: 0.3}, {kind: sensor_freeze, drive: arm, "
          "at: 3 s}, {kind: valve_stuck, drive: bucket, at: 3 s}, {kind: estop, at: 4 s}]\n",
      EXMO_SOURCE_DIR, "test.yaml");
  ASSERT_EQ(program.simulation.faults.size(), 4u);
  EXPECT_EQ(program.simulation.faults[0].kind, exmo::FaultKind::PumpDrop);
  EXPECT_DOUBLE_EQ(program.simulation.faults[0].fraction, 0.3);
  EXPECT_EQ(program.simulation.faults[1].drive, exmo::Drive::Arm);
  EXPECT_DOUBLE_EQ(program.simulation.faults[3].at, 4.0);
  const exmo::Fault parsed =
      exmo::parse_fault("{kind: sensor_jump, drive: bucket, at: 1500 ms, offset: 20 mm}");
  EXPECT_EQ(parsed.kind, exmo::FaultKind::SensorJump);
  EXPECT_DOUBLE_EQ(parsed.at, 1.5);
  EXPECT_DOUBLE_EQ(parsed.offset, 0.02);
}

TEST(ManualTeachIn, ManualDigCycleIsRecordedAndReproducedThroughTheController) {
  const exmo::Machine machine = exmo::load_machine("exact");
  const exmo::PlantParameters plant = exmo::plant_parameters(machine);
  const Vec3 start = (machine.min_lengths() + machine.max_lengths()) / 2;
  const exmo::LeverScript levers =
      exmo::dig_cycle_levers(plant, exmo::CylinderLimits::from(machine), start);
  const exmo::Recording recording = exmo::record_manual(plant, levers, start, 0.01);
  ASSERT_GT(recording.times.size(), 500u);
  Vec3 travel = Vec3::Zero();
  for (const Vec3& p : recording.positions) travel = travel.cwiseMax((p - start).cwiseAbs());
  EXPECT_TRUE((travel.array() > 0.05).all()) << "every cylinder was driven";

  const std::filesystem::path directory =
      std::filesystem::path(testing::TempDir()) / "exmo_teach_in";
  std::filesystem::create_directories(directory);
  {
    std::ofstream csv(directory / "recording.csv");
    exmo::write_recording_csv(recording, csv);
  }
  const exmo::Program program = exmo::parse_program(
      "machine: exact\nmethod: teach_in\nrecording: recording.csv\ndecimate: 4\nclose_cycle: "
      "true\n",
      directory, "teach-in.yaml");
  const exmo::Plan plan = exmo::plan(program);
  const exmo::SimulationResult result =
      exmo::simulate(plan.machine, plan.table, plan.summary.limits, {});
  EXPECT_FALSE(result.metrics.stop_time);
  // The reproduction, sample by sample over the taught part, against what was taught.
  double largest = 0.0, squares = 0.0;
  for (std::size_t k = 0; k < recording.times.size(); ++k) {
    const double error = (result.samples[k].actual - recording.positions[k]).cwiseAbs().maxCoeff();
    largest = std::max(largest, error);
    squares += error * error;
  }
  const double rms = std::sqrt(squares / static_cast<double>(recording.times.size()));
  EXPECT_LT(largest, 0.015) << "stated tolerance: 15 mm at any cylinder";
  EXPECT_LT(rms, 0.005) << "and 5 mm RMS";
  // Closing the cycle brings it back to where the teaching began.
  EXPECT_LT((result.samples.back().actual - recording.positions.front()).cwiseAbs().maxCoeff(),
            0.002);
}

TEST(ManualTeachIn, LeverScriptErrorsNameRowAndColumn) {
  const std::filesystem::path file = std::filesystem::path(testing::TempDir()) / "levers.csv";
  const auto error_of = [&](const std::string& text) {
    std::ofstream(file) << text;
    try {
      exmo::load_lever_script(file);
    } catch (const std::invalid_argument& error) {
      return std::string(error.what());
    }
    return std::string("(no error)");
  };
  EXPECT_NE(error_of("t,boom,arm,bucket\n0,0,0,0\n1,0.5,1.5,0\n")
                .find(":3: column arm: lever 1.5 is outside [-1, 1]"),
            std::string::npos);
  EXPECT_NE(error_of("t,boom,arm,bucket\n0,0,0,0\n0,0,0,0\n")
                .find(":3: column t: 0 s does not come after 0 s"),
            std::string::npos);
  EXPECT_NE(error_of("t,b,a,k\n").find(":1: the header must be t,boom,arm,bucket"),
            std::string::npos);
  EXPECT_NE(error_of("t,boom,arm,bucket\n0,0,x,0\n").find(":2: column arm: 'x' is not a number"),
            std::string::npos);
}

}  // namespace
