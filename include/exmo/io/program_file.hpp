// Program files (docs/formats.md "Program file"): a program read from YAML or JSON, strictly,
// with the file, line and key of every fault, and what the file says about simulating it.
#pragma once

#include <filesystem>
#include <string>

#include "exmo/core/error.hpp"
#include "exmo/methods/program.hpp"
#include "exmo/sim/simulation.hpp"

namespace exmo {

//! A program file: the program to plan and its `faults` and `simulation` sections.
struct ProgramFile {
  Program program;
  SimulationOptions simulation;
};

//! A program that breaks the contract: names the file, the line and the key.
class ProgramError : public Error {
 public:
  explicit ProgramError(const std::string& message, ErrorKind kind = ErrorKind::Value,
                        ErrorContext context = {})
      : Error(kind, message, std::move(context)) {}
};

//! One fault as a YAML or JSON map, `{kind: valve_stuck, drive: bucket, at: 3 s}` (the form of a
//! program's `faults` entries, for the command line). Throws ProgramError naming the key.
Fault parse_fault(const std::string& text);

//! Loads a program file; a `machine` path is relative to the file. Throws ProgramError (and
//! MachineError for its machine).
ProgramFile load_program_file(const std::filesystem::path& file);
//! Loads a program from YAML or JSON text; a `machine` path is relative to `base_directory`.
ProgramFile parse_program_file(const std::string& text, const std::filesystem::path& base_directory,
                               const std::string& origin = "program");

//! A fences file (docs/fences.md): `fences` and `fence_margin`, as a program gives them. Throws
//! ProgramError naming the file, the line and the key.
Fences load_fences(const std::filesystem::path& file);

//! The program of a file, without what it says about simulating it.
Program load_program(const std::filesystem::path& file);
Program parse_program(const std::string& text, const std::filesystem::path& base_directory,
                      const std::string& origin = "program");

}  // namespace exmo
