#include <fmt/format.h>

#include <algorithm>

#include "queries.hpp"
#include "server_request.hpp"
#include "server_routes.hpp"

namespace exmo::app {

using nlohmann::json;

namespace {

//! The shaded workspace: its grid and the runs of reached cells, [row, first column, last column].
json workspace_json(const Kinematics& kinematics) {
  const WorkspaceGrid grid = rasterize_workspace(kinematics);
  json runs = json::array();
  for (const WorkspaceRun& run : grid.runs) runs.push_back({run.row, run.first, run.last});
  return {{"cell", grid.cell}, {"x0", grid.x0}, {"y0", grid.y0}, {"runs", runs}};
}

}  // namespace

// On a machine imported from URDF the joints given and answered are the URDF's joint positions
// q, as in `exmo fk` and `exmo ik` (docs/urdf.md); the fixture is drawn from exmo's angles θ.
json fk_answer(const json& body) {
  expect_keys(body, {}, {"machine", "cylinders", "joints"});
  if (body.contains("cylinders") == body.contains("joints")) {
    fail(ErrorKind::Key, "cylinders",
         "give exactly one of cylinders [b, a, k] or joints [b, a, k]");
  }
  const Kinematics kinematics = machine_of(body);
  const Machine& machine = kinematics.machine();
  json pose;
  if (body.contains("cylinders")) {
    const Vec3 lengths = triple(body["cylinders"], "cylinders", Dimension::Length);
    pose = at_field("cylinders",
                    [&] { return forward_from_cylinders(kinematics, lengths, "cylinders"); });
  } else {
    const Vec3 values = triple(body["joints"], "joints", Dimension::Angle);
    pose = at_field("joints", [&] {
      return forward_from_joints(kinematics, angles_of_joint_values(machine, values, "joints"),
                                 "joints");
    });
  }
  return users_pose(machine, with_fixture(std::move(pose), kinematics));
}

json ik_answer(const json& body) {
  expect_keys(body, {"tip", "bucket_angle"}, {"machine"});
  const Kinematics kinematics = machine_of(body);
  const auto tip = quantities(body["tip"], "tip", 2, Dimension::Length);
  const double phi = quantity(body["bucket_angle"], "bucket_angle", Dimension::Angle);
  const std::string input =
      fmt::format("tip {}, bucket_angle {}", body["tip"].dump(), body["bucket_angle"].dump());
  json pose = at_field("tip", [&] {
    return inverse(kinematics, ToolPose{tip[0], tip[1], phi}, input);
  });
  return users_pose(kinematics.machine(), with_fixture(std::move(pose), kinematics));
}

json reach_answer(const json& body) {
  expect_keys(body, {"tip"}, {"machine"});
  const Kinematics kinematics = machine_of(body);
  const auto tip = quantities(body["tip"], "tip", 2, Dimension::Length);
  json intervals = json::array();
  for (const AngleInterval& interval : kinematics.bucket_angle_intervals(tip[0], tip[1])) {
    intervals.push_back({interval.low, interval.high});
  }
  return {{"tip", {tip[0], tip[1]}}, {"bucket_angles", intervals}};
}

json machine_answer(const std::string& name) {
  const auto presets = preset_names();
  if (std::find(presets.begin(), presets.end(), name) == presets.end()) {
    throw HttpError(404,
                    fmt::format("machine '{}': no such preset (the presets: {})", name,
                                fmt::join(presets, ", ")),
                    ErrorKind::Value);
  }
  const Kinematics kinematics(load_machine(name));
  json out = machine_json(kinematics);
  out["teeth_angle"] = kinematics.machine().teeth_angle;
  // The valves, for the desk to turn its levers into valve commands as the plant reads them;
  // absent when the machine cannot be simulated (no bores, say).
  try {
    const PlantParameters plant = plant_parameters(kinematics.machine());
    const auto list = [](const Vec3& v) { return json{v[0], v[1], v[2]}; };
    out["plant"] = {{"valve_flow", list(plant.valve_flow)},
                    {"extend_area", list(plant.extend_area)},
                    {"retract_area", list(plant.retract_area)},
                    {"valve_dead_band", plant.valve_dead_band}};
  } catch (const MachineError&) {
  }
  out["workspace"] = workspace_json(kinematics);
  const Vec3 middle = 0.5 * (kinematics.min_joints() + kinematics.max_joints());
  out["fixture"] = fixture_at(kinematics, middle);
  return out;
}

}  // namespace exmo::app
