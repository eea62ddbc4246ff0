// 05: a URDF excavator imported as a machine driven in joint angles, a PTP2 motion planned on
// it, and the set points as a ROS trajectory_msgs/JointTrajectory in the URDF's joint positions
// (docs/urdf.md, docs/api/urdf.md). Argument: the URDF file.
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "exmo/io/joint_trajectory.hpp"
#include "exmo/io/program_file.hpp"
#include "exmo/io/urdf.hpp"
#include "exmo/methods/planner.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s excavator.urdf\n", argv[0]);
    return 2;
  }
  exmo::UrdfImportOptions options;
  options.max_acceleration = exmo::Vec3(0.8, 1.0, 1.5);  // rad/s², which URDF does not carry
  const exmo::Machine machine = exmo::import_urdf(argv[1], options);
  std::printf("%s: boom %.3f m, arm %.3f m, bucket %.3f m; boom theta = %+.0f q %+.4f\n",
              machine.name.c_str(), machine.boom_length, machine.arm_length, machine.bucket_length,
              machine.joints[0].urdf_sign, machine.joints[0].urdf_offset);

  // A program names its machine by file, so the import is written next to it.
  const auto directory = std::filesystem::temp_directory_path() / "exmo_example_05";
  std::filesystem::create_directories(directory);
  std::ofstream(directory / "excavator.yaml") << exmo::joint_machine_yaml(machine);
  const exmo::Plan plan = exmo::plan(exmo::parse_program(R"(
machine: excavator.yaml
method: ptp2
points: [[0.0, -0.16, -3.62], [0.4, 0.24, -4.22]]
interpolation: cubic
timing: {mode: time_optimal}
)",
                                                         directory));
  const exmo::JointTrajectory trajectory = exmo::joint_trajectory(plan.table, plan.machine);
  const exmo::JointTrajectoryPoint& last = trajectory.points.back();
  std::printf("%zu points for %s, %s, %s; the last at %d.%09u s: q = %.6f, %.6f, %.6f\n",
              trajectory.points.size(), trajectory.joint_names[0].c_str(),
              trajectory.joint_names[1].c_str(), trajectory.joint_names[2].c_str(),
              last.time_from_start.sec, last.time_from_start.nanosec, last.positions[0],
              last.positions[1], last.positions[2]);
  // The nodes are the URDF's joint positions (as /joint_states shows them), and so is the export.
  return std::abs(last.positions[0] - 0.4) < 1e-9 ? 0 : 1;
}
