// exmo's command line: thin, calling only the public API (README.md "Command line"). Each
// subcommand is in apps/exmo/cli/; here they are put together and their errors turned into one
// line on stderr and the exit code.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <iostream>
#include <string>
#include <system_error>
#include <vector>

#include "cli/commands.hpp"
#include "errors.hpp"

namespace {

int run(int argc, char** argv) {
  CLI::App app{"exmo: programs the work motions of a hydraulic excavator's fixture"};
  app.require_subcommand(0, 1);
  app.set_version_flag("--version", "exmo " EXMO_VERSION);
  std::vector<exmo::cli::Command> commands{exmo::cli::add_fk(app), exmo::cli::add_ik(app)};
  for (auto& command : exmo::cli::add_machine(app)) commands.push_back(std::move(command));
  commands.push_back(exmo::cli::add_plan(app));
  commands.push_back(exmo::cli::add_simulate(app));
  commands.push_back(exmo::cli::add_teach(app));
  commands.push_back(exmo::cli::add_serve(app));
  for (auto& command : exmo::cli::add_site(app)) commands.push_back(std::move(command));
  auto* help = app.add_subcommand("help", "list the subcommands, or describe one (exmo help plan)");
  std::string topic;
  help->add_option("subcommand", topic, "the subcommand to describe");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    if (error.get_exit_code() == 0) return app.exit(error);
    std::cerr << "exmo: " << error.what() << "\n";
    return 2;
  }
  // A bare `exmo` and `exmo help` list the subcommands, one line each.
  if (app.get_subcommands().empty() || help->parsed()) {
    // The formatter itself: App::help() would describe the `help` subcommand that was parsed.
    const auto& formatter = *app.get_formatter();
    if (topic.empty()) {
      std::cout << formatter.make_help(&app, "exmo", CLI::AppFormatMode::Normal);
      return 0;
    }
    const auto all = app.get_subcommands([](const CLI::App*) { return true; });
    const auto named = std::find_if(all.begin(), all.end(), [&](const CLI::App* command) {
      return command->get_name() == topic && command != help;
    });
    if (named == all.end()) {
      std::cerr << "exmo: help " << topic << ": no such subcommand (exmo help lists them)\n";
      return 2;
    }
    std::cout << formatter.make_help(*named, "exmo " + topic, CLI::AppFormatMode::Normal);
    return 0;
  }
  for (const auto& command : commands) {
    if (command.node->parsed()) {
      command.run();
      return command.exit_code();
    }
  }
  return 0;
}

//! Flushes standard output and checks every write to it since the start (std::cout shares
//! stdout's buffer, fmt::print writes into it): a full disk, a file-size limit or a closed stream
//! is exit code 2 with the system's reason, `fallback` when the flush itself did not fail.
//! Returns whether all of it was written.
bool standard_output_written(const std::string& fallback = "a write failed") {
  errno = 0;
  std::cout.flush();  // which flushes stdout, as std::cout shares its buffer
  const bool flushed = std::fflush(stdout) == 0;
  const int flush_error = errno;
  if (flushed && !std::ferror(stdout) && std::cout.good()) return true;
  std::cerr << "exmo: cannot write standard output: "
            << (flush_error != 0 ? std::strerror(flush_error) : fallback) << "\n";
  return false;
}

}  // namespace

int main(int argc, char** argv) {
  // A file past the file-size limit (ulimit -f) is a write error that names the file (exit
  // code 2), not a death by SIGXFSZ.
  std::signal(SIGXFSZ, SIG_IGN);
  try {
    const int code = run(argc, argv);
    return standard_output_written() ? code : 2;
  } catch (const std::exception& error) {
    const auto input = exmo::app::input_error(error);
    const auto* system = input ? nullptr : dynamic_cast<const std::system_error*>(&error);
    const bool written =
        standard_output_written(system ? system->code().message() : "a write failed");
    if (input) {
      std::cerr << "exmo: " << input->message << "\n";
      return 2;
    }
    // fmt::print throws when stdout's buffer cannot be written out: that failure, told above.
    if (!written && system) return 2;
    std::cerr << "exmo: internal error: " << error.what() << "\n";
    return 1;
  } catch (...) {
    std::cerr << "exmo: internal error: an exception that is not a std::exception\n";
    return 1;
  }
}
