// The paper's control parameters as inputs: `control: {boom: {Kreg, Tireg, Tdreg}, …}` in the
// machine file or the program, over exmo's defaults (the paper's arm and bucket gains, the boom's
// derived); bad gains are refused naming the key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "exmo/exmo.hpp"

namespace {

//! machines/exact.yaml with `extra` appended, written to a fresh file.
std::filesystem::path exact_with(const std::string& extra) {
  const auto dir = std::filesystem::path(testing::TempDir()) / "control-gains";
  std::filesystem::create_directories(dir);
  std::ifstream in(std::string(EXMO_SOURCE_DIR) + "/machines/exact.yaml");
  std::stringstream text;
  text << in.rdbuf() << "\n" << extra;
  std::ofstream(dir / "exact-control.yaml") << text.str();
  return dir / "exact-control.yaml";
}

std::string machine_error(const std::string& extra) {
  try {
    exmo::load_machine_file(exact_with(extra));
  } catch (const exmo::Error& error) {
    const std::string message = error.what();
    return message.substr(message.find("exact-control.yaml"));
  }
  return "(no error)";
}

const std::string program_text =
    "machine: exact\nmethod: ptp2\ntiming: {mode: time_optimal}\npoints: [[1.0, 1.3, 1.0], "
    "[1.1, 1.3, 1.0]]\n";

std::string program_error(const std::string& extra) {
  try {
    exmo::parse_program_file(program_text + extra, EXMO_SOURCE_DIR, "p.yaml");
  } catch (const exmo::ProgramError& error) {
    return error.what();
  }
  return "(no error)";
}

TEST(ControlGains, ThePapersGainsAreTheDefault) {
  const exmo::Machine machine = exmo::load_machine("exact");
  const auto gains = exmo::gains_with(exmo::plant_parameters(machine), machine.control);
  EXPECT_EQ(gains[1].gain, exmo::paper_arm_gains.gain);
  EXPECT_EQ(gains[1].integral_time, exmo::paper_arm_gains.integral_time);
  EXPECT_EQ(gains[2].gain, exmo::paper_bucket_gains.gain);
  EXPECT_EQ(gains[2].integral_time, exmo::paper_bucket_gains.integral_time);
  EXPECT_EQ(gains[0].gain, exmo::default_gains(exmo::plant_parameters(machine))[0].gain);
}

TEST(ControlGains, TheMachineFileSetsThem) {
  const exmo::Machine machine = exmo::load_machine_file(
      exact_with("control:\n  boom: {Kreg: 3.5, Tireg: 0.4}\n  bucket: {Tdreg: 20 ms}\n"));
  EXPECT_EQ(machine.control[0].gain, 3.5);
  EXPECT_EQ(machine.control[0].integral_time, 0.4);
  EXPECT_FALSE(machine.control[1].gain);
  EXPECT_DOUBLE_EQ(*machine.control[2].derivative_time, 0.02);
  // A simulation on that machine runs with them; what is not set stays the paper's.
  const exmo::Program program = exmo::parse_program(
      "machine: " + exact_with("control:\n  boom: {Kreg: 3.5, Tireg: 0.4}\n").string() +
          "\nmethod: ptp2\ntiming: {mode: time_optimal}\npoints: [[1.0, 1.3, 1.0], [1.1, 1.3, "
          "1.0]]\n",
      EXMO_SOURCE_DIR, "p.yaml");
  const exmo::Plan plan = exmo::plan(program);
  const exmo::SimulationResult result =
      exmo::simulate(plan.machine, plan.table, plan.summary.limits, {});
  EXPECT_EQ(result.gains[0].gain, 3.5);
  EXPECT_EQ(result.gains[0].integral_time, 0.4);
  EXPECT_EQ(result.gains[1].gain, exmo::paper_arm_gains.gain);
}

TEST(ControlGains, TheProgramSetsThemOverTheMachines) {
  const exmo::ProgramFile file = exmo::parse_program_file(
      program_text + "control: {arm: {Kreg: 5, Tireg: 0.3, Tdreg: 0.01}}\n", EXMO_SOURCE_DIR,
      "p.yaml");
  ASSERT_TRUE(file.simulation.gains);
  const auto& gains = *file.simulation.gains;
  EXPECT_EQ(gains[1].gain, 5.0);
  EXPECT_EQ(gains[1].integral_time, 0.3);
  EXPECT_EQ(gains[1].derivative_time, 0.01);
  EXPECT_EQ(gains[2].gain, exmo::paper_bucket_gains.gain);
  EXPECT_FALSE(exmo::parse_program_file(program_text, EXMO_SOURCE_DIR, "p.yaml").simulation.gains);
}

TEST(ControlGains, BadGainsNameTheKey) {
  EXPECT_EQ(program_error("control: {boom: {Kreg: -1}}\n"),
            "p.yaml:5: control.boom.Kreg: must be in (0, 1000], got -1");
  EXPECT_EQ(program_error("control: {boom: {Kreg: 5000}}\n"),
            "p.yaml:5: control.boom.Kreg: must be in (0, 1000], got 5000");
  EXPECT_EQ(program_error("control: {arm: {Tireg: -0.2}}\n"),
            "p.yaml:5: control.arm.Tireg: must be >= 0 s (0: none of that action), got -0.2 s");
  EXPECT_EQ(program_error("control: {bucket: {Tdreg: -1 ms}}\n"),
            "p.yaml:5: control.bucket.Tdreg: must be >= 0 s (0: none of that action), got "
            "-0.001 s");
  EXPECT_EQ(program_error("control: {stick: {Kreg: 1}}\n").rfind("p.yaml:5: control.stick: ", 0),
            0u)
      << program_error("control: {stick: {Kreg: 1}}\n");
  EXPECT_EQ(program_error("control: {boom: {Kp: 1}}\n").rfind("p.yaml:5: control.boom.Kp: ", 0), 0u)
      << program_error("control: {boom: {Kp: 1}}\n");
  const std::string in_machine = machine_error("control: {boom: {Kreg: 0}}\n");
  EXPECT_NE(in_machine.find(": control.boom.Kreg: must be in (0, 1000], got 0"), std::string::npos)
      << in_machine;
}

}  // namespace
