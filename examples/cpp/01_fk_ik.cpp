// 01: forward and inverse kinematics on the eXact arm: cylinder lengths to the tool pose and
// back (docs/api/kinematics.md).
#include <cstdio>

#include "exmo/core/kinematics.hpp"
#include "exmo/io/machine_file.hpp"

int main() {
  const exmo::Kinematics kinematics(exmo::load_machine("exact"));
  const exmo::Vec3 lengths(1.2, 1.2, 1.2);  // m, pin to pin
  exmo::Vec3 joints;
  exmo::ToolPose pose;
  if (const auto result = kinematics.tool_from_cylinders(lengths, joints, pose); !result.ok()) {
    std::printf("fk failed: %s\n", exmo::describe(result).c_str());
    return 1;
  }
  std::printf("fk: tip (%.6f, %.6f) m, bucket angle %.6f rad\n", pose.x, pose.y, pose.phi);

  exmo::Vec3 solved;
  if (const auto result = kinematics.cylinders_from_tool(pose, solved); !result.ok()) {
    std::printf("ik failed: %s\n", exmo::describe(result).c_str());
    return 1;
  }
  const double error = (solved - lengths).cwiseAbs().maxCoeff();
  std::printf("ik: cylinders %.6f, %.6f, %.6f m (round trip %.1e m)\n", solved[0], solved[1],
              solved[2], error);

  // A pose out of reach is a typed failure that names the limit, never NaN.
  exmo::Vec3 unreachable;
  const auto far = kinematics.cylinders_from_tool({5.0, 0.0, 0.0}, unreachable);
  std::printf("ik at (5, 0): %s\n", exmo::describe(far).c_str());
  return error < 1e-9 && !far.ok() ? 0 : 1;
}
