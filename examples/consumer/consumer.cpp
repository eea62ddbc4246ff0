// Uses an installed exmo: forward kinematics of the machine file given as the argument.
#include <cstdio>

#include "exmo/core/kinematics.hpp"
#include "exmo/io/machine_file.hpp"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const exmo::Kinematics kinematics(exmo::load_machine_file(argv[1]));
  exmo::Vec3 joints;
  exmo::ToolPose pose;
  if (!kinematics.tool_from_cylinders({1.2, 1.2, 1.2}, joints, pose).ok()) return 1;
  std::printf("%s: tip (%.6f, %.6f) m\n", kinematics.machine().name.c_str(), pose.x, pose.y);
  return 0;
}
