// exmo::Error keeps its structure from where it is raised to where it is shown: its kind, the
// key path, the file and line, and the value and limit, beside the one-line message.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <tuple>
#include <utility>

#include "errors.hpp"
#include "exmo/exmo.hpp"

namespace {

const std::string ptp2_program = R"(machine: exact
method: ptp2
points: [[1.00, 1.20, 1.00], [1.20, 1.40, 1.10]]
timing: {mode: time_optimal}
)";

template <class Thrown, class Call>
Thrown thrown_by(Call&& call) {
  try {
    call();
  } catch (const Thrown& error) {
    return error;
  }
  ADD_FAILURE() << "nothing was thrown";
  throw std::logic_error("nothing was thrown");
}

exmo::ProgramError program_error(const std::string& text) {
  return thrown_by<exmo::ProgramError>(
      [&] { exmo::parse_program(text, EXMO_SOURCE_DIR, "test.yaml"); });
}

}  // namespace

TEST(Errors, AnUnknownKeyCarriesItsPathFileAndLine) {
  const auto error = program_error(ptp2_program + "timing_typo: 1\n");
  EXPECT_EQ(error.kind(), exmo::ErrorKind::Key);
  EXPECT_EQ(error.key(), "timing_typo");
  EXPECT_EQ(error.file(), "test.yaml");
  EXPECT_EQ(error.line(), 5);
  EXPECT_EQ(std::string(error.what()).rfind("test.yaml:5: timing_typo: unknown key", 0), 0u)
      << error.what();
}

// A key one typo away from a known one is named as the likely meaning; one far from every known
// key is not guessed at.
TEST(Errors, AnUnknownKeyNearAKnownOneGetsADidYouMean) {
  const std::string typo = program_error(ptp2_program + "sampel_time: 10 ms\n").what();
  EXPECT_EQ(typo.rfind("test.yaml:5: sampel_time: unknown key (did you mean sample_time? expected "
                       "one of: machine, method, points, ",
                       0),
            0u)
      << typo;
  EXPECT_EQ(std::string(program_error(ptp2_program + "colour: red\n").what()).find("did you mean"),
            std::string::npos);
  EXPECT_EQ(exmo::nearest_name("cuting_angle", {"cutting_angle", "cutting_angle_step"}),
            "cutting_angle");
  EXPECT_EQ(exmo::nearest_name("speed", {"sped", "speeds"}), "sped");
  EXPECT_EQ(exmo::nearest_name("x", {"y", "z"}), "y");  // one letter: one edit allowed
  EXPECT_EQ(exmo::nearest_name("depth", {"width", "stations"}), "");
}

TEST(Errors, ANestedKeyIsNamedByItsPath) {
  const auto error = program_error(
      "machine: exact\nmethod: ptp2\npoints: [[1.00, 1.20, 1.00], [1.20, 1.40, 9.0]]\n"
      "timing: {mode: time_optimal}\n");
  EXPECT_EQ(error.key(), "points[1]");
  EXPECT_EQ(error.line(), 3);
  EXPECT_EQ(error.kind(), exmo::ErrorKind::Value);
}

TEST(Errors, AMissingKeyAndMalformedYamlHaveTheirKinds) {
  EXPECT_EQ(program_error("machine: exact\nmethod: ptp2\n").kind(), exmo::ErrorKind::Key);
  const auto syntax = program_error("machine: [exact\n");
  EXPECT_EQ(syntax.kind(), exmo::ErrorKind::Syntax);
  EXPECT_GT(syntax.line(), 0);
}

namespace {

//! The MachineError of the exact preset with its boom's `min_length: 0.905` made `replaced`,
//! written as `folder`/m.yaml.
exmo::MachineError exact_with_boom_min_length(const std::string& replaced,
                                              const std::string& folder) {
  const auto directory = std::filesystem::path(testing::TempDir()) / folder;
  std::filesystem::create_directories(directory);
  const auto preset = std::filesystem::path(EXMO_SOURCE_DIR) / "machines" / "exact.yaml";
  std::ifstream in(preset);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string from = "min_length: 0.905";
  EXPECT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), "min_length: " + replaced);
  std::ofstream(directory / "m.yaml") << text;
  return thrown_by<exmo::MachineError>([&] { exmo::load_machine_file(directory / "m.yaml"); });
}

}  // namespace

