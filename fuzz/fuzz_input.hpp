// What every fuzz target shares: the input as text, a scratch file for the readers that take a
// path, and the one rule they check. An input may be refused only with an error the apps show
// the user as theirs (exit code 2, a 4xx); anything else (another exception, a signal, a leak,
// NaN through a sanitizer) is a finding.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>

#include "errors.hpp"

namespace exmo::fuzz {

inline std::string text_of(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

//! `text` written to this process's scratch file NAME, for the readers that open a path.
inline std::filesystem::path scratch_file(const std::string& name, const std::string& text) {
  const std::filesystem::path directory =
      std::filesystem::temp_directory_path() / ("exmo-fuzz-" + std::to_string(getpid()));
  std::filesystem::create_directories(directory);
  const std::filesystem::path file = directory / name;
  std::ofstream(file, std::ios::binary | std::ios::trunc) << text;
  return file;
}

//! Runs `call`; an exception the apps would not show as the input's fault aborts, so that the
//! fuzzer records the input.
template <typename Call>
void expect_only_input_errors(Call&& call) {
  try {
    call();
  } catch (const std::exception& error) {
    if (!app::input_error(error)) {
      std::fprintf(stderr, "not an input error: %s\n", error.what());
      std::abort();
    }
  }
}

}  // namespace exmo::fuzz
