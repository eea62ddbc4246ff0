// ROS-compatible trajectory export (docs/urdf.md): a set-point table as a
// trajectory_msgs/JointTrajectory, for ros2_control's joint trajectory controller.
#pragma once

#include <array>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "exmo/io/output_folder.hpp"
#include "exmo/methods/plan.hpp"

namespace exmo {

//! A ROS builtin_interfaces/Duration: whole seconds and nanoseconds in [0, 1e9).
struct RosDuration {
  int sec{0};
  unsigned nanosec{0};
};

//! One trajectory_msgs/JointTrajectoryPoint; effort is left empty.
struct JointTrajectoryPoint {
  Vec3 positions{Vec3::Zero()};      //!< m (cylinders) or rad (joints)
  Vec3 velocities{Vec3::Zero()};     //!< per second
  Vec3 accelerations{Vec3::Zero()};  //!< per second²
  RosDuration time_from_start{};
};

//! A trajectory_msgs/JointTrajectory. The header's stamp is zero ("start on receipt") and its
//! frame_id empty.
struct JointTrajectory {
  std::array<std::string, 3> joint_names;
  std::vector<JointTrajectoryPoint> points;
};

//! The table in the machine's own drives. A joint machine: its joint angles as the URDF's joints,
//! q = (θ − urdf_offset)/urdf_sign under the URDF names (boom_joint, … when not imported). A
//! cylinder machine: its cylinder lengths as prismatic joints boom_cylinder, arm_cylinder,
//! bucket_cylinder, pin to pin.
JointTrajectory joint_trajectory(const SetPointTable& table, const Machine& machine);

//! The message as YAML, the form `ros2 topic pub` and ROS 2 parameter files read.
std::string ros_yaml(const JointTrajectory& trajectory);
//! The same fields as JSON.
std::string ros_json(const JointTrajectory& trajectory);

//! Where `exmo plan --format` writes: ros → trajectory.yaml, json → trajectory.json.
enum class TrajectoryFormat { Ros, Json };
//! Writes the plan's trajectory into `directory` in `format`, whole (write_file_atomically);
//! returns the file written. Throws std::runtime_error when it cannot be written.
std::filesystem::path write_joint_trajectory(const Plan& plan,
                                             const std::filesystem::path& directory,
                                             TrajectoryFormat format);
//! The same into an output folder, put in place with the plan's other files.
void write_joint_trajectory(const Plan& plan, OutputFolder& folder, TrajectoryFormat format);

}  // namespace exmo
