// The subcommands of `exmo` (README.md "Command line"), one function each that adds its options
// to the app and returns what runs when it was given. Each throws what the library throws, or a
// UsageError naming the argument; main() turns those into one line and exit code 2.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "exmo/exmo.hpp"

namespace exmo::cli {

//! A subcommand: its CLI11 node, what runs when it was given, and the exit code after it ran
//! (0; `simulate` gives 3 for a run that ended in a stop).
struct Command {
  CLI::App* node{nullptr};
  std::function<void()> run;
  std::function<int()> exit_code{[] { return 0; }};
};

Command add_fk(CLI::App& app);
Command add_ik(CLI::App& app);
//! `exmo machine list`, `show` and `import-urdf`.
std::vector<Command> add_machine(CLI::App& app);
//! `exmo machine import-urdf`, under `machine`.
Command add_urdf_import(CLI::App& machine);
Command add_plan(CLI::App& app);
Command add_simulate(CLI::App& app);
Command add_teach(CLI::App& app);
Command add_serve(CLI::App& app);
//! `exmo site profile`.
std::vector<Command> add_site(CLI::App& app);

//! "b,a,k" or "x,y" with optional units on each value; `option` names it in errors.
std::vector<double> parse_list(const std::string& option, const std::string& text,
                               std::size_t count, Dimension dimension);
Vec3 parse_triple(const std::string& option, const std::string& text, Dimension dimension);

//! Writes --out `directory` whole with `fill` (an OutputFolder, committed when `fill` returns);
//! a failure to write is a UsageError naming --out and the system's reason.
void write_out_folder(const std::string& directory, const std::function<void(OutputFolder&)>& fill);

//! --current b,a,k in the program's space, when given.
std::optional<Vec3> current_position(const Program& program, const std::string& text);

}  // namespace exmo::cli