TEST(Errors, AMachineFileErrorNamesItsKeyAndLine) {
  const auto error = exact_with_boom_min_length("-0.905", "error-machine");
  EXPECT_EQ(error.key(), "cylinders.boom.min_length");
  EXPECT_GT(error.line(), 0);
  EXPECT_EQ(error.file(),
            (std::filesystem::path(testing::TempDir()) / "error-machine" / "m.yaml").string());
}

TEST(Errors, AValidationBreakKeepsItsValueAndLimitThroughThePlanner) {
  exmo::Program program = exmo::parse_program(ptp2_program, EXMO_SOURCE_DIR, "test.yaml");
  const exmo::Plan planned = exmo::plan(program);
  // The same path at a tenth of the planned duration breaks the speed limit, and the
  // proportional law says so before it samples.
  program.ptp2().timing.mode = exmo::TimingMode::Proportional;
  program.ptp2().timing.total_time = planned.summary.duration / 10.0;
  const auto too_short = thrown_by<exmo::PlanError>([&] { exmo::plan(program); });
  EXPECT_EQ(too_short.kind(), exmo::ErrorKind::Limit);
  EXPECT_EQ(too_short.key(), "timing.total_time");
  ASSERT_TRUE(too_short.context().value && too_short.context().limit);
  EXPECT_GT(*too_short.context().limit, *too_short.context().value);

  // A table the validator refuses, wrapped by a method: the validator's value and limit stay.
  exmo::SetPointTable table = planned.table;
  table.rows[table.rows.size() / 2].cylinder_rates[1] = 2.0;
  const auto broken = thrown_by<exmo::ValidationError>(
      [&] { exmo::validate(table, program.machine, exmo::limits_of(program)); });
  const exmo::PlanError wrapped("the ptp2 plan breaks a limit", broken);
  EXPECT_EQ(wrapped.kind(), exmo::ErrorKind::Limit);
  EXPECT_EQ(wrapped.context().value, broken.value);
  EXPECT_EQ(wrapped.context().limit, broken.limit);
}

TEST(Errors, TheAppsSortErrorsByKind) {
  const auto unreadable = exmo::app::input_error(program_error(ptp2_program + "bogus: 1\n"));
  ASSERT_TRUE(unreadable);
  EXPECT_EQ(unreadable->fault, exmo::app::InputFault::Unreadable);
  EXPECT_EQ(unreadable->context.key, "bogus");

  const exmo::PlanError infeasible("too fast", exmo::ErrorKind::Limit);
  EXPECT_EQ(exmo::app::input_error(infeasible)->fault, exmo::app::InputFault::Infeasible);
  EXPECT_FALSE(exmo::app::input_error(std::runtime_error("a defect of exmo")));
  for (const auto kind : {exmo::ErrorKind::Syntax, exmo::ErrorKind::Key, exmo::ErrorKind::Value,
                          exmo::ErrorKind::Unsupported}) {
    EXPECT_FALSE(exmo::is_infeasible(kind)) << exmo::name(kind);
  }
  EXPECT_TRUE(exmo::is_infeasible(exmo::ErrorKind::Unreachable));
  EXPECT_EQ(exmo::name(exmo::ErrorKind::Limit), "limit");
}

namespace {

const std::string proportional_program = R"(machine: exact
method: ptp2
space: cylinders
points:
  - [1.089781, 1.194685, 1.052883]
  - [1.089811, 1.371385, 1.084743]
)";

}  // namespace

