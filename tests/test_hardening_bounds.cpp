// Issue 19's bounded work: every method counts its table and its eq. (7) search before it
// allocates, and refuses past the documented caps with an exmo::Error naming the key (exit code
// 2 in the CLI); out of memory and file-system errors are the input's too (exit code 2).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>
#include <string>
#include <system_error>

#include "cli_run.hpp"
#include "errors.hpp"
#include "exmo/exmo.hpp"

namespace {

//! The PlanError (or ProgramError) `text`'s program throws when read and planned.
exmo::Error plan_error(const std::string& text) {
  try {
    exmo::plan(exmo::parse_program(text, EXMO_SOURCE_DIR, "p.yaml"));
  } catch (const exmo::Error& error) {
    return error;
  }
  ADD_FAILURE() << "no error for\n" << text;
  return exmo::Error(exmo::ErrorKind::Value, "(no error)");
}

std::string ptp2_program(const std::string& timing, const std::string& extra = "") {
  return "machine: exact\nmethod: ptp2\nspace: cylinders\n" + extra +
         "points:\n  - [1.089781, 1.194685, 1.052883]\n  - [1.089811, 1.371385, 1.084743]\n"
         "timing: " +
         timing + "\n";
}

std::string cpc_program(const std::string& extra) {
  return "machine: exact\nmethod: cpc\npath: {type: line, from: [2.7, -1.157], to: [1.5, -1.157]}\n"
         "speed: 0.15\ncutting_angle: 0.3\n" +
         extra;
}

exmo::Program cpc_in_code(double step, double low, double high, const exmo::ToolPath& path) {
  exmo::Program program;
  program.method = exmo::CpcProgram{};
  program.machine = exmo::load_machine("exact");
  program.limits = program.machine.hydraulics;
  exmo::CpcProgram& cpc = program.cpc();
  cpc.path = path;
  cpc.speed = 0.15;
  cpc.cutting_angle = 0.3;
  cpc.cutting_angle_step = step;
  cpc.min_cutting_angle = low;
  cpc.max_cutting_angle = high;
  return program;
}

TEST(PlanningBounds, ATableOverTheCapIsRefusedBeforeItIsSampledNamingTheKey) {
  // 36,000 s at 10 ms would be 3.6 million rows (the 1 GB and 1.5 s before a 422).
  const exmo::Error error = plan_error(ptp2_program("{mode: proportional, total_time: 36000 s}"));
  EXPECT_EQ(error.kind(), exmo::ErrorKind::Limit);
  EXPECT_EQ(error.context().key, "timing.total_time");
  EXPECT_EQ(std::string(error.what()),
            "timing.total_time: the table would have 3600001 rows (36000.0 s at sample_time 0.01 "
            "s), more than the 1000000 a plan may have (10000 s at this sample time); shorten the "
            "motion or split it into several programs");
  ASSERT_TRUE(error.context().value && error.context().limit);
  EXPECT_EQ(*error.context().value, 3600001.0);
  EXPECT_EQ(*error.context().limit, exmo::default_max_table_rows);

  // At the cap it is planned, one row more is refused: 20 s at 10 ms is 2,001 rows.
  exmo::Program fits = exmo::parse_program(ptp2_program("{mode: proportional, total_time: 20 s}"),
                                           EXMO_SOURCE_DIR, "p.yaml");
  fits.max_table_rows = 2001;
  EXPECT_EQ(exmo::plan(fits).table.rows.size(), 2001u);
  fits.max_table_rows = 2000;
  EXPECT_THROW(exmo::plan(fits), exmo::PlanError);
}

TEST(PlanningBounds, AShortSampleTimeIsNamedWhenTheMotionWouldFitAt10Ms) {
  // 200 s at 0.1 ms is 2 million rows; at 10 ms it would be 20,001.
  const exmo::Error error =
      plan_error(ptp2_program("{mode: proportional, total_time: 200 s}", "sample_time: 0.1 ms\n"));
  EXPECT_EQ(error.context().key, "sample_time");
  EXPECT_NE(std::string(error.what()).find("lengthen sample_time"), std::string::npos)
      << error.what();
}

TEST(PlanningBounds, EveryMethodCountsItsTableFirst) {
  // PTP1: its total_time; CPC: its speed along the path; a cycle: its stations.
  std::ifstream fig1(EXMO_SOURCE_DIR "/examples/ptp1-fig1.yaml");
  std::string text((std::istreambuf_iterator<char>(fig1)), std::istreambuf_iterator<char>());
  text.replace(text.find("total_time: 22 s"), 16, "total_time: 20000 s");
  const exmo::Error ptp1 = plan_error(text);
  EXPECT_EQ(ptp1.context().key, "total_time") << ptp1.what();
  EXPECT_EQ(ptp1.kind(), exmo::ErrorKind::Limit) << ptp1.what();

  exmo::Program slow =
      cpc_in_code(0.05, 0.0, 1.2, exmo::ToolPath::line({2.7, -1.157}, {1.5, -1.157}));
  slow.cpc().speed = 1e-5;  // 1.2 m in 33 h
  try {
    exmo::plan(slow);
    ADD_FAILURE() << "a CPC plan of 33 h was made";
  } catch (const exmo::PlanError& error) {
    EXPECT_EQ(error.context().key, "speed") << error.what();
  }
}

TEST(PlanningBounds, EquationSevensSearchIsBoundedNamingTheKey) {
  // The reproducers: a step of 1e-9 rad never ended, [0, 1000] rad took 89 s.
  const exmo::Error fine =
      plan_error(cpc_program("cutting_angle_step: 1e-9\ncutting_angle_range: [0.0, 1.2]\n"));
  EXPECT_EQ(fine.kind(), exmo::ErrorKind::Limit);
  EXPECT_EQ(fine.context().key, "cutting_angle_step");
  EXPECT_NE(std::string(fine.what()).find("p.yaml:"), std::string::npos) << fine.what();
  EXPECT_NE(std::string(fine.what()).find("more than 2000; take a larger step"), std::string::npos)
      << fine.what();

  const exmo::Error wide = plan_error(cpc_program("cutting_angle_range: [0, 1000]\n"));
  EXPECT_EQ(wide.context().key, "cutting_angle_range");
  EXPECT_NE(std::string(wide.what()).find("wider than a full turn"), std::string::npos)
      << wide.what();

  // The library itself, for a program made in code: per point, and over the whole path
  // (1000 candidates at each of 601 points is within the bound; 0.001 rad over 2 rad is not).
  const exmo::ToolPath line = exmo::ToolPath::line({2.7, -1.157}, {1.5, -1.157});
  const exmo::Kinematics kinematics(exmo::load_machine("exact"));
  EXPECT_FALSE(exmo::cutting_angle_search_excess(cpc_in_code(1.2e-3, 0.0, 1.2, line).cpc(), 601));
  const auto excess = exmo::cutting_angle_search_excess(cpc_in_code(1e-3, 0.0, 2.0, line).cpc(), 1);
  ASSERT_TRUE(excess);
  EXPECT_EQ(excess->key, "cutting_angle_step");
  EXPECT_GT(excess->value, exmo::max_cutting_angle_candidates);
  try {
    exmo::plan_cutting_angle(cpc_in_code(1e-3, 0.0, 2.0, line).cpc(), kinematics);
    ADD_FAILURE() << "eq. (7)'s search was not bounded";
  } catch (const exmo::PlanError& error) {
    EXPECT_EQ(error.context().key, "cutting_angle_step");
    EXPECT_EQ(error.kind(), exmo::ErrorKind::Limit);
  }
  // 1.5 km of path is more points than the bound, whatever the step.
  const auto long_path = exmo::cutting_angle_search_excess(
      cpc_in_code(0.05, 0.0, 1.2, exmo::ToolPath::line({1500.0, 0.0}, {0.0, 0.0})).cpc(), 750001);
  ASSERT_TRUE(long_path);
  EXPECT_EQ(long_path->key, "path");
  // 500 candidates at each of 100,000 points: 5e7 solves, more than 2e7.
  const auto solves =
      exmo::cutting_angle_search_excess(cpc_in_code(2.4e-3, 0.0, 1.2, line).cpc(), 1e5);
  ASSERT_TRUE(solves);
  EXPECT_EQ(solves->key, "cutting_angle_step");
  EXPECT_NE(solves->reason.find("solves"), std::string::npos) << solves->reason;
}

TEST(PlanningBounds, TheCliRefusesWithExitCode2AndWritesNothing) {
  const std::filesystem::path directory =
      std::filesystem::path(::testing::TempDir()) / "exmo_bounds_cli";
  std::filesystem::remove_all(directory);
  std::filesystem::create_directories(directory);
  const auto program = directory / "long.yaml";
  std::ofstream(program) << ptp2_program("{mode: proportional, total_time: 20000 s}");
  const auto run = exmo::testing::run_cli(
      fmt::format("plan {} --out {}", program.string(), (directory / "out").string()));
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("timing.total_time: the table would have 2000001 rows"), std::string::npos)
      << run.err;
  EXPECT_FALSE(std::filesystem::exists(directory / "out"));
}

