#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "exmo/exmo.hpp"

namespace {

const std::string base_program = R"(machine: exact
sample_time: 10 ms
method: ptp2
space: cylinders
points: [[1.00, 1.20, 1.00], [1.20, 1.40, 1.10]]
interpolation: linear
timing: {mode: time_optimal}
)";

std::string program_error(const std::string& text) {
  try {
    exmo::parse_program(text, EXMO_SOURCE_DIR, "test.yaml");
  } catch (const exmo::ProgramError& error) {
    return error.what();
  }
  return "(no error)";
}

std::string replaced(const std::string& from, const std::string& to) {
  std::string text = base_program;
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  return text.replace(at, from.size(), to);
}

TEST(ProgramFile, LoadsWithUnitsAndDefaults) {
  const exmo::Program program = exmo::parse_program(
      replaced("sample_time: 10 ms", "sample_time: 20 ms\nlimits: {pump_flow: \"30 l/min\"}"),
      EXMO_SOURCE_DIR, "test.yaml");
  EXPECT_EQ(program.method_name(), "ptp2");
  EXPECT_EQ(program.machine.name, "eXact arm");
  EXPECT_DOUBLE_EQ(program.sample_time, 0.02);
  EXPECT_NEAR(program.limits.pump_flow_m3s, 0.0005, 1e-15);
  EXPECT_EQ(program.limits.max_speed, program.machine.hydraulics.max_speed);
  ASSERT_EQ(program.ptp2().points.size(), 2u);
  EXPECT_EQ(program.ptp2().points[1], exmo::Vec3(1.20, 1.40, 1.10));
  EXPECT_EQ(program.ptp2().timing.mode, exmo::TimingMode::TimeOptimal);
}

TEST(ProgramFile, MachinePathIsRelativeToTheProgram) {
  const exmo::Program program = exmo::parse_program(
      "machine: machines/mid20t.yaml\nmethod: ptp2\npoints: [[2.5, 2.5, 2.2], [3.0, 3.0, 2.6]]\n"
      "timing: {mode: pump}\n",
      EXMO_SOURCE_DIR, "test.yaml");
  EXPECT_EQ(program.machine.name, "generic 20 t excavator");
}

TEST(ProgramFile, JsonIsAcceptedToo) {
  const exmo::Program program = exmo::parse_program(
      R"({"machine": "exact", "method": "ptp2", "space": "joints",
          "points": [[0.5, -1.2, -1.5], ["30 deg", "-60 deg", -1.0]],
          "timing": {"mode": "proportional", "total_time": "12 s"}})",
      EXMO_SOURCE_DIR, "request");
  EXPECT_EQ(program.ptp2().space, exmo::Space::Joints);
  EXPECT_NEAR(program.ptp2().points[1][0], M_PI / 6, 1e-15);
  EXPECT_DOUBLE_EQ(*program.ptp2().timing.total_time, 12.0);
}

TEST(ProgramErrors, BadFaultsAndSimulationSettingsAreNamed) {
  EXPECT_NE(program_error(base_program + "faults: [{kind: meteor, at: 1 s}]\n")
                .find("faults[0].kind: unknown fault 'meteor'"),
            std::string::npos);
  EXPECT_NE(program_error(base_program + "faults: [{kind: pump_drop, at: 1 s, fraction: 1.5}]\n")
                .find("faults[0].fraction: the share of the pump's flow left must lie in [0, 1], "
                      "got 1.5"),
            std::string::npos);
  EXPECT_NE(program_error(base_program + "faults: [{kind: valve_stuck, at: 1 s}]\n")
                .find("faults[0].drive: missing required key"),
            std::string::npos);
  EXPECT_NE(program_error(base_program + "faults: [{kind: valve_stuck, drive: stick, at: 1 s}]\n")
                .find("unknown drive 'stick'"),
            std::string::npos);
  EXPECT_NE(program_error(base_program + "faults: [{kind: estop, at: -1 s}]\n")
                .find("faults[0].at: must be >= 0 s"),
            std::string::npos);
  EXPECT_NE(program_error(base_program + "simulation: {load: {cutting_resistance: -5 kN/m}}\n")
                .find("simulation.load.cutting_resistance: must be >= 0 N/m"),
            std::string::npos);
  EXPECT_NE(program_error(base_program + "simulation: {time_scaling: maybe}\n")
                .find("simulation.time_scaling: expected true or false"),
            std::string::npos);
  EXPECT_NE(program_error(base_program + "simulation: {controller: pid}\n")
                .find("simulation.controller: expected feedforward or pi, got 'pid'"),
            std::string::npos);
}

TEST(ProgramErrors, NodalPointOutsideTheStrokeNamesPointAndCylinder) {
  EXPECT_EQ(program_error(replaced("[1.20, 1.40, 1.10]", "[1.20, 1.60, 1.10]")),
            "test.yaml:5: points[1]: nodal point 1: arm cylinder would be 1.600000 m, outside its "
            "stroke [1.046000, 1.556000] m");
}

TEST(ProgramErrors, UnknownTimingModeListsTheModes) {
  EXPECT_EQ(program_error(replaced("time_optimal", "fastest")),
            "test.yaml:7: timing.mode: unknown timing mode 'fastest' (expected one of: "
            "proportional, conventional, trapezoid, cylinder_speed, pump, time_optimal)");
}

