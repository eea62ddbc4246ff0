// exmo teach: the operator drives the valves (a lever script or a generated dig cycle); the
// recording and a teach-in program that reproduces it are written.
#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>

#include "cli/commands.hpp"
#include "errors.hpp"

namespace exmo::cli {
namespace {

struct TeachArguments {
  std::string machine{"exact"};
  std::string levers_file, start, out_directory, fences_file;
  bool dig_cycle{false};
  int decimate{4};
};

void run_teach(const TeachArguments& a) {
  if (a.levers_file.empty() == !a.dig_cycle) {
    throw app::UsageError("teach: give exactly one of --levers FILE.csv or --dig-cycle");
  }
  const Machine machine = load_machine(a.machine);
  const Kinematics kinematics(machine);
  const PlantParameters plant = recording_plant(machine);
  const Vec3 start =
      a.start.empty() ? mid_stroke(machine) : parse_triple("--start", a.start, Dimension::Length);
  Vec3 joints;
  if (const auto result = kinematics.joints_from_cylinders(start, joints); !result.ok()) {
    throw app::UsageError("--start: " + describe(result), ErrorContext::at_key("--start"));
  }
  const LeverScript script = a.dig_cycle
                                 ? dig_cycle_levers(plant, CylinderLimits::from(machine), start)
                                 : load_lever_script(a.levers_file);
  // With fences, the levers pass through the guard, and the teach-in program keeps the fences.
  std::optional<LeverGuard> guard;
  if (!a.fences_file.empty()) {
    guard.emplace(machine, load_fences(a.fences_file), plant, Program{}.sample_time);
  }
  const Recording recording =
      record_manual(plant, script, start, Program{}.sample_time, 1, guard ? &*guard : nullptr);
  const std::string machine_ref =
      names_a_file(a.machine) ? std::filesystem::absolute(a.machine).string() : a.machine;
  write_out_folder(a.out_directory, [&](OutputFolder& folder) {
    folder.write("recording.csv", [&](std::ostream& out) { write_recording_csv(recording, out); });
    folder.write("teach-in.yaml", [&](std::ostream& out) {
      out << teach_in_program_yaml(
          machine_ref, "recording.csv", a.decimate,
          a.dig_cycle ? "a generated dig cycle" : a.levers_file,
          a.fences_file.empty() ? "" : std::filesystem::absolute(a.fences_file).string());
    });
  });
  fmt::print("recorded {:.2f} s ({} samples) on {} -> {}/recording.csv, {}/teach-in.yaml\n",
             recording.times.back(), recording.times.size(), machine.name, a.out_directory,
             a.out_directory);
}

}  // namespace

Command add_teach(CLI::App& app) {
  auto a = std::make_shared<TeachArguments>();
  auto* teach = app.add_subcommand(
      "teach", "drive the simulated valves by hand and record a teach-in program");
  teach->add_option("--machine", a->machine, "preset name or machine file")->capture_default_str();
  teach->add_option("--levers", a->levers_file,
                    "CSV of lever positions t,boom,arm,bucket in [-1, 1]");
  teach->add_flag("--dig-cycle", a->dig_cycle, "a generated dig cycle instead of a lever script");
  teach->add_option("--start", a->start, "cylinder lengths b,a,k to start from (mid-stroke)");
  teach->add_option("--fences", a->fences_file,
                    "a fences file: the levers are held back before every fence (docs/fences.md)");
  teach->add_option("--decimate", a->decimate, "the teach-in program's decimate")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  teach->add_option("--out", a->out_directory, "directory for recording.csv and teach-in.yaml")
      ->required();
  return {teach, [a] { run_teach(*a); }};
}

}  // namespace exmo::cli
