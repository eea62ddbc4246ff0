// exmo fk, exmo ik, exmo machine list, exmo machine show.
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "errors.hpp"
#include "queries.hpp"

namespace exmo::cli {
namespace {

using nlohmann::json;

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
  if (pose.contains("joint_names")) {
    const auto& names = pose["joint_names"];
    fmt::print("joints       {} {:.9f} rad   {} {:.9f} rad   {} {:.9f} rad (URDF positions)\n",
               names[0].get<std::string>(), j[0].get<double>(), names[1].get<std::string>(),
               j[1].get<double>(), names[2].get<std::string>(), j[2].get<double>());
  } else {
    fmt::print("joints       boom {:.9f} rad   arm {:.9f} rad   bucket {:.9f} rad\n",
               j[0].get<double>(), j[1].get<double>(), j[2].get<double>());
  }
  if (pose.contains("tip_frame")) {
    fmt::print("tip          x {:.9f} m   z {:.9f} m in {} (y {:.9f} m)\n",
               pose["tip"][0].get<double>(), pose["tip"][1].get<double>(),
               pose["tip_frame"].get<std::string>(), pose["tip_y"].get<double>());
  } else {
    fmt::print("tip          x {:.9f} m   y {:.9f} m\n", pose["tip"][0].get<double>(),
               pose["tip"][1].get<double>());
  }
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

//! The options fk and ik share.
struct PoseArguments {
  std::string machine{"exact"};
  std::string cylinders, joints, tip, bucket_angle;
  bool as_json{false};
  bool urdf_frame{false};  //!< the tip in the URDF root link's x-z, not in the plane
};

void run_fk(const PoseArguments& a) {
  if (a.cylinders.empty() == a.joints.empty()) {
    throw app::UsageError("fk: give exactly one of --cylinders b,a,k or --joints b,a,k");
  }
  const Kinematics kinematics(load_machine(a.machine));
  if (!a.cylinders.empty()) {
    if (kinematics.machine().coordinates == Space::Joints) {
      throw app::UsageError(
          fmt::format("--cylinders: machine '{}' is driven in joint angles and has no cylinders; "
                      "give --joints b,a,k",
                      kinematics.machine().name),
          ErrorContext::at_key("--cylinders"), ErrorKind::Unsupported);
    }
    print_pose(
        app::users_pose(kinematics.machine(),
                        app::forward_from_cylinders(
                            kinematics, parse_triple("--cylinders", a.cylinders, Dimension::Length),
                            "--cylinders")),
        a.as_json);
  } else {
    const Machine& machine = kinematics.machine();
    const Vec3 angles = app::angles_of_joint_values(
        machine, parse_triple("--joints", a.joints, Dimension::Angle), "--joints");
    print_pose(app::users_pose(machine, app::forward_from_joints(kinematics, angles, "--joints"),
                               a.urdf_frame),
               a.as_json);
  }
}

void run_ik(const PoseArguments& a) {
  const Kinematics kinematics(load_machine(a.machine));
  const auto tip = parse_list("--tip", a.tip, 2, Dimension::Length);
  const auto phi = parse_list("--bucket-angle", a.bucket_angle, 1, Dimension::Angle);
  const Vec2 in_plane =
      a.urdf_frame ? plane_point(kinematics.machine(), Vec2(tip[0], tip[1])) : Vec2(tip[0], tip[1]);
  const ToolPose pose{in_plane.x(), in_plane.y(), phi[0]};
  print_pose(app::users_pose(
                 kinematics.machine(),
                 app::inverse(kinematics, pose,
                              fmt::format("--tip {} --bucket-angle {}", a.tip, a.bucket_angle)),
                 a.urdf_frame),
             a.as_json);
}

}  // namespace

Command add_fk(CLI::App& app) {
  auto a = std::make_shared<PoseArguments>();
  auto* fk = app.add_subcommand(
      "fk", "forward kinematics: cylinder lengths or joint angles to the tool pose");
  fk->add_option("--machine", a->machine, "preset name or machine file")->capture_default_str();
  auto* cylinders =
      fk->add_option("--cylinders", a->cylinders, "b,a,k cylinder lengths (m, or with units)");
  auto* joints = fk->add_option("--joints", a->joints,
                                "b,a,k joint angles (rad, or with units); on a machine imported "
                                "from URDF, the URDF's joint positions, as /joint_states shows");
  cylinders->excludes(joints);
  fk->add_flag("--urdf-frame", a->urdf_frame,
               "give the tip as x, z in the URDF's root link (a machine imported from URDF)");
  fk->add_flag("--json", a->as_json, "print JSON");
  return {fk, [a] { run_fk(*a); }};
}

Command add_ik(CLI::App& app) {
  auto a = std::make_shared<PoseArguments>();
  auto* ik = app.add_subcommand(
      "ik", "inverse kinematics: tool pose to joint angles and cylinder lengths");
  ik->add_option("--machine", a->machine, "preset name or machine file")->capture_default_str();
  ik->add_option("--tip", a->tip,
                 "x,y of the teeth tip (m, or with units); with --urdf-frame x,z in the URDF's "
                 "root link")
      ->required();
  ik->add_flag("--urdf-frame", a->urdf_frame,
               "the tip is x, z in the URDF's root link (a machine imported from URDF)");
  ik->add_option("--bucket-angle", a->bucket_angle, "bucket angle phi (rad, or with units)")
      ->required();
  ik->add_flag("--json", a->as_json, "print JSON");
  return {ik, [a] { run_ik(*a); }};
}

std::vector<Command> add_machine(CLI::App& app) {
  struct Arguments {
    std::string machine;
    bool as_json{false};
  };
  auto a = std::make_shared<Arguments>();
  auto* machine = app.add_subcommand("machine", "list, show or import (from URDF) the machines");
  machine->require_subcommand(1);
  auto* list = machine->add_subcommand("list", "list the bundled presets");
  list->add_flag("--json", a->as_json, "print JSON");
  auto* show = machine->add_subcommand("show", "geometry, ranges, reach and bucket-angle range");
  show->add_option("machine", a->machine, "preset name or machine file")->required();
  show->add_flag("--json", a->as_json, "print JSON");
  const auto run_list = [a] {
    const auto names = preset_names();
    if (a->as_json) {
      std::cout << json(names).dump(2) << "\n";
    } else {
      for (const auto& preset : names) fmt::print("{}\n", preset);
    }
  };
  const auto run_show = [a] {
    const json description = app::machine_json(Kinematics(load_machine(a->machine)));
    if (a->as_json) {
      std::cout << description.dump(2) << "\n";
    } else {
      print_machine(description);
    }
  };
  return {{list, run_list}, {show, run_show}, add_urdf_import(*machine)};
}

}  // namespace exmo::cli
