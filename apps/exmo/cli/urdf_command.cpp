// exmo machine import-urdf.
#include <fmt/format.h>

#include <fstream>
#include <iostream>
#include <memory>

#include "cli/commands.hpp"
#include "errors.hpp"

namespace exmo::cli {
namespace {

//! `exmo machine import-urdf`'s arguments.
struct UrdfImport {
  std::string file, out, max_acceleration;
  UrdfImportOptions options;
};

void run_urdf_import(UrdfImport import) {
  if (!import.max_acceleration.empty()) {
    import.options.max_acceleration =
        parse_triple("--max-acceleration", import.max_acceleration, Dimension::AngularAcceleration);
  }
  const Machine machine = import_urdf(import.file, import.options);
  const std::string text = joint_machine_yaml(machine);
  if (import.out.empty()) {
    std::cout << text;
    return;
  }
  try {
    write_file_atomically(import.out, [&](std::ostream& out) { out << text; });
  } catch (const std::exception& error) {
    throw app::UsageError(fmt::format("--out: {}", error.what()), ErrorContext::at_key("--out"));
  }
  fmt::print("{} -> {}\n", machine.name, import.out);
}

}  // namespace

Command add_urdf_import(CLI::App& machine) {
  auto import = std::make_shared<UrdfImport>();
  auto* command = machine.add_subcommand(
      "import-urdf", "import a URDF excavator as a machine driven in joint angles");
  command->add_option("urdf", import->file, "URDF file")->required();
  command->add_option("--out", import->out, "machine file to write (default: print it)");
  command->add_option("--boom-joint", import->options.boom_joint,
                      "the boom's joint (default: the third movable joint above the tip)");
  command->add_option("--arm-joint", import->options.arm_joint,
                      "the arm's joint (default: the second movable joint above the tip)");
  command->add_option("--bucket-joint", import->options.bucket_joint,
                      "the bucket's joint (default: the first movable joint above the tip)");
  command->add_option("--tip-link", import->options.tip_link,
                      "the link at the teeth tip (default: the leaf link with the most movable "
                      "joints above it)");
  command->add_option("--max-acceleration", import->max_acceleration,
                      "b,a,k joint acceleration limits (rad/s2, or with units), which URDF lacks");
  return {command, [import] { run_urdf_import(*import); }};
}

}  // namespace exmo::cli
