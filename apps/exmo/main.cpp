// exmo's command line: thin, calling only the public API (DESIGN.md "Command line").
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <iostream>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "errors.hpp"
#include "exmo/kinematics.hpp"
#include "exmo/machine.hpp"
#include "exmo/plan.hpp"
#include "exmo/program.hpp"
#include "exmo/units.hpp"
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
  const auto& c = pose["cylinders"];
  const auto& j = pose["joints"];
  fmt::print("cylinders    boom {:.6f} m   arm {:.6f} m   bucket {:.6f} m\n", c[0].get<double>(),
             c[1].get<double>(), c[2].get<double>());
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
  fmt::print("  {:<7} {:>20} {:>24}\n", "drive", "cylinder [m]", "joint angle [rad]");
  for (const char* drive : {"boom", "arm", "bucket"}) {
    const auto& c = m["cylinders"][drive];
    const auto& j = m["joints"][drive];
    fmt::print("  {:<7} {:>9.3f} .. {:<8.3f} {:>10.4f} .. {:.4f}\n", drive,
               c["min_length"].get<double>(), c["max_length"].get<double>(), j["min"].get<double>(),
               j["max"].get<double>());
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
    std::optional<Vec3> current;
    if (!current_text.empty()) {
      const auto values = parse_list(
          "--current", current_text, 3,
          program.ptp2.space == exmo::Space::Cylinders ? Dimension::Length : Dimension::Angle);
      current = Vec3(values[0], values[1], values[2]);
    }
    const exmo::Plan result = exmo::plan(program, current);
    try {
      exmo::write_plan(result, out_directory);
    } catch (const std::exception& error) {
      throw UsageError(fmt::format("--out {}: {}", out_directory, error.what()));
    }
    if (as_json) {
      std::cout << exmo::summary_json(result.summary) << "\n";
    } else {
      const auto& s = result.summary;
      fmt::print("{} on {}: {}timing {}\n", s.method, s.machine,
                 s.nodal_points > 0 ? fmt::format("{} nodal points, ", s.nodal_points) : "",
                 s.timing);
      fmt::print("  {:.3f} s, {} set points every {:.0f} ms -> {}/setpoints.csv\n", s.duration,
                 s.samples, s.sample_time * 1e3, out_directory);
      fmt::print(
          "  peak speeds boom {:.3f}, arm {:.3f}, bucket {:.3f} m/s; peak pump flow {:.1f} "
          "of {:.1f} l/min\n",
          s.peak_speeds[0], s.peak_speeds[1], s.peak_speeds[2], s.peak_pump_flow * 60e3,
          s.limits.pump_flow_m3s * 60e3);
      fmt::print("  path: {}\n", s.path);
      // The deviation from the start-end line is the paper's PTP2 measure (Fig. 3-4).
      if (s.method == "ptp2") {
        fmt::print(
            "  tool path: {:.1f} mm from the start-end line at most, {:.1f} mm from the "
            "polyline through the nodes\n",
            s.tool_deviation_from_chord * 1e3, s.tool_deviation_from_nodes * 1e3);
      }
      fmt::print("  report: {}/report.html\n", out_directory);
      for (const auto& warning : s.warnings) fmt::print("  warning: {}\n", warning);
    }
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
