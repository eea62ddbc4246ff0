// CPC's Cartesian timing (the paper's section 3 for a work-space path): the trapezoid in l(t)
// with its ramps from the acceleration, and time_optimal under the cylinders' limits, holding
// the cutting angle; the summary names the law.
#include <gtest/gtest.h>

#include <iostream>
#include <string>

#include "exmo/exmo.hpp"

namespace {

exmo::Program line_program(exmo::CpcTiming timing, double speed, double acceleration = 0.0) {
  exmo::Program program;
  program.method = exmo::CpcProgram{};
  program.machine = exmo::load_machine("exact");
  program.limits = program.machine.hydraulics;
  exmo::CpcProgram& cpc = program.cpc();
  cpc.path = exmo::ToolPath::line({2.0, -1.157}, {1.5, -1.157});
  cpc.timing = timing;
  cpc.speed = speed;
  cpc.acceleration = acceleration;
  cpc.cutting_angle = 0.3;
  cpc.min_cutting_angle = 0.0;
  cpc.max_cutting_angle = 1.2;
  return program;
}

// A set speed the cylinders cannot follow everywhere is a cap: the stretches where a limit binds
// are slowed and listed, the rest runs at the speed. Far too fast, the cut is the time-optimal one
// but for the program's own ramps; time_optimal is never slower.
TEST(CpcTiming, ATooFastSpeedIsSlowedWhereTheLimitsBind) {
  const exmo::Program program = line_program(exmo::CpcTiming::ConstantSpeed, 5.0);
  const exmo::Plan constant = exmo::plan(program);
  const exmo::Plan optimal = exmo::plan(line_program(exmo::CpcTiming::TimeOptimal, 0.0));
  EXPECT_EQ(constant.summary.timing, "constant speed");
  EXPECT_EQ(optimal.summary.timing, "time_optimal");
  EXPECT_NO_THROW(exmo::validate(constant.table, program.machine, exmo::limits_of(program)));
  ASSERT_FALSE(constant.summary.slowed.empty());
  for (const exmo::SlowedSummary& slowed : constant.summary.slowed) {
    EXPECT_GT(slowed.added, 0.0);
    EXPECT_NE(slowed.at.find("m along the path"), std::string::npos) << slowed.at;
  }
  EXPECT_LE(optimal.summary.duration, constant.summary.duration + 1e-9);
  EXPECT_LT(constant.summary.duration, 1.2 * optimal.summary.duration)
      << constant.summary.duration << " s against " << optimal.summary.duration << " s";
  // The cutting angle is held as at constant speed, where eq. (7) leaves it alone.
  for (const exmo::SetPoint& row : optimal.table.rows) {
    if (row.t > 0.1 && row.t < optimal.summary.duration - 0.1) {
      ASSERT_NEAR(row.cutting_angle, 0.3, 1e-6) << row.t;
    }
    ASSERT_NEAR(row.tool.y, -1.157, 1e-9);
  }
}

TEST(CpcTiming, TimeOptimalBreaksNoLimitAtOneMillisecond) {
  exmo::Program program = line_program(exmo::CpcTiming::TimeOptimal, 0.0);
  program.sample_time = 0.001;
  const exmo::Plan plan = exmo::plan(program);
  EXPECT_NO_THROW(exmo::validate(plan.table, program.machine, exmo::limits_of(program)));
  EXPECT_GT(plan.table.rows.size(), 500u);
}

TEST(CpcTiming, TrapezoidRampsFromTheAcceleration) {
  // Ramps of v²/2a = 0.0225 m: (0.5 + 2·0.0225) / 0.15 = 3.633 s.
  const exmo::Plan plan = exmo::plan(line_program(exmo::CpcTiming::Trapezoid, 0.15, 0.5));
  EXPECT_EQ(plan.summary.timing, "trapezoid");
  EXPECT_NEAR(plan.summary.duration, 3.6333, 0.011);
  // At rest, then at 0.5 m/s² along the path: after 0.1 s, 0.5·0.5·0.1² = 2.5 mm.
  EXPECT_NEAR(2.0 - plan.table.rows[10].tool.x, 0.0025, 1e-6);
  // A triangle when the ramps would meet: peak √(a·L) = 0.224 m/s, time 2·√(L/a) = 4.472 s.
  const exmo::Plan triangle = exmo::plan(line_program(exmo::CpcTiming::Trapezoid, 1.0, 0.1));
  EXPECT_NEAR(triangle.summary.duration, 4.4721, 0.011);
}

// A trapezoid too fast for the cylinders is slowed where they need it, never below
// time_optimal's duration.
TEST(CpcTiming, ATooFastTrapezoidIsSlowedWhereTheLimitsBind) {
  const exmo::Program program = line_program(exmo::CpcTiming::Trapezoid, 2.0, 20.0);
  const exmo::Plan plan = exmo::plan(program);
  EXPECT_NO_THROW(exmo::validate(plan.table, program.machine, exmo::limits_of(program)));
  EXPECT_FALSE(plan.summary.slowed.empty());
  const exmo::Plan optimal = exmo::plan(line_program(exmo::CpcTiming::TimeOptimal, 0.0));
  EXPECT_GE(plan.summary.duration, optimal.summary.duration - 1e-9);
}

std::string load_error(const std::string& body) {
  try {
    exmo::parse_program(
        "machine: exact\nmethod: cpc\npath: {type: line, from: [2.0, -1.157], to: [1.5, "
        "-1.157]}\ncutting_angle: 0.3\n" +
            body,
        EXMO_SOURCE_DIR, "c.yaml");
  } catch (const exmo::ProgramError& error) {
    return error.what();
  }
  return "(no error)";
}

TEST(CpcTiming, ProgramFileKeys) {
  EXPECT_EQ(load_error("timing: {mode: time_optimal}\n"), "(no error)");
  EXPECT_EQ(load_error("timing: {mode: trapezoid, speed: 0.2, acceleration: 0.5}\n"), "(no error)");
  EXPECT_EQ(load_error("speed: 0.2\ntiming: {mode: time_optimal}\n"),
            "c.yaml:5: speed: give the speed in timing (timing: {mode: trapezoid, speed, "
            "acceleration}), or speed without timing");
  EXPECT_EQ(load_error("timing: {mode: pump}\n"),
            "c.yaml:5: timing.mode: expected conventional, trapezoid or time_optimal for a cpc "
            "path, got 'pump'");
  // conventional is the set speed, as `speed` alone.
  EXPECT_EQ(load_error("timing: {mode: conventional, speed: 0.2}\n"), "(no error)");
  EXPECT_EQ(load_error("timing: {mode: trapezoid, speed: 0.2}\n")
                .rfind("c.yaml:5: timing.acceleration: missing required key", 0),
            0u)
      << load_error("timing: {mode: trapezoid, speed: 0.2}\n");
  EXPECT_EQ(load_error("timing: {mode: trapezoid, speed: 0.2, acceleration: -1}\n")
                .rfind("c.yaml:5: timing.acceleration: must be positive", 0),
            0u);
  EXPECT_EQ(load_error(""), "c.yaml:1: speed: missing required key");
  const exmo::Program program = exmo::parse_program(
      "machine: exact\nmethod: cpc\npath: {type: line, from: [2.0, -1.157], to: [1.5, -1.157]}\n"
      "cutting_angle: 0.3\ntiming: {mode: trapezoid, speed: 0.2, acceleration: 0.5}\n",
      EXMO_SOURCE_DIR, "c.yaml");
  EXPECT_EQ(program.cpc().timing, exmo::CpcTiming::Trapezoid);
  EXPECT_DOUBLE_EQ(program.cpc().speed, 0.2);
  EXPECT_DOUBLE_EQ(program.cpc().acceleration, 0.5);
}

}  // namespace
