// Runs the built exmo CLI from a test, as a user would from a shell.
#pragma once

#include <string>

namespace exmo::testing {

struct CliRun {
  int exit_code{-1};
  std::string out;  //!< stdout
  std::string err;  //!< stderr
};

//! `exmo ARGUMENTS`, with stdout and stderr captured (stderr through a file per test, since
//! ctest runs tests in parallel).
CliRun run_cli(const std::string& arguments);

}  // namespace exmo::testing
