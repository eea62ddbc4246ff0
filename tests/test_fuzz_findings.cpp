// Inputs the fuzz targets (fuzz/, docs/reliability.md "Fuzzing") found, each kept in
// fuzz/corpus/TARGET/ and checked here for the message the user gets.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "cli_run.hpp"
#include "exmo/exmo.hpp"

namespace {

std::string program_error(const std::string& text) {
  try {
    exmo::parse_program(text, EXMO_SOURCE_DIR, "p.yaml");
  } catch (const exmo::Error& error) {
    return error.what();
  }
  return "(no error)";
}

// program_yaml found a machine name holding NUL bytes: the preset's file name was cut short at
// the first NUL where the system reads it, so exmo opened the preset folder itself as a machine
// file (and yaml-cpp lost its read buffer, a leak, when the read of a folder failed). A string
// that holds a NUL byte is refused, naming the key.
TEST(FuzzFindings, AStringHoldingANulByteIsRefusedNamingTheKey) {
  const std::string corpus =
      std::string(EXMO_SOURCE_DIR) + "/fuzz/corpus/program_yaml/fuzz-machine-name-nul.json";
  std::ifstream in(corpus, std::ios::binary);
  const std::string found((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  ASSERT_NE(found.find('\0'), std::string::npos) << corpus;
  EXPECT_EQ(program_error(found),
            "p.yaml:1: machine: the string holds a NUL byte (at character 0)");
  EXPECT_EQ(program_error("machine: \"exact\\0.yaml\"\nmethod: ptp1\n"),
            "p.yaml:1: machine: the string holds a NUL byte (at character 5)");
  EXPECT_EQ(program_error("machine: exact\nmethod: teach_in\nrecording: \"a\\0b.csv\"\n"),
            "p.yaml:3: recording: the string holds a NUL byte (at character 1)");

  // The CLI: exit code 2, the same message.
  const auto file = (std::filesystem::path(testing::TempDir()) / "exmo_nul.yaml").string();
  std::ofstream(file) << "machine: \"\\0exact\"\nmethod: ptp1\n";
  const auto run =
      exmo::testing::run_cli("plan " + file + " --out " + testing::TempDir() + "/exmo_nul_out");
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("machine: the string holds a NUL byte (at character 0)"),
            std::string::npos)
      << run.err;
}

}  // namespace
