// exmo::Error keeps its structure from where it is raised to where it is shown: its kind, the
// key path, the file and line, and the value and limit, beside the one-line message.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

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

TEST(Errors, AMachineFileErrorNamesItsKeyAndLine) {
  const auto directory = std::filesystem::path(testing::TempDir()) / "error-machine";
  std::filesystem::create_directories(directory);
  const auto preset = std::filesystem::path(EXMO_SOURCE_DIR) / "machines" / "exact.yaml";
  std::ifstream in(preset);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string from = "min_length: 0.905";
  ASSERT_NE(text.find(from), std::string::npos);
  text.replace(text.find(from), from.size(), "min_length: -0.905");
  std::ofstream(directory / "m.yaml") << text;
  const auto error =
      thrown_by<exmo::MachineError>([&] { exmo::load_machine_file(directory / "m.yaml"); });
  EXPECT_EQ(error.key(), "cylinders.boom.min_length");
  EXPECT_GT(error.line(), 0);
  EXPECT_EQ(error.file(), (directory / "m.yaml").string());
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
