#include "queries.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <numbers>
#include <string>

#include "errors.hpp"
#include "exmo/io/urdf.hpp"

namespace exmo::app {

using nlohmann::json;

namespace {

//! For values out of reach read as m (or rad) that would be in reach as mm (or degrees): the
//! hint a user who typed a drawing's numbers needs. Angles only when one is beyond a turn, which
//! no angle in rad is.
template <int N>
std::string unit_hint(const Eigen::Matrix<double, N, 1>& values, bool angles,
                      const auto& in_reach) {
  if (angles && values.cwiseAbs().maxCoeff() <= 2.0 * std::numbers::pi) return "";
  if (!in_reach(Eigen::Matrix<double, N, 1>(values * (angles ? std::numbers::pi / 180.0 : 1e-3)))) {
    return "";
  }
  const char* unit = angles ? "deg" : "mm";
  std::string typed;
  for (int k = 0; k < N; ++k) {
    typed += fmt::format("{}{:g} {}", k > 0 ? "," : "", values[k], unit);
  }
  return fmt::format("; did you mean \"{}\"? A bare number is in {}", typed, angles ? "rad" : "m");
}

}  // namespace

json pose_json(const Machine& machine, const Vec3& joints, const ToolPose& pose,
               const Vec3& lengths) {
  json out = {{"joints", {joints[0], joints[1], joints[2]}},
              {"tip", {pose.x, pose.y}},
              {"bucket_angle", pose.phi}};
  // A joint machine has no cylinders, so its pose has no "cylinders".
  if (machine.coordinates == Space::Cylinders) {
    out["cylinders"] = {lengths[0], lengths[1], lengths[2]};
  }
  return out;
}

json forward_from_cylinders(const Kinematics& kinematics, const Vec3& lengths,
                            std::string_view input) {
  if (kinematics.machine().coordinates == Space::Joints) {
    throw UsageError(fmt::format(
        "{}: machine '{}' is driven in joint angles and has no cylinders; give joint angles", input,
        kinematics.machine().name));
  }
  Vec3 joints;
  ToolPose pose;
  const auto result = kinematics.tool_from_cylinders(lengths, joints, pose);
  if (!result.ok()) {
    const std::string hint = unit_hint(lengths, false, [&](const Vec3& scaled) {
      return kinematics.tool_from_cylinders(scaled, joints, pose).ok();
    });
    throw UsageError(fmt::format("{}: {}{}", input, describe(result), hint));
  }
  return pose_json(kinematics.machine(), joints, pose, lengths);
}

json forward_from_joints(const Kinematics& kinematics, const Vec3& joints, std::string_view input) {
  Vec3 lengths;
  const auto result = kinematics.cylinders_from_joints(joints, lengths);
  if (!result.ok()) {
    const std::string hint = unit_hint(joints, true, [&](const Vec3& scaled) {
      return kinematics.cylinders_from_joints(scaled, lengths).ok();
    });
    throw UsageError(fmt::format("{}: {}{}", input, describe(result), hint));
  }
  return pose_json(kinematics.machine(), joints, kinematics.tool_from_joints(joints), lengths);
}

json inverse(const Kinematics& kinematics, const ToolPose& pose, std::string_view input) {
  Vec3 joints, lengths;
  const auto result = kinematics.joints_from_tool(pose, joints);
  if (!result.ok()) {
    const std::string hint = unit_hint(Vec2(pose.x, pose.y), false, [&](const Vec2& scaled) {
      return kinematics.joints_from_tool({scaled.x(), scaled.y(), pose.phi}, joints).ok();
    });
    throw UsageError(fmt::format("{}: {}{}", input, describe(result), hint));
  }
  kinematics.cylinders_from_joints(joints, lengths);
  return pose_json(kinematics.machine(), joints, pose, lengths);
}

Vec3 angles_of_joint_values(const Machine& machine, const Vec3& values, std::string_view input) {
  if (!in_urdf_positions(machine)) return values;
  const std::string fault = urdf_position_fault(machine, values);
  if (!fault.empty()) {
    throw UsageError(fmt::format("{}: {}", input, fault), ErrorContext::at_key(std::string(input)),
                     ErrorKind::Unreachable);
  }
  return angles_from_urdf(machine, values);
}

json users_pose(const Machine& machine, json pose, bool urdf_frame) {
  const bool urdf = in_urdf_positions(machine);
  pose["joint_values"] = urdf ? "urdf" : "angles";
  if (urdf) {
    const Vec3 q = urdf_positions(
        machine, Vec3(pose["joints"][0].get<double>(), pose["joints"][1].get<double>(),
                      pose["joints"][2].get<double>()));
    pose["joints"] = {q[0], q[1], q[2]};
    pose["joint_names"] = {machine.joints[0].urdf_joint, machine.joints[1].urdf_joint,
                           machine.joints[2].urdf_joint};
  }
  if (urdf_frame) {
    const Eigen::Vector3d tip =
        root_point(machine, Vec2(pose["tip"][0].get<double>(), pose["tip"][1].get<double>()));
    pose["tip"] = {tip.x(), tip.z()};
    pose["tip_y"] = tip.y();
    pose["tip_frame"] = machine.urdf_frame.root_link;
  }
  return pose;
}

json machine_json(const Kinematics& kinematics) {
  const Machine& m = kinematics.machine();
  const WorkspaceSummary workspace = kinematics.summarize_workspace();
  const bool joint_machine = m.coordinates == Space::Joints;
  json cylinders = json::object(), joints = json::object();
  for (const auto drive : drives) {
    const auto& cylinder = m.cylinder(drive);
    const int i = index(drive);
    joints[std::string(name(drive))] = {{"min", kinematics.min_joints()[i]},
                                        {"max", kinematics.max_joints()[i]}};
    if (joint_machine) {
      const JointLimits& joint = m.joints[i];
      auto& out = joints[std::string(name(drive))];
      out["max_speed"] = joint.max_speed;
      if (joint.max_acceleration > 0.0) out["max_acceleration"] = joint.max_acceleration;
      if (!joint.urdf_joint.empty()) {
        out["urdf_joint"] = joint.urdf_joint;
        out["urdf_sign"] = joint.urdf_sign;
        out["urdf_offset"] = joint.urdf_offset;
        // The URDF's own position limits, q = (θ − urdf_offset)/urdf_sign of min and max.
        const double a = (joint.min - joint.urdf_offset) / joint.urdf_sign;
        const double b = (joint.max - joint.urdf_offset) / joint.urdf_sign;
        out["urdf_min"] = std::min(a, b);
        out["urdf_max"] = std::max(a, b);
      }
      continue;
    }
    cylinders[std::string(name(drive))] = {{"min_length", cylinder.min_length},
                                           {"max_length", cylinder.max_length},
                                           {"bore", cylinder.bore},
                                           {"rod", cylinder.rod},
                                           {"count", cylinder.count},
                                           {"piston_area", cylinder.piston_area()},
                                           {"annulus_area", cylinder.annulus_area()}};
  }
  json out = {
      {"name", m.name},
      {"source", m.source},
      {"file", m.file.string()},
      {"coordinates", joint_machine ? "joints" : "cylinders"},
      {"ground_y", m.ground_y},
      {"lengths", {{"boom", m.boom_length}, {"arm", m.arm_length}, {"bucket", m.bucket_length}}},
      {"joints", joints},
      {"reach",
       {{"max_reach", workspace.max_reach},
        {"max_x", workspace.max_x},
        {"min_y", workspace.min_y},
        {"max_y", workspace.max_y},
        {"max_depth_below_ground", m.ground_y - workspace.min_y}}},
      {"bucket_angle", {{"min", workspace.min_phi}, {"max", workspace.max_phi}}}};
  if (!joint_machine) out["cylinders"] = cylinders;
  if (joint_machine) {
    // Whether joint values are the URDF's positions q (docs/urdf.md), and where the plane lies.
    out["joint_values"] = in_urdf_positions(m) ? "urdf" : "angles";
    const UrdfFrame& frame = m.urdf_frame;
    if (!frame.root_link.empty()) {
      out["urdf_frame"] = {{"root_link", frame.root_link},
                           {"origin", {frame.origin.x(), frame.origin.y(), frame.origin.z()}},
                           {"rpy", {frame.rpy.x(), frame.rpy.y(), frame.rpy.z()}}};
    }
  }
  if (m.hydraulics.given && !joint_machine) {
    const auto& h = m.hydraulics;
    out["hydraulics"] = {{"pump_flow", h.pump_flow_m3s},
                         {"max_speed", {h.max_speed[0], h.max_speed[1], h.max_speed[2]}},
                         {"max_acceleration",
                          {h.max_acceleration[0], h.max_acceleration[1], h.max_acceleration[2]}}};
  }
  return out;
}

}  // namespace exmo::app
