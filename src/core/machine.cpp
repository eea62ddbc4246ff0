#include "exmo/core/machine.hpp"

#include <numbers>

namespace exmo {

double Cylinder::piston_area() const { return count * std::numbers::pi / 4.0 * bore * bore; }

double Cylinder::annulus_area() const {
  return count * std::numbers::pi / 4.0 * (bore * bore - rod * rod);
}

Vec3 Machine::min_lengths() const {
  return {cylinders[0].min_length, cylinders[1].min_length, cylinders[2].min_length};
}

Vec3 Machine::max_lengths() const {
  return {cylinders[0].max_length, cylinders[1].max_length, cylinders[2].max_length};
}

Vec3 Machine::min_coordinates() const {
  if (coordinates == Space::Cylinders) return min_lengths();
  return {joints[0].min, joints[1].min, joints[2].min};
}

Vec3 Machine::max_coordinates() const {
  if (coordinates == Space::Cylinders) return max_lengths();
  return {joints[0].max, joints[1].max, joints[2].max};
}

Hydraulics joint_hydraulics(const std::array<JointLimits, 3>& joints) {
  Hydraulics hydraulics;
  // Without every acceleration limit a program has to give them (program `limits`).
  hydraulics.given = true;
  for (const Drive drive : drives) {
    const JointLimits& joint = joints[index(drive)];
    hydraulics.max_speed[index(drive)] = joint.max_speed;
    hydraulics.max_acceleration[index(drive)] = joint.max_acceleration;
    hydraulics.given = hydraulics.given && joint.max_acceleration > 0.0;
  }
  return hydraulics;
}

}  // namespace exmo
