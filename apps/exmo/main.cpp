// exmo's command line: thin, calling only the public API (README.md "Command line"). Each
// subcommand is in apps/exmo/cli/; here they are put together and their errors turned into one
// line on stderr and the exit code.
#include <CLI/CLI.hpp>
#include <iostream>
#include <vector>

#include "cli/commands.hpp"
#include "errors.hpp"

namespace {

int run(int argc, char** argv) {
  CLI::App app{"exmo: programs the work motions of a hydraulic excavator's fixture"};
  app.require_subcommand(1);
  std::vector<exmo::cli::Command> commands{exmo::cli::add_fk(app), exmo::cli::add_ik(app)};
  for (auto& command : exmo::cli::add_machine(app)) commands.push_back(std::move(command));
  commands.push_back(exmo::cli::add_plan(app));
  commands.push_back(exmo::cli::add_simulate(app));
  commands.push_back(exmo::cli::add_teach(app));
  commands.push_back(exmo::cli::add_serve(app));
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    if (error.get_exit_code() == 0) return app.exit(error);
    std::cerr << "exmo: " << error.what() << "\n";
    return 2;
  }
  for (const auto& command : commands) {
    if (command.node->parsed()) command.run();
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& error) {
    if (const auto input = exmo::app::input_error(error)) {
      std::cerr << "exmo: " << input->message << "\n";
      return 2;
    }
    std::cerr << "exmo: internal error: " << error.what() << "\n";
    return 1;
  } catch (...) {
    std::cerr << "exmo: internal error: an exception that is not a std::exception\n";
    return 1;
  }
}
