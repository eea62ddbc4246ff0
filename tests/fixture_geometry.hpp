// The guarded parts of the fixture at joint angles θ, written out for the tests from the link
// lengths alone, as a reference independent of exmo's fences code (docs/fences.md).
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "exmo/exmo.hpp"

namespace {

using exmo::Vec2;
using exmo::Vec3;

// The pins chained by cos/sin of the summed angles, the bucket's triangle of its pin, link pin
// and teeth.
struct Pose {
  Vec2 foot{0.0, 0.0}, arm_pin, bucket_pin, teeth;
  std::vector<Vec2> bucket;
};

Pose pose(const exmo::Machine& m, const Vec3& q) {
  Pose p;
  const double a1 = q[0], a2 = q[0] + q[1], a3 = q[0] + q[1] + q[2];
  p.arm_pin = m.boom_length * Vec2(std::cos(a1), std::sin(a1));
  p.bucket_pin = p.arm_pin + m.arm_length * Vec2(std::cos(a2), std::sin(a2));
  p.teeth = p.bucket_pin + m.bucket_length * Vec2(std::cos(a3), std::sin(a3));
  const Vec2 link =
      p.bucket_pin + Vec2(std::cos(a3) * m.link_pin.x() - std::sin(a3) * m.link_pin.y(),
                          std::sin(a3) * m.link_pin.x() + std::cos(a3) * m.link_pin.y());
  p.bucket = {p.bucket_pin, link, p.teeth};
  return p;
}

// The points whose extremes bound a part against a half-plane: a segment's or an outline's
// vertices. The boom is bounded by its arm pin: its foot does not move (and a fence that the foot
// is beyond guards the boom by its arm pin alone).
std::vector<Vec2> points_of(const Pose& p, const std::string& part) {
  if (part == "teeth") return {p.teeth};
  if (part == "bucket_pin") return {p.bucket_pin};
  if (part == "arm_pin" || part == "boom") return {p.arm_pin};
  if (part == "arm") return {p.arm_pin, p.bucket_pin};
  return p.bucket;
}

// How far along the fence's outward direction a point is: y for a ceiling, −y for a floor, x for
// a front wall, −x for a cab wall.
double outward(const std::string& type, const Vec2& point) {
  if (type == "ceiling") return point.y();
  if (type == "floor") return -point.y();
  if (type == "front_wall") return point.x();
  return -point.x();
}

}  // namespace
