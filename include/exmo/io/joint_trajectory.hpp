// ROS-compatible trajectory export (docs/urdf.md): a set-point table as a
// trajectory_msgs/JointTrajectory, for ros2_control's joint trajectory controller.
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "exmo/io/output_folder.hpp"
#include "exmo/methods/plan.hpp"

namespace exmo {

//! A ROS builtin_interfaces/Duration: whole seconds and nanoseconds in [0, 1e9).
struct RosDuration {
  int sec{0};
  unsigned nanosec{0};
};

//! One trajectory_msgs/JointTrajectoryPoint, one value per joint name; effort is left empty, and
//! so are the accelerations when the points were thinned (the controller then interpolates a
//! cubic through positions and velocities).
struct JointTrajectoryPoint {
  std::vector<double> positions;      //!< m (cylinders) or rad (joints)
  std::vector<double> velocities;     //!< per second
  std::vector<double> accelerations;  //!< per second²
  RosDuration time_from_start{};
};

//! A trajectory_msgs/JointTrajectory. The header's stamp is zero ("start on receipt") and its
//! frame_id empty.
struct JointTrajectory {
  std::vector<std::string> joint_names;
  std::vector<JointTrajectoryPoint> points;
  // Not part of the message: what thinning kept.
  std::size_t table_points{0};  //!< the set points it was made from
  //! The largest deviation of the controller's cubic from the full table, in positions (rad or
  //! m) and velocities (per second) alike; 0 when every set point is a point.
  double max_deviation{0.0};
};

//! What the controller drives, and how closely: `exmo plan --joint-names`, `--hold`,
//! `--waypoint-tolerance`.
struct TrajectoryOptions {
  //! Every joint the controller drives, in its order; empty: the machine's three.
  std::vector<std::string> joint_names;
  //! Positions of the named joints that exmo does not plan; those not given are held at 0.
  std::map<std::string, double> hold;
  //! > 0: keep only the points the controller's cubic interpolation of positions and velocities
  //! needs to stay within it of the full table at every set point; 0: every set point.
  double waypoint_tolerance{0.0};
};

//! The names of the machine's three drives in a trajectory: a joint machine's URDF joints
//! (boom_joint, arm_joint, bucket_joint when not imported), a cylinder machine's prismatic
//! boom_cylinder, arm_cylinder, bucket_cylinder.
std::vector<std::string> drive_joint_names(const Machine& machine);

//! The table in the machine's own drives. A joint machine: its joint angles as the URDF's joints,
//! q = (θ − urdf_offset)/urdf_sign. A cylinder machine: its cylinder lengths, pin to pin. Throws
//! exmo::Error (kind Value, key --joint-names, --hold or --waypoint-tolerance) for names that
//! lack a drive or repeat one, a hold on a planned joint or one not named, or a tolerance that is
//! negative or not finite.
JointTrajectory joint_trajectory(const SetPointTable& table, const Machine& machine,
                                 const TrajectoryOptions& options = {});

//! The message as YAML, the form `ros2 topic pub` and ROS 2 parameter files read.
std::string ros_yaml(const JointTrajectory& trajectory);
//! The same fields as JSON.
std::string ros_json(const JointTrajectory& trajectory);

//! The `joints:` of a JointTrajectoryController in a ros2_control parameter file
//! (ros2_controllers.yaml): the controller `name`, or the only one that lists joints when empty,
//! under any namespace (`/**:`). Throws exmo::Error naming the file and what is missing.
std::vector<std::string> controller_joints(const std::filesystem::path& file,
                                           const std::string& name);

//! Where `exmo plan --format` writes: ros → trajectory.yaml, json → trajectory.json.
enum class TrajectoryFormat { Ros, Json };
//! Writes the plan's trajectory into `directory` in `format`, whole (write_file_atomically);
//! returns the trajectory written (its file is trajectory_file). Throws std::runtime_error when
//! it cannot be written.
JointTrajectory write_joint_trajectory(const Plan& plan, const std::filesystem::path& directory,
                                       TrajectoryFormat format,
                                       const TrajectoryOptions& options = {});
//! The same into an output folder, put in place with the plan's other files.
JointTrajectory write_joint_trajectory(const Plan& plan, OutputFolder& folder,
                                       TrajectoryFormat format,
                                       const TrajectoryOptions& options = {});
std::filesystem::path trajectory_file(const std::filesystem::path& directory,
                                      TrajectoryFormat format);

}  // namespace exmo