TEST(InputErrors, FileSystemErrorsAreTheInputsWithExitCode2) {
  // A name too long for the file system, and a file that cannot be read as one.
  const auto long_name = exmo::testing::run_cli("machine show " + std::string(300, 'm') + ".yaml");
  EXPECT_EQ(long_name.exit_code, 2) << long_name.err;
  EXPECT_NE(long_name.err.find("File name too long"), std::string::npos) << long_name.err;
  EXPECT_EQ(long_name.err.find("internal error"), std::string::npos) << long_name.err;

  const auto memory = exmo::testing::run_cli("machine show /proc/self/mem");
  EXPECT_EQ(memory.exit_code, 2) << memory.err;
  EXPECT_NE(memory.err.find("/proc/self/mem"), std::string::npos) << memory.err;
  EXPECT_EQ(memory.err.find("internal error"), std::string::npos) << memory.err;
}

TEST(InputErrors, OutOfMemoryAndJsonErrorsAreSortedAsTheInputs) {
  using exmo::app::input_error;
  const auto memory = input_error(std::bad_alloc());
  ASSERT_TRUE(memory);
  EXPECT_EQ(memory->fault, exmo::app::InputFault::Infeasible);  // exit code 2, HTTP 422
  EXPECT_EQ(memory->kind, exmo::ErrorKind::Limit);
  EXPECT_NE(memory->message.find("out of memory"), std::string::npos);

  const std::filesystem::filesystem_error file("status", std::filesystem::path("machines/x.yaml"),
                                               std::make_error_code(std::errc::filename_too_long));
  const auto named = input_error(file);
  ASSERT_TRUE(named);
  EXPECT_EQ(named->message, "machines/x.yaml: File name too long");
  EXPECT_EQ(named->context.file, "machines/x.yaml");

  // 1e999 and a byte that is not UTF-8, as nlohmann's parser throws them: never an empty message.
  for (const std::string text : {"[1e999]", "[\"ex\xff\"]", "{"}) {
    try {
      ADD_FAILURE() << text << " parsed as " << nlohmann::json::parse(text);
    } catch (const std::exception& error) {
      const auto json = input_error(error);
      ASSERT_TRUE(json) << text;
      EXPECT_EQ(json->fault, exmo::app::InputFault::Unreadable);
      EXPECT_GT(json->message.size(), std::string("JSON: ").size()) << text;
    }
  }
  EXPECT_FALSE(input_error(std::logic_error("a bug")));
}

}  // namespace
