#include "cli_run.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace exmo::testing {

CliRun run_cli(const std::string& arguments) {
  const auto* test = ::testing::UnitTest::GetInstance()->current_test_info();
  const std::string err_file =
      ::testing::TempDir() + "exmo_cli_" + test->test_suite_name() + "_" + test->name() + ".txt";
  const std::string command = std::string(EXMO_CLI_PATH) + " " + arguments + " 2>" + err_file;
  CliRun run;
  FILE* pipe = popen(command.c_str(), "r");
  std::array<char, 4096> buffer{};
  while (std::fgets(buffer.data(), buffer.size(), pipe)) run.out += buffer.data();
  const int status = pclose(pipe);
  run.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  std::ifstream err(err_file);
  std::stringstream text;
  text << err.rdbuf();
  run.err = text.str();
  return run;
}

}  // namespace exmo::testing
