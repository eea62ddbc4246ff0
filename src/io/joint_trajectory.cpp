#include "exmo/io/joint_trajectory.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <nlohmann/json.hpp>

namespace exmo {
namespace {

RosDuration duration_of(double seconds) {
  const long long nanoseconds = std::llround(seconds * 1e9);
  return {static_cast<int>(nanoseconds / 1'000'000'000),
          static_cast<unsigned>(nanoseconds % 1'000'000'000)};
}

//! `+ 0.0` turns a negative zero (a resting drive) into 0.
std::string flow_list(const Vec3& v) {
  return fmt::format("[{}, {}, {}]", v[0] + 0.0, v[1] + 0.0, v[2] + 0.0);
}

std::string yaml_scalar(const std::string& text) {
  YAML::Emitter emitter;
  emitter << YAML::SingleQuoted << text;
  return emitter.c_str();
}

}  // namespace

JointTrajectory joint_trajectory(const SetPointTable& table, const Machine& machine) {
  JointTrajectory trajectory;
  const bool joints = machine.coordinates == Space::Joints;
  Vec3 sign = Vec3::Ones(), offset = Vec3::Zero();
  for (const Drive drive : drives) {
    const int i = index(drive);
    const JointLimits& joint = machine.joints[i];
    if (!joints) {
      trajectory.joint_names[i] = std::string(name(drive)) + "_cylinder";
    } else if (joint.urdf_joint.empty()) {
      trajectory.joint_names[i] = std::string(name(drive)) + "_joint";
    } else {
      trajectory.joint_names[i] = joint.urdf_joint;
      sign[i] = joint.urdf_sign;
      offset[i] = joint.urdf_offset;
    }
  }
  trajectory.points.reserve(table.rows.size());
  for (const SetPoint& row : table.rows) {
    JointTrajectoryPoint point;
    // On a joint machine the cylinder columns hold the joint angles (Kinematics' identity).
    point.positions = (row.cylinders - offset).cwiseQuotient(sign);
    point.velocities = row.cylinder_rates.cwiseQuotient(sign);
    point.accelerations = row.cylinder_accelerations.cwiseQuotient(sign);
    point.time_from_start = duration_of(row.t);
    trajectory.points.push_back(point);
  }
  return trajectory;
}

std::string ros_yaml(const JointTrajectory& trajectory) {
  std::string out =
      "# trajectory_msgs/msg/JointTrajectory, written by exmo plan --format ros\n"
      "header:\n  stamp:\n    sec: 0\n    nanosec: 0\n  frame_id: ''\njoint_names:\n";
  for (const auto& joint : trajectory.joint_names) out += "- " + yaml_scalar(joint) + "\n";
  out += "points:\n";
  for (const JointTrajectoryPoint& point : trajectory.points) {
    out += fmt::format(
        "- positions: {}\n  velocities: {}\n  accelerations: {}\n  effort: []\n"
        "  time_from_start:\n    sec: {}\n    nanosec: {}\n",
        flow_list(point.positions), flow_list(point.velocities), flow_list(point.accelerations),
        point.time_from_start.sec, point.time_from_start.nanosec);
  }
  return out;
}

std::string ros_json(const JointTrajectory& trajectory) {
  const auto list = [](const Vec3& v) {
    return nlohmann::json::array({v[0] + 0.0, v[1] + 0.0, v[2] + 0.0});
  };
  nlohmann::json points = nlohmann::json::array();
  for (const JointTrajectoryPoint& point : trajectory.points) {
    points.push_back(
        {{"positions", list(point.positions)},
         {"velocities", list(point.velocities)},
         {"accelerations", list(point.accelerations)},
         {"effort", nlohmann::json::array()},
         {"time_from_start",
          {{"sec", point.time_from_start.sec}, {"nanosec", point.time_from_start.nanosec}}}});
  }
  const nlohmann::json message = {
      {"header", {{"stamp", {{"sec", 0}, {"nanosec", 0}}}, {"frame_id", ""}}},
      {"joint_names", trajectory.joint_names},
      {"points", points}};
  return message.dump();
}

namespace {

const char* trajectory_file_name(TrajectoryFormat format) {
  return format == TrajectoryFormat::Ros ? "trajectory.yaml" : "trajectory.json";
}

void write_trajectory_text(const Plan& plan, TrajectoryFormat format, std::ostream& out) {
  const JointTrajectory trajectory = joint_trajectory(plan.table, plan.machine);
  out << (format == TrajectoryFormat::Ros ? ros_yaml(trajectory) : ros_json(trajectory) + "\n");
}

}  // namespace

std::filesystem::path write_joint_trajectory(const Plan& plan,
                                             const std::filesystem::path& directory,
                                             TrajectoryFormat format) {
  const std::filesystem::path file = directory / trajectory_file_name(format);
  write_file_atomically(file, [&](std::ostream& out) { write_trajectory_text(plan, format, out); });
  return file;
}

void write_joint_trajectory(const Plan& plan, OutputFolder& folder, TrajectoryFormat format) {
  folder.write(trajectory_file_name(format),
               [&](std::ostream& out) { write_trajectory_text(plan, format, out); });
}

}  // namespace exmo
