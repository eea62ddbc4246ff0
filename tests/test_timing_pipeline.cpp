// The shared timing pipeline, method by method (docs/planning.md "One timing pipeline"): no
// limit broken at 1 ms, a duration that does not depend on the sample time, and the issue's
// targets, each against a reference computed here from the table itself.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <iostream>
#include <random>
#include <string>
#include <vector>

#include "exmo/exmo.hpp"

namespace {

using exmo::Vec3;

//! s, the speed-and-pump time along a table's own path: for each row, the longest any cylinder's
//! step takes at its speed limit, or the pump at its flow (a lower bound on any timing of it).
double speed_and_pump_time(const exmo::Plan& plan) {
  const exmo::CylinderLimits& limits = plan.summary.limits;
  double time = 0.0;
  for (std::size_t k = 1; k < plan.table.rows.size(); ++k) {
    const Vec3 step = plan.table.rows[k].cylinders - plan.table.rows[k - 1].cylinders;
    double row = limits.pump_flow_m3s > 0.0 ? limits.flow(step) / limits.pump_flow_m3s : 0.0;
    for (int i = 0; i < 3; ++i) row = std::max(row, std::abs(step[i]) / limits.max_speed[i]);
    time += row;
  }
  return time;
}

exmo::Program example(const std::string& name) {
  return exmo::load_program(std::string(EXMO_SOURCE_DIR) + "/examples/" + name + ".yaml");
}

//! The programs each method is checked on: the examples, and variants with other timings.
std::vector<std::pair<std::string, exmo::Program>> programs() {
  std::vector<std::pair<std::string, exmo::Program>> all;
  for (const std::string name : {"ptp1-fig1", "ptp2-fig3", "cpc-fig7", "cpc-time-optimal",
                                 "cpc-corner", "cycle-trench", "cycle-slope", "site/grade"}) {
    all.emplace_back(name, example(name));
  }
  exmo::Program fastest = example("ptp1-fig1");
  fastest.ptp1().minimum_time = true;
  all.emplace_back("ptp1-fig1, total_time: min", fastest);
  fastest.ptp1().node_tolerance = 0.0;
  all.emplace_back("ptp1-fig1, total_time: min, node_tolerance 0", fastest);
  exmo::Program trapezoid = example("ptp1-fig1");
  trapezoid.ptp1().timing = exmo::Ptp1Timing::Trapezoid;
  trapezoid.ptp1().speed = 0.3;
  trapezoid.ptp1().acceleration = 0.5;
  all.emplace_back("ptp1-fig1, trapezoid", trapezoid);
  for (const exmo::TimingMode mode :
       {exmo::TimingMode::Trapezoid, exmo::TimingMode::CylinderSpeed}) {
    exmo::Program ptp2 = example("ptp2-fig4");
    ptp2.ptp2().timing.mode = mode;
    // cylinder_speed leaves the pump out: a pump that cannot bind, so that its table is valid.
    if (mode == exmo::TimingMode::CylinderSpeed) ptp2.limits.pump_flow_m3s = 1.0;
    all.emplace_back(fmt::format("ptp2-fig4, {}", exmo::name(mode)), ptp2);
  }
  exmo::Program conventional = example("ptp2-fig4");
  conventional.ptp2().timing.mode = exmo::TimingMode::Conventional;
  conventional.ptp2().timing.total_time = 30.0;
  conventional.ptp2().timing.node_speeds.assign(conventional.ptp2().points.size(), 0.05);
  all.emplace_back("ptp2-fig4, conventional in 30 s", conventional);
  return all;
}

// Every table breaks no limit at 1 ms, and the motion takes as long at 1, 2, 5, 10 and 20 ms: the
// law is continuous in time, so the sample time only decides where the rows fall (a table ends
// at the first row at or after the law's end, at most one period later).
TEST(TimingPipeline, NoLimitBrokenAt1msAndTheDurationIsTheSampleTimes) {
  for (auto [what, program] : programs()) {
    double reference = 0.0;
    for (const double sample_time : {0.001, 0.002, 0.005, 0.01, 0.02}) {
      program.sample_time = sample_time;
      exmo::Plan plan;
      try {
        plan = exmo::plan(program);
      } catch (const std::exception& error) {
        ADD_FAILURE() << what << " at " << sample_time << " s: " << error.what();
        continue;
      }
      EXPECT_NO_THROW(exmo::validate(plan.table, program.machine, exmo::limits_of(program)))
          << what << " at " << sample_time << " s";
      if (sample_time == 0.001) reference = plan.summary.duration;
      EXPECT_NEAR(plan.summary.duration, reference, std::max(0.01 * reference, sample_time))
          << what << " at " << sample_time << " s";
    }
  }
}

// A PTP1 at tolerance 0 stops at each corner; that costs the braking into it and the speed
// gathered again, not a slower motion: at most 4× the speed-and-pump time along its own path.
TEST(TimingPipeline, Ptp1AtToleranceZeroWithinFourTimesItsSpeedAndPumpTime) {
  exmo::Program program = example("ptp1-fig1");
  program.ptp1().minimum_time = true;
  program.ptp1().node_tolerance = 0.0;
  const exmo::Plan plan = exmo::plan(program);
  const double bound = speed_and_pump_time(plan);
  EXPECT_GT(bound, 0.0);
  EXPECT_LE(plan.summary.duration, 4.0 * bound) << plan.summary.duration << " s against " << bound;
}

// A trapezoid through rounded corners slows at the corners only: at most 1.6× time_optimal.
TEST(TimingPipeline, TrapezoidThroughRoundedCornersWithinOnePointSixTimesTimeOptimal) {
  std::mt19937 random(20261225);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const exmo::Machine machine = exmo::load_machine("exact");
  for (int trial = 0; trial < 10; ++trial) {
    exmo::Program program = example("ptp2-fig4");
    std::vector<Vec3> nodes;
    for (int k = 0; k < 5; ++k) {
      Vec3 q;
      for (int i = 0; i < 3; ++i) {
        q[i] = machine.cylinders[i].min_length +
               (0.1 + 0.8 * unit(random)) *
                   (machine.cylinders[i].max_length - machine.cylinders[i].min_length);
      }
      nodes.push_back(q);
    }
    program.ptp2().points = nodes;
    program.ptp2().interpolation = exmo::Interpolation::Linear;
    program.ptp2().node_tolerance = 0.005;
    program.ptp2().timing.mode = exmo::TimingMode::Trapezoid;
    const double trapezoid = exmo::plan(program).summary.duration;
    program.ptp2().timing.mode = exmo::TimingMode::TimeOptimal;
    const double optimal = exmo::plan(program).summary.duration;
    EXPECT_LE(trapezoid, 1.6 * optimal)
        << "trial " << trial << ": " << trapezoid << " s against " << optimal << " s";
    EXPECT_GE(trapezoid, optimal - program.sample_time) << "trial " << trial;
  }
}

// At least 95% of the recordings `exmo teach` makes (the dig cycle from random starts, with the
// machine's sensor noise) plan; a reading at an end stop within the noise is clamped, and said.
TEST(TimingPipeline, ExmoTeachRecordingsPlan) {
  const exmo::Machine machine = exmo::load_machine("exact");
  const exmo::PlantParameters plant = exmo::recording_plant(machine);
  const exmo::CylinderLimits limits = exmo::CylinderLimits::from(machine);
  std::mt19937 random(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int planned = 0, clamped = 0;
  constexpr int recordings = 20;
  for (int trial = 0; trial < recordings; ++trial) {
    Vec3 start;
    for (int i = 0; i < 3; ++i) {
      start[i] = machine.cylinders[i].min_length +
                 (0.05 + 0.9 * unit(random)) *
                     (machine.cylinders[i].max_length - machine.cylinders[i].min_length);
    }
    const exmo::Recording recording =
        exmo::record_manual(plant, exmo::dig_cycle_levers(plant, limits, start), start, 0.01);
    exmo::Program program;
    program.machine = machine;
    program.limits = machine.hydraulics;
    exmo::TeachInProgram teach_in;
    teach_in.times = recording.times;
    teach_in.positions = recording.positions;
    program.method = teach_in;
    try {
      const exmo::Plan plan = exmo::plan(program);
      EXPECT_NO_THROW(exmo::validate(plan.table, machine, exmo::limits_of(program)));
      ++planned;
      clamped += std::any_of(plan.summary.warnings.begin(), plan.summary.warnings.end(),
                             [](const std::string& warning) {
                               return warning.find("clamped to it") != std::string::npos;
                             });
    } catch (const std::exception& error) {
      ADD_FAILURE() << "recording " << trial << ": " << error.what();
    }
  }
  EXPECT_GE(planned, recordings * 95 / 100) << planned << " of " << recordings;
  EXPECT_GT(clamped, 0) << "some of these dig cycles reach an end stop";
  std::cout << planned << " of " << recordings << " planned, " << clamped
            << " with readings clamped to a stroke end\n";
}

//! Random but sensible programs of each method, as YAML: drags and cuts near the ground in front
//! of the machine, and PTP2 moves between random cylinder lengths.
std::string random_program(const std::string& method, std::mt19937& random) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const auto between = [&](double low, double high) { return low + (high - low) * unit(random); };
  if (method == "ptp1") {
    std::string points;
    const double y = between(-1.1, -0.8), f = between(0.6, 1.0);
    for (int k = 0; k < 4; ++k) {
      points += fmt::format(
          "  - {{x: {:.4f}, y: {:.4f}, speed: {:.3f}, heading: 3.1416, cutting_angle: {:.3f}}}\n",
          2.3 - 0.3 * k, y + between(-0.05, 0.05), between(0.05, 0.4), f);
    }
    return fmt::format(
        "machine: exact\nmethod: ptp1\ntotal_time: min\nnode_tolerance: {:.4f}\n"
        "points:\n{}",
        between(0.0, 0.005), points);
  }
  if (method == "cpc") {
    const double y = between(-1.2, -0.8);
    return fmt::format(
        "machine: exact\nmethod: cpc\npath: {{type: line, from: [{:.3f}, {:.3f}], to: [{:.3f}, "
        "{:.3f}]}}\n{}cutting_angle: 0.3\ncutting_angle_range: [0.0, 1.2]\n",
        between(2.4, 2.7), y, between(1.5, 1.8), y + between(-0.1, 0.1),
        unit(random) < 0.5 ? fmt::format("speed: {:.3f}\n", between(0.05, 0.6))
                           : std::string("timing: {mode: time_optimal}\n"));
  }
  const exmo::Machine machine = exmo::load_machine("exact");
  std::string points;
  for (int k = 0; k < 4; ++k) {
    points += "  - [";
    for (int i = 0; i < 3; ++i) {
      const exmo::Cylinder& cylinder = machine.cylinders[i];
      points += fmt::format(
          "{}{:.4f}", i ? ", " : "",
          cylinder.min_length + between(0.1, 0.9) * (cylinder.max_length - cylinder.min_length));
    }
    points += "]\n";
  }
  const char* modes[] = {"{mode: trapezoid}", "{mode: time_optimal}",
                         "{mode: conventional, total_time: 30 s, speeds: [0, 0.05, 0.05, 0]}"};
  return fmt::format(
      "machine: exact\nmethod: ptp2\nspace: cylinders\ninterpolation: linear\nnode_tolerance: "
      "{:.4f}\ntiming: {}\npoints:\n{}",
      between(0.0, 0.004), modes[static_cast<int>(unit(random) * 3) % 3], points);
}

// Random programs of each method: every one that plans breaks no limit at 1 ms, and takes as long
// at 1 ms as at 10 ms; a refusal is a named node or path out of reach, never a limit.
TEST(TimingPipeline, RandomProgramsOfEachMethodHoldAt1msWhateverTheSampleTime) {
  std::mt19937 random(20261225);
  for (const std::string method : {"ptp1", "cpc", "ptp2"}) {
    int planned = 0;
    constexpr int programs = 6;
    for (int trial = 0; trial < programs; ++trial) {
      const std::string text = random_program(method, random);
      std::vector<double> durations;
      for (const char* sample_time : {"1 ms", "10 ms"}) {
        try {
          const exmo::Program program = exmo::parse_program(
              "sample_time: " + std::string(sample_time) + "\n" + text, EXMO_SOURCE_DIR, "p.yaml");
          const exmo::Plan plan = exmo::plan(program);
          EXPECT_NO_THROW(exmo::validate(plan.table, program.machine, exmo::limits_of(program)))
              << method << " " << trial << " at " << sample_time;
          durations.push_back(plan.summary.duration);
        } catch (const exmo::ProgramError& error) {  // a node the bucket cannot take
          if (std::getenv("EXMO_VERBOSE")) std::cout << error.what() << "\n";
          EXPECT_TRUE(std::string(error.what()).find("out of reach") != std::string::npos ||
                      std::string(error.what()).find("cannot take") != std::string::npos)
              << method << " " << trial << ": " << error.what();
        } catch (const exmo::PlanError& error) {
          if (std::getenv("EXMO_VERBOSE")) std::cout << error.what() << "\n";
          EXPECT_EQ(error.kind(), exmo::ErrorKind::Unreachable)
              << method << " " << trial << ": " << error.what() << "\n"
              << text;
        }
      }
      if (durations.size() == 2) {
        ++planned;
        EXPECT_NEAR(durations[1], durations[0], std::max(0.01 * durations[0], 0.01))
            << method << " " << trial << "\n"
            << text;
      }
    }
    EXPECT_GE(planned, programs / 2) << method;
  }
}

// A total time below the fastest the limits allow is refused naming the key and the minimum,
// rounded up to the millisecond; that minimum plans (PTP2 conventional and trapezoid).
TEST(TimingPipeline, ATooShortTotalTimeNamesTheMinimumThatPlans) {
  for (const exmo::TimingMode mode :
       {exmo::TimingMode::Conventional, exmo::TimingMode::Trapezoid}) {
    exmo::Program program = example("ptp2-fig4");
    program.ptp2().timing.mode = mode;
    program.ptp2().timing.total_time = 0.2;
    program.ptp2().timing.node_speeds.assign(program.ptp2().points.size(), 0.05);
    try {
      exmo::plan(program);
      ADD_FAILURE() << exmo::name(mode) << ": 0.2 s planned";
    } catch (const exmo::PlanError& error) {
      const std::string message = error.what();
      const std::string prefix = fmt::format(
          "timing.total_time 0.200 s is shorter than the limits allow for timing mode {}: the "
          "minimum feasible time is ",
          exmo::name(mode));
      ASSERT_EQ(message.rfind(prefix, 0), 0u) << message;
      EXPECT_EQ(error.key(), "timing.total_time");
      ASSERT_TRUE(error.context().limit);
      EXPECT_EQ(message.substr(prefix.size()), fmt::format("{:.3f} s", *error.context().limit));
      program.ptp2().timing.total_time = *error.context().limit;
      EXPECT_NO_THROW(exmo::plan(program)) << exmo::name(mode);
    }
  }
}

// PTP1's timing key: each mode's own keys, and total_time only for conventional.
TEST(TimingPipeline, Ptp1TimingKeysAreChecked) {
  const auto error_of = [](const std::string& keys) {
    try {
      exmo::parse_program(
          "machine: exact\nmethod: ptp1\n" + keys +
              "points:\n"
              "  - {x: 2.3, y: -1.0, speed: 0.2, heading: 3.1416, cutting_angle: 0.8}\n"
              "  - {x: 1.7, y: -1.0, speed: 0.2, heading: 3.1416, cutting_angle: 0.8}\n",
          EXMO_SOURCE_DIR, "p.yaml");
    } catch (const exmo::ProgramError& error) {
      return std::string(error.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(error_of("timing: {mode: time_optimal}\n"), "(no error)");
  EXPECT_EQ(error_of("timing: {mode: trapezoid, speed: 0.2, acceleration: 0.5}\n"), "(no error)");
  EXPECT_EQ(error_of("timing: {mode: conventional}\ntotal_time: 10 s\n"), "(no error)");
  EXPECT_EQ(error_of("timing: {mode: time_optimal}\ntotal_time: 10 s\n"),
            "p.yaml:4: total_time: timing mode time_optimal takes no total_time: it goes as fast "
            "as its program and the limits allow");
  EXPECT_EQ(error_of("timing: {mode: pump}\n"),
            "p.yaml:3: timing.mode: expected conventional, trapezoid or time_optimal for a ptp1 "
            "polyline, got 'pump'");
  EXPECT_EQ(error_of("").rfind("p.yaml:1: total_time: missing required key", 0), 0u)
      << error_of("");
  EXPECT_EQ(error_of("timing: {mode: trapezoid, speed: 0.2}\n")
                .rfind("p.yaml:3: timing.acceleration: missing required key", 0),
            0u)
      << error_of("timing: {mode: trapezoid, speed: 0.2}\n");
  // The trapezoid plans, no faster than its speed anywhere along the path.
  const exmo::Plan plan = exmo::plan(exmo::parse_program(
      "machine: exact\nmethod: ptp1\nsample_time: 1 ms\n"
      "timing: {mode: trapezoid, speed: 0.2, acceleration: 0.5}\npoints:\n"
      "  - {x: 2.3, y: -1.0, speed: 0.2, heading: 3.1416, cutting_angle: 0.8}\n"
      "  - {x: 1.7, y: -1.0, speed: 0.2, heading: 3.1416, cutting_angle: 0.8}\n",
      EXMO_SOURCE_DIR, "p.yaml"));
  EXPECT_EQ(plan.summary.timing, "trapezoid");
  for (std::size_t k = 1; k < plan.table.rows.size(); ++k) {
    const auto& a = plan.table.rows[k - 1].tool;
    const auto& b = plan.table.rows[k].tool;
    EXPECT_LE(std::hypot(b.x - a.x, b.y - a.y) / 0.001, 0.2 * (1.0 + 1e-6)) << k;
  }
  // 0.6 m at 0.2 m/s with ramps of 0.04 m at 0.5 m/s²: 0.6/0.2 + 0.2/0.5 = 3.4 s.
  EXPECT_NEAR(plan.summary.duration, 3.4, 0.002);
}

}  // namespace