TEST(Errors, ANumberOutOfEveryRangeIsRefusedNamingTheKeyAndTheBound) {
  // Issue 27: these reached the time law and came out as "time law grid point 0: sdot² = inf".
  const std::string past =
      ": '1e308' is outside the range of a time: its size must be at most "
      "1e+06 s";
  const std::string near_zero =
      ": '1e-300' is outside the range of a time: a size below 1e-06 s "
      "must be 0";
  for (const char* mode : {"proportional", "trapezoid"}) {
    for (const auto& [value, message] :
         {std::pair{"1e308", past}, std::pair{"1e-300", near_zero}}) {
      const auto error =
          program_error(proportional_program +
                        fmt::format("timing: {{mode: {}, total_time: {}}}\n", mode, value));
      EXPECT_EQ(error.what(), "test.yaml:7: timing.total_time" + message) << mode;
      EXPECT_EQ(error.key(), "timing.total_time");
      EXPECT_EQ(error.line(), 7);
      EXPECT_EQ(error.kind(), exmo::ErrorKind::Value);
    }
  }
  // PTP1's own total_time, and the keys of the other sections: the same check for each.
  std::ifstream in(std::string(EXMO_SOURCE_DIR) + "/examples/ptp1-fig1.yaml");
  std::string ptp1((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string from = "total_time: 22 s";
  ASSERT_NE(ptp1.find(from), std::string::npos);
  const auto at = ptp1.find(from);
  const auto ptp1_error = program_error(ptp1.replace(at, from.size(), "total_time: 1e308"));
  EXPECT_EQ(ptp1_error.key(), "total_time");
  EXPECT_NE(std::string(ptp1_error.what()).find(": total_time" + past), std::string::npos)
      << ptp1_error.what();
  const std::string timed = proportional_program + "timing: {mode: proportional, total_time: 6}\n";
  for (const auto& [extra, key, bound] :
       {std::tuple{"simulation: {load: {cutting_resistance: 1e300}}\n",
                   "simulation.load.cutting_resistance", "its size must be at most 1e+09 N/m"},
        std::tuple{"faults: [{kind: estop, at: 1e-300}]\n", "faults[0].at",
                   "a size below 1e-06 s must be 0"},
        std::tuple{"control: {arm: {Tireg: 1e-300}}\n", "control.arm.Tireg",
                   "a size below 1e-06 s must be 0"},
        std::tuple{"simulation: {seed: 1e300}\n", "simulation.seed",
                   "its size must be at most 1e+09"},
        std::tuple{"limits: {max_speed: {arm: 1e-300}}\n", "limits.max_speed.arm",
                   "a size below 1e-09 m/s must be 0"}}) {
    const auto error = program_error(timed + extra);
    EXPECT_EQ(error.key(), key) << extra;
    EXPECT_EQ(error.line(), 8) << extra;
    const std::string what = error.what();
    EXPECT_EQ(what.rfind(fmt::format("test.yaml:8: {}: '", key), 0), 0u) << what;
    EXPECT_NE(what.find(bound), std::string::npos) << what;
  }
}

TEST(Errors, AMachineFileNumberOutOfRangeNamesItsKey) {
  const auto error = exact_with_boom_min_length("1e300", "error-machine-range");
  EXPECT_EQ(error.key(), "cylinders.boom.min_length");
  EXPECT_NE(std::string(error.what())
                .find("cylinders.boom.min_length: '1e300' is outside the range of a length: its "
                      "size must be at most 10000 m"),
            std::string::npos)
      << error.what();
}

TEST(Errors, ControlCharactersInAnEchoedKeyOrValueAreEscaped) {
  // A key holding a newline and an escape sequence: echoed on one line, as escapes.
  const auto key = program_error(ptp2_program + "\"bad\\nkey\\e[31m\\t\": 1\n");
  const std::string what = key.what();
  EXPECT_EQ(what.rfind("test.yaml:5: bad\\nkey\\x1b[31m\\t: unknown key (expected one of: ", 0), 0u)
      << what;
  EXPECT_EQ(what.find_first_of("\n\r\t\x1b"), std::string::npos) << what;
  EXPECT_EQ(key.key(), "bad\nkey\x1b[31m\t");  // the context keeps the key as it is
  // A value echoed in the message likewise.
  const auto value = program_error("machine: exact\nmethod: \"ptp\\r\\n2\"\n");
  EXPECT_EQ(std::string(value.what()),
            "test.yaml:2: method: unknown method 'ptp\\r\\n2' (expected one of: ptp1, ptp2, "
            "teach_in, cpc, cycle, grade)");
}
