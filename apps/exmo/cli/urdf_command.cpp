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
struct ImportArguments {
  std::string file, out, max_acceleration, joint_limits;
  UrdfImportOptions options;
};

void run_urdf_import(ImportArguments import) {
  if (!import.max_acceleration.empty()) {
    import.options.max_acceleration =
        parse_triple("--max-acceleration", import.max_acceleration, Dimension::AngularAcceleration);
  }
  import.options.joint_limits = import.joint_limits;
  const UrdfImport imported = import_urdf_report(import.file, import.options);
  const Machine& machine = imported.machine;
  const std::string text = joint_machine_yaml(machine);
  if (import.out.empty()) {
    // As comments, so that what is printed stays a machine file.
    for (const auto& note : imported.notes) std::cout << "# " << note << "\n";
    std::cout << text;
    return;
  }
  try {
    write_file_atomically(import.out, [&](std::ostream& out) { out << text; });
  } catch (const std::exception& error) {
    throw app::UsageError(fmt::format("--out: {}", error.what()), ErrorContext::at_key("--out"));
  }
  fmt::print("{} -> {}\n", machine.name, import.out);
  for (const auto& note : imported.notes) fmt::print("  {}\n", note);
}

}  // namespace

Command add_urdf_import(CLI::App& machine) {
  auto import = std::make_shared<ImportArguments>();
  auto* command = machine.add_subcommand(
      "import-urdf", "import a URDF excavator as a machine driven in joint angles");
  command->add_option("urdf", import->file, "URDF file")->required();
  command->add_option("--out", import->out, "machine file to write (default: print it)");
  command->add_option("--boom-joint", import->options.boom_joint,
                      "the boom's joint (default: the highest of the three movable joints above "
                      "the tip that turn about one axis; the chain's other movable joints are "
                      "held at 0)");
  command->add_option("--arm-joint", import->options.arm_joint,
                      "the arm's joint (default: the middle one of those three)");
  command->add_option("--bucket-joint", import->options.bucket_joint,
                      "the bucket's joint (default: the lowest of those three)");
  command->add_option("--tip-link", import->options.tip_link,
                      "the link at the teeth tip (default: the leaf link with the most movable "
                      "joints above it)");
  command->add_option("--joint-limits", import->joint_limits,
                      "MoveIt's joint_limits.yaml: its velocity, acceleration and position "
                      "limits replace the URDF's where it switches them on");
  command->add_option("--max-acceleration", import->max_acceleration,
                      "b,a,k joint acceleration limits (rad/s2, or with units), over those of "
                      "--joint-limits; a joint with neither has none, which the import reports, "
                      "and every program on the machine must then give limits.max_acceleration");
  return {command, [import] { run_urdf_import(*import); }};
}

}  // namespace exmo::cli
