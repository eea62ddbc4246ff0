// exmo's command line: thin, calling only the public API (README.md "Command line").
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "errors.hpp"
#include "exmo/exmo.hpp"
#include "queries.hpp"
#include "server.hpp"

namespace {

using exmo::Dimension;
using exmo::Vec3;
using exmo::app::UsageError;
using nlohmann::json;

std::vector<std::string> split(const std::string& text) {
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    parts.push_back(text.substr(start, comma - start));
    if (comma == std::string::npos) return parts;
    start = comma + 1;
  }
}

//! "b,a,k" or "x,y" with optional units on each value.
std::vector<double> parse_list(const std::string& option, const std::string& text,
                               std::size_t count, Dimension dimension) {
  const auto parts = split(text);
  if (parts.size() != count) {
    throw UsageError(fmt::format("{}: expected {} comma-separated values, got {} in '{}'", option,
                                 count, parts.size(), text));
  }
  std::vector<double> values;
  for (const auto& part : parts) {
    try {
      values.push_back(exmo::parse_quantity(part, dimension));
    } catch (const std::invalid_argument& error) {
      throw UsageError(fmt::format("{}: {}", option, error.what()));
    }
  }
  return values;
}

void print_pose(const json& pose, bool as_json) {
  if (as_json) {
    std::cout << pose.dump(2) << "\n";
    return;
  }
  if (pose.contains("cylinders")) {
    const auto& c = pose["cylinders"];
    fmt::print("cylinders    boom {:.6f} m   arm {:.6f} m   bucket {:.6f} m\n", c[0].get<double>(),
               c[1].get<double>(), c[2].get<double>());
  }
  const auto& j = pose["joints"];
  fmt::print("joints       boom {:.9f} rad   arm {:.9f} rad   bucket {:.9f} rad\n",
             j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
  fmt::print("tip          x {:.9f} m   y {:.9f} m\n", pose["tip"][0].get<double>(),
             pose["tip"][1].get<double>());
  fmt::print("bucket angle {:.9f} rad\n", pose["bucket_angle"].get<double>());
}

void print_machine(const json& m) {
  fmt::print("{}\n", m["name"].get<std::string>());
  if (!m["source"].get<std::string>().empty())
    fmt::print("  source: {}\n", m["source"].get<std::string>());
  fmt::print("  file:   {}\n", m["file"].get<std::string>());
  fmt::print("  lengths: boom {:.3f} m, arm {:.3f} m, bucket {:.3f} m; ground at y = {:.3f} m\n",
             m["lengths"]["boom"].get<double>(), m["lengths"]["arm"].get<double>(),
             m["lengths"]["bucket"].get<double>(), m["ground_y"].get<double>());
  if (m["coordinates"] == "joints") {
    fmt::print("  driven in joint angles (no cylinders, no pump limit)\n");
    fmt::print("  {:<7} {:>24} {:>18}  {}\n", "joint", "angle [rad]", "max speed [rad/s]",
               "URDF joint: theta = sign q + offset");
    for (const char* drive : {"boom", "arm", "bucket"}) {
      const auto& j = m["joints"][drive];
      fmt::print("  {:<7} {:>10.4f} .. {:<10.4f} {:>18.4f}  {}\n", drive, j["min"].get<double>(),
                 j["max"].get<double>(), j["max_speed"].get<double>(),
                 j.contains("urdf_joint")
                     ? fmt::format("{}: {:+.0f} q {:+.6f}", j["urdf_joint"].get<std::string>(),
                                   j["urdf_sign"].get<double>(), j["urdf_offset"].get<double>())
                     : std::string("-"));
    }
  }
  if (m.contains("cylinders")) {
    fmt::print("  {:<7} {:>20} {:>24}\n", "drive", "cylinder [m]", "joint angle [rad]");
    for (const char* drive : {"boom", "arm", "bucket"}) {
      const auto& c = m["cylinders"][drive];
      const auto& j = m["joints"][drive];
      fmt::print("  {:<7} {:>9.3f} .. {:<8.3f} {:>10.4f} .. {:.4f}\n", drive,
                 c["min_length"].get<double>(), c["max_length"].get<double>(),
                 j["min"].get<double>(), j["max"].get<double>());
    }
  }
  const auto& r = m["reach"];
  fmt::print(
      "  reach: {:.3f} m from the boom foot; tip x up to {:.3f} m, y from {:.3f} to {:.3f} m "
      "({:.3f} m below ground)\n",
      r["max_reach"].get<double>(), r["max_x"].get<double>(), r["min_y"].get<double>(),
      r["max_y"].get<double>(), r["max_depth_below_ground"].get<double>());
  fmt::print("  bucket angle: {:.4f} .. {:.4f} rad\n", m["bucket_angle"]["min"].get<double>(),
             m["bucket_angle"]["max"].get<double>());
  if (m.contains("hydraulics")) {
    const auto& h = m["hydraulics"];
    fmt::print("  pump flow {:.1f} l/min; max speed {} m/s; max acceleration {} m/s2\n",
               h["pump_flow"].get<double>() * 60e3, h["max_speed"].dump(),
               h["max_acceleration"].dump());
  }
}

//! `exmo machine import-urdf`'s arguments.
struct UrdfImport {
  std::string file, out, max_acceleration;
  exmo::UrdfImportOptions options;
};

void add_urdf_import_options(CLI::App& command, UrdfImport& import) {
  command.add_option("urdf", import.file, "URDF file")->required();
  command.add_option("--out", import.out, "machine file to write (default: print it)");
  command.add_option("--boom-joint", import.options.boom_joint,
                     "the boom's joint (default: the third movable joint above the tip)");
  command.add_option("--arm-joint", import.options.arm_joint,
                     "the arm's joint (default: the second movable joint above the tip)");
  command.add_option("--bucket-joint", import.options.bucket_joint,
                     "the bucket's joint (default: the first movable joint above the tip)");
  command.add_option("--tip-link", import.options.tip_link,
                     "the link at the teeth tip (default: the leaf link with the most movable "
                     "joints above it)");
  command.add_option("--max-acceleration", import.max_acceleration,
                     "b,a,k joint acceleration limits (rad/s2, or with units), which URDF lacks");
}

void run_urdf_import(UrdfImport& import) {
  if (!import.max_acceleration.empty()) {
    const auto values = parse_list("--max-acceleration", import.max_acceleration, 3,
                                   Dimension::AngularAcceleration);
    import.options.max_acceleration = Vec3(values[0], values[1], values[2]);
  }
  exmo::Machine machine;
  try {
    machine = exmo::import_urdf(import.file, import.options);
  } catch (const exmo::UrdfError& error) {
    throw UsageError(error.what());
  }
  const std::string text = exmo::joint_machine_yaml(machine);
  if (import.out.empty()) {
    std::cout << text;
    return;
  }
  std::ofstream out(import.out);
  out << text;
  if (!out) throw UsageError(fmt::format("--out {}: cannot write the machine file", import.out));
  fmt::print("{} -> {}\n", machine.name, import.out);
}

//! --current b,a,k in the program's PTP2 space, when given.
std::optional<Vec3> current_position(const exmo::Program& program, const std::string& text) {
  if (text.empty()) return std::nullopt;
  const auto values =
      parse_list("--current", text, 3,
                 program.space() == exmo::Space::Cylinders ? Dimension::Length : Dimension::Angle);
  return Vec3(values[0], values[1], values[2]);
}

std::string per_drive_mm(const Vec3& values) {
  return fmt::format("boom {:.2f}, arm {:.2f}, bucket {:.2f} mm", values[0] * 1e3, values[1] * 1e3,
                     values[2] * 1e3);
}

//! exmo simulate: plan, then the closed loop; writes the plan's files, tracking and metrics.
void run_simulate(const std::string& program_file, const std::string& out_directory,
                  const std::string& current_text, const std::vector<std::string>& fault_texts,
                  bool feedforward, bool as_json) {
  exmo::ProgramFile file = exmo::load_program_file(program_file);
  const exmo::Program& program = file.program;
  for (const auto& text : fault_texts) file.simulation.faults.push_back(exmo::parse_fault(text));
  if (feedforward) file.simulation.velocity_feedforward = true;
  const exmo::Plan plan = exmo::plan(program, current_position(program, current_text));
  exmo::SimulationResult result;
  try {
    result = exmo::simulate_program(program, plan, file.simulation);
  } catch (const exmo::MachineError&) {
    throw;  // it names the machine and what it lacks
  } catch (const std::invalid_argument& error) {
    throw UsageError(fmt::format("{}: {}", program_file, error.what()),
                     exmo::ErrorContext::in_file(program_file));
  }
  try {
    exmo::write_simulation(plan, result, out_directory);
  } catch (const std::exception& error) {
    throw UsageError(fmt::format("--out {}: {}", out_directory, error.what()));
  }
  if (as_json) {
    std::cout << exmo::metrics_json(result).dump(2) << "\n";
    return;
  }
  const auto& m = result.metrics;
  fmt::print("{} on {}: {:.2f} s closed loop, set points {} every {:.0f} ms\n", plan.summary.method,
             plan.summary.machine, result.samples.back().t,
             exmo::runs_online(program) ? "from the online stepper" : "from the table",
             result.sample_time * 1e3);
  fmt::print("  tracking error rms {}; max {}\n", per_drive_mm(m.rms_error),
             per_drive_mm(m.max_error));
  fmt::print(
      "  tool off the planned path by {:.2f} mm at most; peak pump flow {:.1f} of {:.1f} "
      "l/min; flow sharing in {} periods\n",
      m.path_deviation_max * 1e3, m.peak_pump_flow * 60e3, result.plant.pump_flow * 60e3,
      m.flow_sharing_periods);
  for (const auto& event : result.events) {
    fmt::print("  {:8.3f} s  {}: {}\n", event.time, event.kind, event.detail);
  }
  if (!m.stop_time && !m.settling_time) {
    fmt::print("  not settled within {:.1f} mm: final error {}\n", 1.0,
               per_drive_mm(m.final_error));
  }
  fmt::print("  -> {0}/tracking.csv, {0}/metrics.json, {0}/report.html\n", out_directory);
}

//! exmo teach: the operator drives the valves (a lever script or a generated dig cycle); the
//! recording and a teach-in program that reproduces it are written.
void run_teach(const std::string& machine_name, const std::string& levers_file, bool dig_cycle,
               const std::string& start_text, int decimate, const std::string& out_directory) {
  if (levers_file.empty() == !dig_cycle) {
    throw UsageError("teach: give exactly one of --levers FILE.csv or --dig-cycle");
  }
  const exmo::Machine machine = exmo::load_machine(machine_name);
  const exmo::Kinematics kinematics(machine);
  const exmo::PlantParameters plant = exmo::plant_parameters(machine);
  Vec3 start = (machine.min_lengths() + machine.max_lengths()) / 2.0;
  if (!start_text.empty()) {
    const auto values = parse_list("--start", start_text, 3, Dimension::Length);
    start = Vec3(values[0], values[1], values[2]);
  }
  Vec3 joints;
  if (const auto result = kinematics.joints_from_cylinders(start, joints); !result.ok()) {
    throw UsageError("--start: " + exmo::describe(result));
  }
  exmo::LeverScript script;
  try {
    script = dig_cycle ? exmo::dig_cycle_levers(plant, exmo::CylinderLimits::from(machine), start)
                       : exmo::load_lever_script(levers_file);
  } catch (const std::invalid_argument& error) {
    throw UsageError(error.what());
  }
  const exmo::Recording recording = exmo::record_manual(plant, script, start, 0.01);
  const std::filesystem::path out(out_directory);
  std::filesystem::create_directories(out);
  std::ofstream csv(out / "recording.csv", std::ios::binary);
  exmo::write_recording_csv(recording, csv);
  std::ofstream yaml(out / "teach-in.yaml", std::ios::binary);
  const std::string machine_ref = exmo::names_a_file(machine_name)
                                      ? std::filesystem::absolute(machine_name).string()
                                      : machine_name;
  yaml << fmt::format(
      "# Recorded by `exmo teach` from {}: the operator drove the valves, the sensors were\n"
      "# sampled every 10 ms. Reproduce it with `exmo simulate teach-in.yaml --out DIR`.\n"
      "machine: {}\nmethod: teach_in\nrecording: recording.csv\ndecimate: {}\nclose_cycle: true\n",
      dig_cycle ? "a generated dig cycle" : levers_file, machine_ref, decimate);
  if (!csv || !yaml) throw UsageError(fmt::format("--out {}: cannot write", out_directory));
  fmt::print("recorded {:.2f} s ({} samples) on {} -> {}/recording.csv, {}/teach-in.yaml\n",
             recording.times.back(), recording.times.size(), machine.name, out_directory,
             out_directory);
}

int run(int argc, char** argv) {
  CLI::App app{"exmo: programs the work motions of a hydraulic excavator's fixture"};
  app.require_subcommand(1);
  bool as_json = false;
  std::string machine_name = "exact";

  auto* fk = app.add_subcommand(
      "fk", "forward kinematics: cylinder lengths or joint angles to the tool pose");
  std::string cylinders_text, joints_text;
  fk->add_option("--machine", machine_name, "preset name or machine file")->capture_default_str();
  auto* cylinders_option =
      fk->add_option("--cylinders", cylinders_text, "b,a,k cylinder lengths (m, or with units)");
  auto* joints_option =
      fk->add_option("--joints", joints_text, "b,a,k joint angles (rad, or with units)");
  cylinders_option->excludes(joints_option);
  fk->add_flag("--json", as_json, "print JSON");

  auto* ik = app.add_subcommand(
      "ik", "inverse kinematics: tool pose to joint angles and cylinder lengths");
  std::string tip_text, bucket_angle_text;
  ik->add_option("--machine", machine_name, "preset name or machine file")->capture_default_str();
  ik->add_option("--tip", tip_text, "x,y of the teeth tip (m, or with units)")->required();
  ik->add_option("--bucket-angle", bucket_angle_text, "bucket angle phi (rad, or with units)")
      ->required();
  ik->add_flag("--json", as_json, "print JSON");

  auto* machine = app.add_subcommand("machine", "list or show the machines");
  machine->require_subcommand(1);
  auto* list = machine->add_subcommand("list", "list the bundled presets");
  list->add_flag("--json", as_json, "print JSON");
  auto* show = machine->add_subcommand("show", "geometry, ranges, reach and bucket-angle range");
  show->add_option("machine", machine_name, "preset name or machine file")->required();
  show->add_flag("--json", as_json, "print JSON");

  auto* plan = app.add_subcommand("plan", "plan a program into a validated set-point table");
  std::string program_file, out_directory, current_text;
  plan->add_option("program", program_file, "program YAML file")->required();
  plan->add_option("--out", out_directory, "directory for setpoints.csv and summary.json")
      ->required();
  plan->add_option("--current", current_text,
                   "the fixture's present position b,a,k, for start: current");
  plan->add_flag("--json", as_json, "print the summary as JSON");
  std::string trajectory_format;
  plan->add_option("--format", trajectory_format,
                   "also write the trajectory for ROS: ros (trajectory.yaml, a "
                   "trajectory_msgs/JointTrajectory) or json (trajectory.json)")
      ->check(CLI::IsMember({"ros", "json"}));

  UrdfImport urdf_import;
  auto* import_urdf = machine->add_subcommand(
      "import-urdf", "import a URDF excavator as a machine driven in joint angles");
  add_urdf_import_options(*import_urdf, urdf_import);

  auto* simulate = app.add_subcommand(
      "simulate", "plan a program, then run it through the simulated drives under PI control");
  std::vector<std::string> fault_texts;
  simulate->add_option("program", program_file, "program YAML file")->required();
  simulate->add_option("--out", out_directory, "directory for tracking.csv and metrics.json")
      ->required();
  simulate->add_option("--current", current_text,
                       "the fixture's present position b,a,k, for start: current");
  simulate->add_option("--fault", fault_texts,
                       "inject a fault, e.g. \"{kind: valve_stuck, drive: bucket, at: 3 s}\"");
  bool feedforward = false;
  simulate->add_flag(
      "--feedforward", feedforward,
      "the controllers add the set points' speed to the PI (the paper's is PI alone)");
  simulate->add_flag("--json", as_json, "print metrics.json");

  auto* teach = app.add_subcommand(
      "teach", "drive the simulated valves by hand and record a teach-in program");
  std::string levers_file, start_text;
  bool dig_cycle = false;
  int decimate = 4;
  teach->add_option("--machine", machine_name, "preset name or machine file")
      ->capture_default_str();
  teach->add_option("--levers", levers_file, "CSV of lever positions t,boom,arm,bucket in [-1, 1]");
  teach->add_flag("--dig-cycle", dig_cycle, "a generated dig cycle instead of a lever script");
  teach->add_option("--start", start_text, "cylinder lengths b,a,k to start from (mid-stroke)");
  teach->add_option("--decimate", decimate, "the teach-in program's decimate")
      ->capture_default_str()
      ->check(CLI::PositiveNumber);
  teach->add_option("--out", out_directory, "directory for recording.csv and teach-in.yaml")
      ->required();

  auto* serve = app.add_subcommand("serve", "the web desk and its JSON API (docs/web.md)");
  exmo::app::ServerOptions server_options;
  serve->add_option("--port", server_options.port, "TCP port; 0 picks a free one")
      ->capture_default_str()
      ->check(CLI::Range(0, 65535));
  serve->add_option("--host", server_options.host, "address to bind")->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    if (error.get_exit_code() == 0) return app.exit(error);
    std::cerr << "exmo: " << error.what() << "\n";
    return 2;
  }

  if (*fk) {
    if (cylinders_text.empty() == joints_text.empty()) {
      throw UsageError("fk: give exactly one of --cylinders b,a,k or --joints b,a,k");
    }
    const exmo::Kinematics kinematics(exmo::load_machine(machine_name));
    if (!cylinders_text.empty()) {
      if (kinematics.machine().coordinates == exmo::Space::Joints) {
        throw UsageError(fmt::format(
            "--cylinders: machine '{}' is driven in joint angles and has no cylinders; give "
            "--joints b,a,k",
            kinematics.machine().name));
      }
      const auto values = parse_list("--cylinders", cylinders_text, 3, Dimension::Length);
      print_pose(exmo::app::forward_from_cylinders(
                     kinematics, Vec3(values[0], values[1], values[2]), "--cylinders"),
                 as_json);
    } else {
      const auto values = parse_list("--joints", joints_text, 3, Dimension::Angle);
      print_pose(exmo::app::forward_from_joints(kinematics, Vec3(values[0], values[1], values[2]),
                                                "--joints"),
                 as_json);
    }
  } else if (*ik) {
    const exmo::Kinematics kinematics(exmo::load_machine(machine_name));
    const auto tip = parse_list("--tip", tip_text, 2, Dimension::Length);
    const auto phi = parse_list("--bucket-angle", bucket_angle_text, 1, Dimension::Angle);
    const exmo::ToolPose pose{tip[0], tip[1], phi[0]};
    print_pose(
        exmo::app::inverse(kinematics, pose,
                           fmt::format("--tip {} --bucket-angle {}", tip_text, bucket_angle_text)),
        as_json);
  } else if (*plan) {
    const exmo::Program program = exmo::load_program(program_file);
    const exmo::Plan result = exmo::plan(program, current_position(program, current_text));
    try {
      exmo::write_plan(result, out_directory);
      if (!trajectory_format.empty()) {
        exmo::write_joint_trajectory(result, out_directory,
                                     trajectory_format == "ros" ? exmo::TrajectoryFormat::Ros
                                                                : exmo::TrajectoryFormat::Json);
      }
    } catch (const std::exception& error) {
      throw UsageError(fmt::format("--out {}: {}", out_directory, error.what()));
    }
    if (as_json) {
      std::cout << exmo::summary_json(result.summary).dump(2) << "\n";
    } else {
      const auto& s = result.summary;
      fmt::print("{} on {}: {}timing {}\n", s.method, s.machine,
                 s.nodal_points > 0 ? fmt::format("{} nodal points, ", s.nodal_points) : "",
                 s.timing);
      fmt::print("  {:.3f} s, {} set points every {:.0f} ms -> {}/setpoints.csv\n", s.duration,
                 s.samples, s.sample_time * 1e3, out_directory);
      if (result.machine.coordinates == exmo::Space::Joints) {
        fmt::print("  peak joint speeds boom {:.3f}, arm {:.3f}, bucket {:.3f} rad/s\n",
                   s.peak_speeds[0], s.peak_speeds[1], s.peak_speeds[2]);
      } else {
        fmt::print(
            "  peak speeds boom {:.3f}, arm {:.3f}, bucket {:.3f} m/s; peak pump flow {:.1f} "
            "of {:.1f} l/min\n",
            s.peak_speeds[0], s.peak_speeds[1], s.peak_speeds[2], s.peak_pump_flow * 60e3,
            s.limits.pump_flow_m3s * 60e3);
      }
      fmt::print("  path: {}\n", s.path);
      // The deviation from the start-end line is the paper's PTP2 measure (Fig. 3-4).
      if (s.method == "ptp2") {
        fmt::print(
            "  tool path: {:.1f} mm from the start-end line at most, {:.1f} mm from the "
            "polyline through the nodes\n",
            s.tool_deviation_from_chord * 1e3, s.tool_deviation_from_nodes * 1e3);
      }
      fmt::print("  report: {}/report.html\n", out_directory);
      if (!trajectory_format.empty()) {
        fmt::print("  trajectory: {}/trajectory.{}\n", out_directory,
                   trajectory_format == "ros" ? "yaml" : "json");
      }
      for (const auto& warning : s.warnings) fmt::print("  warning: {}\n", warning);
    }
  } else if (*import_urdf) {
    run_urdf_import(urdf_import);
  } else if (*simulate) {
    run_simulate(program_file, out_directory, current_text, fault_texts, feedforward, as_json);
  } else if (*teach) {
    run_teach(machine_name, levers_file, dig_cycle, start_text, decimate, out_directory);
  } else if (*serve) {
    exmo::app::Server server(server_options);
    const int port = server.bind();
    fmt::print("exmo serve: http://{}:{}/\n", server_options.host, port);
    std::fflush(stdout);
    server.run();
  } else if (*list) {
    const auto names = exmo::preset_names();
    if (as_json) {
      std::cout << json(names).dump(2) << "\n";
    } else {
      for (const auto& preset : names) fmt::print("{}\n", preset);
    }
  } else if (*show) {
    const json description =
        exmo::app::machine_json(exmo::Kinematics(exmo::load_machine(machine_name)));
    if (as_json) {
      std::cout << description.dump(2) << "\n";
    } else {
      print_machine(description);
    }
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
  }
}