TEST(ProgramErrors, MissingAndMisplacedTimingKeys) {
  EXPECT_EQ(program_error(replaced("{mode: time_optimal}", "{mode: proportional}")),
            "test.yaml:7: timing.total_time: required by timing mode proportional");
  EXPECT_EQ(
      program_error(replaced("{mode: time_optimal}", "{mode: time_optimal, total_time: 3 s}")),
      "test.yaml:7: timing.total_time: timing mode time_optimal finds its own duration; "
      "remove total_time");
  EXPECT_EQ(program_error(replaced("{mode: time_optimal}",
                                   "{mode: conventional, total_time: 3 s, speeds: [0.1]}")),
            "test.yaml:7: timing.speeds: expected a list of 2 values, each a number");
  EXPECT_EQ(program_error(replaced("{mode: time_optimal}", "{mode: pump}")
                              .replace(base_program.find("linear"), 6, "cubic")),
            "test.yaml:7: timing.mode: pump is the paper's online PTP2 law: it needs space: "
            "cylinders and interpolation: linear");
}

TEST(ProgramErrors, UnknownKeyMethodAndInterpolation) {
  EXPECT_NE(program_error(replaced("space: cylinders", "spaces: cylinders"))
                .find("test.yaml:4: spaces: unknown key"),
            std::string::npos);
  EXPECT_EQ(program_error(replaced("method: ptp2", "method: ptp3")),
            "test.yaml:3: method: unknown method 'ptp3' (expected one of: ptp1, ptp2, teach_in, "
            "cpc, cycle, grade)");
  EXPECT_EQ(program_error(replaced("interpolation: linear", "interpolation: spline")),
            "test.yaml:6: interpolation: expected linear, blend or cubic, got 'spline'");
}

TEST(ProgramErrors, LimitsMayOnlyBeLowered) {
  EXPECT_EQ(program_error(replaced("sample_time: 10 ms", "limits: {pump_flow: \"50 l/min\"}")),
            "test.yaml:2: limits.pump_flow: 50 l/min exceeds the machine's 40 l/min; a program "
            "may only lower a limit");
}

TEST(ProgramErrors, MachineErrorsAreReportedAtTheMachineKey) {
  EXPECT_NE(program_error(replaced("machine: exact", "machine: bagger"))
                .find("test.yaml:1: machine: unknown machine 'bagger'"),
            std::string::npos);
}

TEST(ProgramErrors, BadSampleTimeAndTooFewPoints) {
  EXPECT_EQ(program_error(replaced("sample_time: 10 ms", "sample_time: 5 s")),
            "test.yaml:2: sample_time: 5 s is outside [0.1 ms, 1 s]");
  EXPECT_EQ(
      program_error(replaced("[[1.00, 1.20, 1.00], [1.20, 1.40, 1.10]]", "[[1.00, 1.20, 1.00]]")),
      "test.yaml:5: points: a path needs at least 2 nodal points (or 1 with start: current)");
}

}  // namespace

namespace {

TEST(ProgramErrors, APumpLimitNeedsTheCylinderAreas) {
  // A machine without hydraulics may leave out bores and rods; a pump limit on it is refused.
  std::ifstream in(std::string(EXMO_SOURCE_DIR) + "/machines/exact.yaml");
  std::stringstream text;
  text << in.rdbuf();
  std::string machine = text.str();
  machine = machine.substr(0, machine.find("cylinders:")) +
            "cylinders:\n  boom: {min_length: 0.905, max_length: 1.305}\n"
            "  arm: {min_length: 1.046, max_length: 1.556}\n"
            "  bucket: {min_length: 0.840, max_length: 1.260}\n";
  const auto directory = std::filesystem::path(testing::TempDir()) / "exmo_no_bores";
  std::filesystem::create_directories(directory);
  std::ofstream(directory / "bare.yaml") << machine;
  const std::string program =
      "machine: bare.yaml\nmethod: ptp2\npoints: [[1.0, 1.2, 1.0], [1.2, 1.4, 1.1]]\n"
      "timing: {mode: time_optimal}\nlimits: {pump_flow: 40 l/min, max_speed: {boom: 0.2, arm: "
      "0.2, bucket: 0.2}, max_acceleration: {boom: 1, arm: 1, bucket: 1}}\n";
  try {
    exmo::parse_program(program, directory, "p.yaml");
    FAIL();
  } catch (const exmo::ProgramError& error) {
    EXPECT_STREQ(error.what(),
                 "p.yaml:5: limits.pump_flow: machine 'eXact arm' gives no bore and rod for its "
                 "boom cylinder, so the pump flow it draws cannot be known");
  }
}

TEST(ProgramErrors, ThePumpModeHoldsALimitedNumberOfNodes) {
  std::string points = "points: [";
  for (int k = 0; k < 130; ++k) points += k % 2 ? "[1.0, 1.2, 1.0]," : "[1.1, 1.3, 1.1],";
  points.back() = ']';
  try {
    exmo::parse_program("machine: exact\nmethod: ptp2\n" + points + "\ntiming: {mode: pump}\n",
                        EXMO_SOURCE_DIR, "p.yaml");
    FAIL();
  } catch (const exmo::ProgramError& error) {
    EXPECT_STREQ(error.what(),
                 "p.yaml:3: points: 130 nodal points: the online stepper (timing "
                 "mode pump) holds at most 128");
  }
}

}  // namespace
