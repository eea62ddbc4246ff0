#include "exmo/core/kinematics.hpp"

#include <fmt/format.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace exmo {
namespace {

constexpr double two_pi = 2.0 * std::numbers::pi;
constexpr double inverse_two_pi = 1.0 / two_pi;
//! m; a length this close outside a stroke is rounding, not a violation.
constexpr double length_tolerance = 1e-9;
//! rad; the same for a joint machine's joint limits.
constexpr double angle_tolerance = 1e-9;
//! Samples of the bucket stroke used to check that the four-bar closes and is monotonic.
constexpr int linkage_check_samples = 201;

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
Vec2 perp(const Vec2& v) { return {-v.y(), v.x()}; }
Vec2 unit(double angle) { return {std::cos(angle), std::sin(angle)}; }
double angle_of(const Vec2& v) { return std::atan2(v.y(), v.x()); }
//! `v` turned by the rotation whose direction is `turn` (a product of complex numbers).
Vec2 rotate(const Vec2& turn, const Vec2& v) {
  return {turn.x() * v.x() - turn.y() * v.y(), turn.y() * v.x() + turn.x() * v.y()};
}
//! The direction of the opposite rotation.
Vec2 reverse(const Vec2& turn) { return {turn.x(), -turn.y()}; }
double side_sign(Assembly assembly) { return assembly == Assembly::Ccw ? 1.0 : -1.0; }
//! The representative of `angle` (mod 2π) nearest to `centre`.
double wrap_near(double angle, double centre) {
  return angle - two_pi * std::floor((angle - centre) * inverse_two_pi + 0.5);
}

//! Intersection of circle(c0, r0) and a circle of radius r1 centred `distance` from c0 in the
//! unit direction u, on the given side of the line c0 → c1 (+1 left, −1 right). False when the
//! circles do not meet.
bool intersect_circles(const Vec2& c0, double r0, double distance, const Vec2& u, double r1,
                       double side, Vec2& point) {
  if (distance <= 0.0) return false;
  const double along = (r0 * r0 - r1 * r1 + distance * distance) / (2.0 * distance);
  const double across_squared = r0 * r0 - along * along;
  if (across_squared < 0.0) return false;
  point = c0 + along * u + side * std::sqrt(across_squared) * perp(u);
  return true;
}

//! The same with the second circle's centre c1 given.
bool intersect_circles(const Vec2& c0, double r0, const Vec2& c1, double r1, double side,
                       Vec2& point) {
  const Vec2 d = c1 - c0;
  const double distance = d.norm();
  return intersect_circles(c0, r0, distance, d / distance, r1, side, point);
}

Mat3 diagonal(double a, double b, double c) {
  Mat3 m = Mat3::Zero();
  m(0, 0) = a;
  m(1, 1) = b;
  m(2, 2) = c;
  return m;
}

}  // namespace

std::string describe(const KinematicsResult& result) {
  switch (result.status) {
    case KinematicsStatus::Ok:
      return "ok";
    case KinematicsStatus::OutOfReach:
      return fmt::format(
          "out of reach: the bucket pin would be {:.6f} m from the boom foot, and boom and arm "
          "reach only [{:.6f}, {:.6f}] m",
          result.value, result.low, result.high);
    case KinematicsStatus::CylinderOutOfRange:
      return fmt::format("{} cylinder would be {:.6f} m, outside its stroke [{:.6f}, {:.6f}] m",
                         name(result.drive), result.value, result.low, result.high);
    case KinematicsStatus::JointOutOfRange:
      return fmt::format(
          "{} joint angle {:.6f} rad is outside [{:.6f}, {:.6f}] rad, the range its cylinder's "
          "stroke allows",
          name(result.drive), result.value, result.low, result.high);
    case KinematicsStatus::LinkageOpen:
      return fmt::format(
          "the bucket four-bar cannot close at bucket joint angle {:.6f} rad (its stroke allows "
          "[{:.6f}, {:.6f}] rad)",
          result.value, result.low, result.high);
    case KinematicsStatus::JointLimit:
      return fmt::format("{} joint angle {:.6f} rad is outside its limits [{:.6f}, {:.6f}] rad",
                         name(result.drive), result.value, result.low, result.high);
  }
  return "unknown kinematics status";
}

Kinematics::Kinematics(Machine machine) : machine_(std::move(machine)) {
  const Machine& m = machine_;
  if (joint_machine()) {
    bucket_pin_in_arm_ = Vec2(m.arm_length, 0.0);
    min_joints_ = m.min_coordinates();
    max_joints_ = m.max_coordinates();
    mid_joints_ = 0.5 * (min_joints_ + max_joints_);
    return;
  }
  const auto make_joint = [](const Vec2& base, const Vec2& rod, Assembly assembly,
                             const std::string& base_key, const std::string& rod_key) {
    if (base.norm() <= 0.0)
      throw MachineError(base_key, base_key + ": must not lie on the joint pin");
    if (rod.norm() <= 0.0) throw MachineError(rod_key, rod_key + ": must not lie on the joint pin");
    return TriangleJoint{base.norm(), rod.norm(), base.normalized(), rod.normalized(),
                         side_sign(assembly)};
  };
  boom_joint_ = make_joint(m.boom_cylinder_base, m.boom_cylinder_rod, m.assembly[0],
                           "base.boom_cylinder_base", "boom.boom_cylinder_rod");
  arm_joint_ = make_joint(m.arm_cylinder_base - Vec2(m.boom_length, 0.0), m.arm_cylinder_rod,
                          m.assembly[1], "boom.arm_cylinder_base", "arm.arm_cylinder_rod");
  bucket_pin_in_arm_ = Vec2(m.arm_length, 0.0);
  link_pin_norm_ = m.link_pin.norm();
  rocker_side_ = side_sign(m.assembly[2]);
  link_side_ = side_sign(m.assembly[3]);
  if (link_pin_norm_ <= 0.0) {
    throw MachineError("bucket.link_pin", "bucket.link_pin: must not lie on the bucket pin");
  }
  link_pin_direction_ = m.link_pin / link_pin_norm_;
  rocker_to_base_distance_ = (m.bucket_cylinder_base - m.rocker_pivot).norm();
  rocker_to_base_direction_ = (m.bucket_cylinder_base - m.rocker_pivot) / rocker_to_base_distance_;

  // Boom and arm: the triangle of the two pin vectors and the cylinder must exist at both stroke
  // ends (the angle is monotonic in the length in between).
  const std::array<const TriangleJoint*, 2> triangles{&boom_joint_, &arm_joint_};
  for (int i = 0; i < 2; ++i) {
    const TriangleJoint& joint = *triangles[i];
    const Cylinder& cylinder = m.cylinders[i];
    const double shortest = std::abs(joint.base_norm - joint.rod_norm);
    const double longest = joint.base_norm + joint.rod_norm;
    for (const auto& [length, end] : {std::pair{cylinder.min_length, "min_length"},
                                      std::pair{cylinder.max_length, "max_length"}}) {
      if (length <= shortest || length >= longest) {
        const std::string key = fmt::format("cylinders.{}.{}", name(drives[i]), end);
        throw MachineError(
            key, fmt::format("{}: {:.6f} m cannot assemble: the {} cylinder's pins can only be "
                             "({:.6f}, {:.6f}) m apart",
                             key, length, name(drives[i]), shortest, longest));
      }
    }
    const double at_min = angle_of(direction_from_length(joint, cylinder.min_length));
    const double at_max = angle_of(direction_from_length(joint, cylinder.max_length));
    min_joints_[i] = std::min(at_min, at_max);
    max_joints_[i] = std::max(at_min, at_max);
  }

  // Bucket: the four-bar must close over the whole stroke, and θ_bucket must be monotonic in
  // the cylinder length, or a set point would not name one bucket position.
  const Cylinder& bucket = m.cylinders[2];
  double previous = 0.0, first = 0.0, direction = 0.0;
  for (int i = 0; i < linkage_check_samples; ++i) {
    const double length = bucket.min_length +
                          (bucket.max_length - bucket.min_length) * i / (linkage_check_samples - 1);
    Vec2 rod_eye, link_pin;
    if (!bucket_forward(length, rod_eye, link_pin)) {
      throw MachineError(
          "cylinders.bucket",
          fmt::format("cylinders.bucket: the bucket four-bar cannot close at cylinder length "
                      "{:.6f} m (check linkage.rocker_length, linkage.link_length, "
                      "arm.rocker_pivot and bucket.link_pin)",
                      length));
    }
    double angle = angle_of(rotate(reverse(link_pin_direction_), link_pin - bucket_pin_in_arm_));
    if (i > 0) angle = wrap_near(angle, previous);
    if (i == 0) first = angle;
    if (i == 1) direction = angle > previous ? 1.0 : -1.0;
    if (i > 0 && (angle - previous) * direction <= 0.0) {
      throw MachineError(
          "cylinders.bucket",
          fmt::format("cylinders.bucket: the bucket angle turns back at cylinder length {:.6f} m: "
                      "the four-bar passes a dead point inside the stroke",
                      length));
    }
    previous = angle;
  }
  min_joints_[2] = std::min(first, previous);
  max_joints_[2] = std::max(first, previous);
  mid_joints_ = 0.5 * (min_joints_ + max_joints_);
}

Vec2 Kinematics::direction_from_length(const TriangleJoint& joint, double length) {
  // Law of cosines for the included angle γ at the joint, then θ = ∠base ± γ − ∠rod.
  const double cosine = std::clamp(
      (joint.base_norm * joint.base_norm + joint.rod_norm * joint.rod_norm - length * length) /
          (2.0 * joint.base_norm * joint.rod_norm),
      -1.0, 1.0);
  const Vec2 included(cosine, joint.sign * std::sqrt(1.0 - cosine * cosine));
  return rotate(rotate(joint.base_direction, included), reverse(joint.rod_direction));
}

bool Kinematics::length_from_direction(const TriangleJoint& joint, const Vec2& direction,
                                       double& length) {
  const Vec2 base = joint.base_norm * joint.base_direction;
  const Vec2 rod = joint.rod_norm * rotate(direction, joint.rod_direction);
  // The rod pin must be on the assembly's side of the base pin, seen from the joint.
  if (!(joint.sign * cross(base, rod) > 0.0)) return false;
  length = (base - rod).norm();
  return true;
}

bool Kinematics::bucket_forward(double length, Vec2& rod_eye, Vec2& link_pin) const {
  const Machine& m = machine_;
  return intersect_circles(m.rocker_pivot, m.rocker_length, rocker_to_base_distance_,
                           rocker_to_base_direction_, length, rocker_side_, rod_eye) &&
         intersect_circles(bucket_pin_in_arm_, link_pin_norm_, rod_eye, m.link_length, link_side_,
                           link_pin);
}

bool Kinematics::bucket_inverse(const Vec2& bucket_direction, Vec2& rod_eye, Vec2& link_pin) const {
  const Machine& m = machine_;
  link_pin = bucket_pin_in_arm_ + link_pin_norm_ * rotate(bucket_direction, link_pin_direction_);
  // H is on the rocker circle and the link circle; of the two crossings, the one built in is on
  // the assembly's side of J→G (rocker) with K on the assembly's side of P→H (link).
  const Vec2 rocker_to_link_pin = link_pin - m.rocker_pivot;
  const double distance = rocker_to_link_pin.norm();
  const Vec2 direction = rocker_to_link_pin / distance;
  for (const double side : {1.0, -1.0}) {
    Vec2 candidate;
    if (!intersect_circles(m.rocker_pivot, m.rocker_length, distance, direction, m.link_length,
                           side, candidate)) {
      return false;
    }
    const bool rocker_ok =
        cross(m.bucket_cylinder_base - m.rocker_pivot, candidate - m.rocker_pivot) * rocker_side_ >
        0.0;
    const bool link_ok =
        cross(candidate - bucket_pin_in_arm_, link_pin - bucket_pin_in_arm_) * link_side_ > 0.0;
    if (rocker_ok && link_ok) {
      rod_eye = candidate;
      return true;
    }
  }
  return false;
}

KinematicsResult Kinematics::check_coordinate(Drive drive, double length) const {
  if (joint_machine()) {
    const JointLimits& joint = machine_.joints[index(drive)];
    if (!(length >= joint.min - angle_tolerance && length <= joint.max + angle_tolerance)) {
      return {KinematicsStatus::JointLimit, drive, length, joint.min, joint.max};
    }
    return {};
  }
  const Cylinder& cylinder = machine_.cylinder(drive);
  if (!(length >= cylinder.min_length - length_tolerance &&
        length <= cylinder.max_length + length_tolerance)) {
    return {KinematicsStatus::CylinderOutOfRange, drive, length, cylinder.min_length,
            cylinder.max_length};
  }
  return {};
}

KinematicsResult Kinematics::joints_from_cylinders(const Vec3& lengths, Vec3& joints) const {
  ToolPose pose;
  return tool_from_cylinders(lengths, joints, pose);
}

KinematicsResult Kinematics::solve_forward(const Vec3& lengths, ForwardSolution& solution) const {
  for (const Drive drive : drives) {
    if (const KinematicsResult result = check_coordinate(drive, lengths[index(drive)]);
        !result.ok()) {
      return result;
    }
  }
  if (joint_machine()) {
    solution.joints = lengths;
    solution.boom = unit(lengths[0]);
    solution.arm = unit(lengths[1]);
    solution.bucket = unit(lengths[2]);
    return {};
  }
  const Vec3 clamped = lengths.cwiseMax(machine_.min_lengths()).cwiseMin(machine_.max_lengths());
  if (!bucket_forward(clamped[2], solution.rod_eye, solution.link_pin)) {
    return {KinematicsStatus::LinkageOpen, Drive::Bucket, clamped[2],
            machine_.cylinders[2].min_length, machine_.cylinders[2].max_length};
  }
  solution.boom = direction_from_length(boom_joint_, clamped[0]);
  solution.arm = direction_from_length(arm_joint_, clamped[1]);
  solution.bucket =
      rotate(reverse(link_pin_direction_), solution.link_pin - bucket_pin_in_arm_) / link_pin_norm_;
  solution.joints = {wrap_near(angle_of(solution.boom), mid_joints_[0]),
                     wrap_near(angle_of(solution.arm), mid_joints_[1]),
                     wrap_near(angle_of(solution.bucket), mid_joints_[2])};
  return {};
}

KinematicsResult Kinematics::tool_from_cylinders(const Vec3& lengths, Vec3& joints,
                                                 ToolPose& pose) const {
  ForwardSolution solution;
  if (const KinematicsResult result = solve_forward(lengths, solution); !result.ok()) {
    return result;
  }
  joints = solution.joints;
  const Vec2 arm_direction = rotate(solution.boom, solution.arm);
  const Vec2 tip = machine_.boom_length * solution.boom + machine_.arm_length * arm_direction +
                   machine_.bucket_length * rotate(arm_direction, solution.bucket);
  pose = {tip.x(), tip.y(), joints.sum()};
  return {};
}

KinematicsResult Kinematics::lengths_from_directions(const Vec3& joints, const Vec2& boom_direction,
                                                     const Vec2& arm_direction,
                                                     const Vec2& bucket_direction, Vec3& lengths,
                                                     Vec2& rod_eye, Vec2& link_pin) const {
  if (joint_machine()) {
    lengths = joints;
    for (const Drive drive : drives) {
      if (const KinematicsResult result = check_coordinate(drive, joints[index(drive)]);
          !result.ok()) {
        return result;
      }
    }
    return {};
  }
  if (!length_from_direction(boom_joint_, boom_direction, lengths[0])) {
    return {KinematicsStatus::JointOutOfRange, Drive::Boom, joints[0], min_joints_[0],
            max_joints_[0]};
  }
  if (!length_from_direction(arm_joint_, arm_direction, lengths[1])) {
    return {KinematicsStatus::JointOutOfRange, Drive::Arm, joints[1], min_joints_[1],
            max_joints_[1]};
  }
  if (!bucket_inverse(bucket_direction, rod_eye, link_pin)) {
    return {KinematicsStatus::LinkageOpen, Drive::Bucket, joints[2], min_joints_[2],
            max_joints_[2]};
  }
  lengths[2] = (rod_eye - machine_.bucket_cylinder_base).norm();
  for (const Drive drive : drives) {
    if (const KinematicsResult result = check_coordinate(drive, lengths[index(drive)]);
        !result.ok()) {
      return result;
    }
  }
  return {};
}

KinematicsResult Kinematics::cylinders_from_joints(const Vec3& joints, Vec3& lengths) const {
  Vec2 rod_eye, link_pin;
  return lengths_from_directions(joints, unit(joints[0]), unit(joints[1]), unit(joints[2]), lengths,
                                 rod_eye, link_pin);
}

KinematicsResult Kinematics::state_from_joints(const Vec3& joints, LinkageState& state) const {
  const Vec2 boom_turn = unit(joints[0]), arm_turn = unit(joints[1]), bucket_turn = unit(joints[2]);
  Vec2 rod_eye, link_pin;
  if (const KinematicsResult result = lengths_from_directions(
          joints, boom_turn, arm_turn, bucket_turn, state.lengths, rod_eye, link_pin);
      !result.ok()) {
    return result;
  }
  state.joints = joints;
  complete_state(boom_turn, arm_turn, bucket_turn, rod_eye, link_pin, state);
  return {};
}

KinematicsResult Kinematics::state_from_cylinders(const Vec3& lengths, LinkageState& state) const {
  ForwardSolution solution;
  if (const KinematicsResult result = solve_forward(lengths, solution); !result.ok()) {
    return result;
  }
  state.joints = solution.joints;
  state.lengths = lengths;
  complete_state(solution.boom, solution.arm, solution.bucket, solution.rod_eye, solution.link_pin,
                 state);
  return {};
}

void Kinematics::complete_state(const Vec2& boom_direction, const Vec2& arm_direction,
                                const Vec2& bucket_direction, const Vec2& rod_eye,
                                const Vec2& link_pin, LinkageState& state) const {
  if (joint_machine()) {
    state.length_rates.setOnes();
    state.length_curvatures.setZero();
  } else {
    // Boom and arm rates from the pin vectors (see cylinder_jacobian and
    // cylinder_second_derivatives), the bucket's from the four-bar's loops.
    const std::array<const TriangleJoint*, 2> triangles{&boom_joint_, &arm_joint_};
    const std::array<const Vec2*, 2> directions{&boom_direction, &arm_direction};
    for (int i = 0; i < 2; ++i) {
      const TriangleJoint& joint = *triangles[i];
      const Vec2 base = joint.base_norm * joint.base_direction;
      const Vec2 rod = joint.rod_norm * rotate(*directions[i], joint.rod_direction);
      const double length = (base - rod).norm();
      const double rate = cross(base, rod) / length;
      state.length_rates[i] = rate;
      state.length_curvatures[i] = (base.dot(rod) - rate * rate) / length;
    }
    bucket_rates(rod_eye, link_pin, state.length_rates[2], state.length_curvatures[2]);
  }
  // The tool: each link's direction is the product of the turns before it.
  const Vec2 arm_absolute = rotate(boom_direction, arm_direction);
  const Vec2 bucket_absolute = rotate(arm_absolute, bucket_direction);
  const Vec2 arm_pin = machine_.boom_length * boom_direction;
  const Vec2 bucket_pin = arm_pin + machine_.arm_length * arm_absolute;
  const Vec2 tip = bucket_pin + machine_.bucket_length * bucket_absolute;
  state.tool = {tip.x(), tip.y(), state.joints.sum()};
  state.tool_jacobian.block<2, 1>(0, 0) = perp(tip);
  state.tool_jacobian.block<2, 1>(0, 1) = perp(tip - arm_pin);
  state.tool_jacobian.block<2, 1>(0, 2) = perp(tip - bucket_pin);
  state.tool_jacobian.row(2).setOnes();
}

ToolPose Kinematics::tool_from_joints(const Vec3& joints) const {
  const Vec2 boom = unit(joints[0]);
  const Vec2 arm = rotate(boom, unit(joints[1]));
  const Vec2 bucket = rotate(arm, unit(joints[2]));
  const Vec2 tip =
      machine_.boom_length * boom + machine_.arm_length * arm + machine_.bucket_length * bucket;
  return {tip.x(), tip.y(), joints[0] + joints[1] + joints[2]};
}

KinematicsResult Kinematics::solve_elbow(const ToolPose& pose, const Vec2& heading,
                                         const Vec2& bucket_pin, double elbow_sign, Vec3* joints,
                                         Vec3& lengths) const {
  // Two-link solve for the bucket pin: cos θ_arm by the law of cosines; then the boom direction
  // is the pin's direction turned back by the arm's contribution k = (l_b + l_a cos θ_a, l_a sin
  // θ_a).
  const double boom = machine_.boom_length, arm = machine_.arm_length;
  const double distance_squared = bucket_pin.squaredNorm();
  const double cosine =
      std::clamp((distance_squared - boom * boom - arm * arm) / (2.0 * boom * arm), -1.0, 1.0);
  const Vec2 arm_turn(cosine, elbow_sign * std::sqrt(1.0 - cosine * cosine));
  const Vec2 reach(boom + arm * arm_turn.x(), arm * arm_turn.y());
  const Vec2 boom_turn = rotate(bucket_pin, reverse(reach)) / distance_squared;
  const Vec2 bucket_turn = rotate(heading, reverse(rotate(boom_turn, arm_turn)));
  const auto angles = [&] {
    const double boom_angle = wrap_near(angle_of(boom_turn), mid_joints_[0]);
    const double arm_angle = wrap_near(angle_of(arm_turn), mid_joints_[1]);
    return Vec3(boom_angle, arm_angle,
                wrap_near(pose.phi - boom_angle - arm_angle, mid_joints_[2]));
  };
  // The lengths need no angle on a cylinder machine: without `joints` the two atan2 are paid only
  // to name the angle of a failure.
  const bool named = joints != nullptr || joint_machine();
  const Vec3 solved = named ? angles() : Vec3::Zero();
  Vec2 rod_eye, link_pin;
  KinematicsResult result =
      lengths_from_directions(solved, boom_turn, arm_turn, bucket_turn, lengths, rod_eye, link_pin);
  if (!named && (result.status == KinematicsStatus::JointOutOfRange ||
                 result.status == KinematicsStatus::LinkageOpen)) {
    result.value = angles()[index(result.drive)];
  }
  if (joints != nullptr) *joints = solved;
  return result;
}

KinematicsResult Kinematics::solve_tool(const ToolPose& pose, Vec3* joints, Vec3& lengths) const {
  const Vec2 heading = unit(pose.phi);
  const Vec2 bucket_pin = Vec2(pose.x, pose.y) - machine_.bucket_length * heading;
  const double distance = bucket_pin.norm();
  const double nearest = std::abs(machine_.boom_length - machine_.arm_length);
  const double farthest = machine_.boom_length + machine_.arm_length;
  if (!(distance >= nearest && distance <= farthest && distance > 0.0)) {
    return {KinematicsStatus::OutOfReach, Drive::Arm, distance, nearest, farthest};
  }
  // Of the two elbows, try first the one on the side where the arm's stroke mostly lies.
  const double preferred = mid_joints_[1] > 0.0 ? 1.0 : -1.0;
  const KinematicsResult first = solve_elbow(pose, heading, bucket_pin, preferred, joints, lengths);
  if (first.ok()) return first;
  if (solve_elbow(pose, heading, bucket_pin, -preferred, joints, lengths).ok()) return {};
  return first;
}

KinematicsResult Kinematics::joints_from_tool(const ToolPose& pose, Vec3& joints) const {
  Vec3 lengths;
  return solve_tool(pose, &joints, lengths);
}

KinematicsResult Kinematics::cylinders_from_tool(const ToolPose& pose, Vec3& lengths) const {
  return solve_tool(pose, nullptr, lengths);
}

void Kinematics::bucket_rates(const Vec2& rod_eye, const Vec2& link_pin, double& first,
                              double& second) const {
  // Turn the bucket at unit rate: K̇ = ⊥(K − P), K̈ = −(K − P). H stays on the rocker circle,
  // (H − J)·Ḣ = 0, and on the link circle, (H − K)·(Ḣ − K̇) = 0; differentiating once more gives
  // (H − J)·Ḧ = −|Ḣ|² and (H − K)·Ḧ = (H − K)·K̈ − |Ḣ − K̇|². Then L² = |H − G|² gives
  // L̇ = (H − G)·Ḣ / L and L̈ = (|Ḣ|² + (H − G)·Ḧ − L̇²) / L.
  const Vec2 crank = link_pin - bucket_pin_in_arm_;
  const Vec2 link_pin_rate = perp(crank);
  const Vec2 link_pin_acceleration = -crank;
  Eigen::Matrix2d constraints;
  constraints.row(0) = (rod_eye - machine_.rocker_pivot).transpose();
  constraints.row(1) = (rod_eye - link_pin).transpose();
  const Eigen::Matrix2d inverse = constraints.inverse();
  const Vec2 rod_eye_rate = inverse * Vec2(0.0, (rod_eye - link_pin).dot(link_pin_rate));
  const Vec2 relative_rate = rod_eye_rate - link_pin_rate;
  const Vec2 rod_eye_acceleration =
      inverse * Vec2(-rod_eye_rate.squaredNorm(),
                     (rod_eye - link_pin).dot(link_pin_acceleration) - relative_rate.squaredNorm());
  const Vec2 cylinder = rod_eye - machine_.bucket_cylinder_base;
  const double length = cylinder.norm();
  first = cylinder.dot(rod_eye_rate) / length;
  second =
      (rod_eye_rate.squaredNorm() + cylinder.dot(rod_eye_acceleration) - first * first) / length;
}

Mat3 Kinematics::cylinder_jacobian(const Vec3& joints) const {
  if (joint_machine()) return Mat3::Identity();
  // Boom and arm: L² = a² + b² − 2ab·cos γ with γ = ±(θ + const), so dL/dθ = ±ab·sin γ / L,
  // and ab·sin γ = ±(base × rod).
  const auto triangle_rate = [](const TriangleJoint& joint, double angle) {
    const Vec2 base = joint.base_norm * joint.base_direction;
    const Vec2 rod = joint.rod_norm * rotate(unit(angle), joint.rod_direction);
    return cross(base, rod) / (base - rod).norm();
  };
  double bucket_first = 0.0, bucket_second = 0.0;
  Vec2 rod_eye, link_pin;
  if (bucket_inverse(unit(joints[2]), rod_eye, link_pin)) {
    bucket_rates(rod_eye, link_pin, bucket_first, bucket_second);
  }
  return diagonal(triangle_rate(boom_joint_, joints[0]), triangle_rate(arm_joint_, joints[1]),
                  bucket_first);
}

Vec3 Kinematics::cylinder_second_derivatives(const Vec3& joints) const {
  if (joint_machine()) return Vec3::Zero();
  // Boom and arm: d²(L²)/dθ² = 2·base·rod, so L'' = (base·rod − L'²) / L.
  const auto triangle_curvature = [](const TriangleJoint& joint, double angle) {
    const Vec2 base = joint.base_norm * joint.base_direction;
    const Vec2 rod = joint.rod_norm * rotate(unit(angle), joint.rod_direction);
    const double length = (base - rod).norm();
    const double rate = cross(base, rod) / length;
    return (base.dot(rod) - rate * rate) / length;
  };
  double bucket_first = 0.0, bucket_second = 0.0;
  Vec2 rod_eye, link_pin;
  if (bucket_inverse(unit(joints[2]), rod_eye, link_pin)) {
    bucket_rates(rod_eye, link_pin, bucket_first, bucket_second);
  }
  return {triangle_curvature(boom_joint_, joints[0]), triangle_curvature(arm_joint_, joints[1]),
          bucket_second};
}

Mat3 Kinematics::joint_jacobian(const Vec3& joints) const {
  const Mat3 forward = cylinder_jacobian(joints);
  return diagonal(1.0 / forward(0, 0), 1.0 / forward(1, 1), 1.0 / forward(2, 2));
}

Mat3 Kinematics::tool_jacobian(const Vec3& joints) const {
  // A planar 3R chain: turning joint i moves the tip as ⊥(tip − pin_i), and φ at unit rate.
  const double arm_direction = joints[0] + joints[1];
  const Vec2 arm_pin = machine_.boom_length * unit(joints[0]);
  const Vec2 bucket_pin = arm_pin + machine_.arm_length * unit(arm_direction);
  const Vec2 tip = bucket_pin + machine_.bucket_length * unit(arm_direction + joints[2]);
  Mat3 jacobian;
  jacobian.block<2, 1>(0, 0) = perp(tip);
  jacobian.block<2, 1>(0, 1) = perp(tip - arm_pin);
  jacobian.block<2, 1>(0, 2) = perp(tip - bucket_pin);
  jacobian.row(2).setOnes();
  return jacobian;
}

Vec3 Kinematics::tool_acceleration_bias(const Vec3& joints, const Vec3& joint_rates) const {
  // Each link vector r turns at the absolute rate Ω of its body: −Ω²·r per link.
  const double boom_rate = joint_rates[0];
  const double arm_rate = boom_rate + joint_rates[1];
  const double bucket_rate = arm_rate + joint_rates[2];
  const Vec2 boom = machine_.boom_length * unit(joints[0]);
  const Vec2 arm = machine_.arm_length * unit(joints[0] + joints[1]);
  const Vec2 bucket = machine_.bucket_length * unit(joints[0] + joints[1] + joints[2]);
  const Vec2 centripetal = -(boom_rate * boom_rate * boom + arm_rate * arm_rate * arm +
                             bucket_rate * bucket_rate * bucket);
  return {centripetal.x(), centripetal.y(), 0.0};
}

KinematicsResult Kinematics::fixture_points(const Vec3& joints, FixturePoints& points) const {
  Vec3 lengths;
  if (const KinematicsResult result = cylinders_from_joints(joints, lengths); !result.ok()) {
    return result;
  }
  const Machine& m = machine_;
  const Eigen::Rotation2Dd boom_rotation(joints[0]);
  const Eigen::Rotation2Dd arm_rotation(joints[0] + joints[1]);
  const Eigen::Rotation2Dd bucket_rotation(joints[0] + joints[1] + joints[2]);
  // A joint machine has no cylinders or four-bar: their points sit on the joint pins.
  Vec2 rod_eye = bucket_pin_in_arm_, link_pin = bucket_pin_in_arm_;
  if (!joint_machine()) bucket_inverse(unit(joints[2]), rod_eye, link_pin);
  points.boom_foot = Vec2::Zero();
  points.arm_pin = boom_rotation * Vec2(m.boom_length, 0.0);
  points.bucket_pin = points.arm_pin + arm_rotation * bucket_pin_in_arm_;
  points.tip = points.bucket_pin + bucket_rotation * Vec2(m.bucket_length, 0.0);
  points.boom_cylinder_base = m.boom_cylinder_base;
  points.boom_cylinder_rod = boom_rotation * m.boom_cylinder_rod;
  points.arm_cylinder_base = boom_rotation * m.arm_cylinder_base;
  points.arm_cylinder_rod = points.arm_pin + arm_rotation * m.arm_cylinder_rod;
  points.bucket_cylinder_base = points.arm_pin + arm_rotation * m.bucket_cylinder_base;
  points.rocker_pivot = points.arm_pin + arm_rotation * m.rocker_pivot;
  points.rod_eye = points.arm_pin + arm_rotation * rod_eye;
  points.link_pin = points.arm_pin + arm_rotation * link_pin;
  return {};
}

std::vector<AngleInterval> Kinematics::bucket_angle_intervals(double x, double y) const {
  constexpr int samples = 720;
  //! rad; boundaries are bisected to this, well above the rounding of shifting them by 2π.
  constexpr double boundary_tolerance = 1e-10;
  const auto reachable = [&](double phi) {
    Vec3 joints;
    return joints_from_tool({x, y, phi}, joints).ok();
  };
  const auto angle_at = [](int i) { return -std::numbers::pi + two_pi * i / samples; };
  std::array<bool, samples> feasible{};
  int unreachable_sample = -1;
  for (int i = 0; i < samples; ++i) {
    feasible[i] = reachable(angle_at(i));
    if (!feasible[i]) unreachable_sample = i;
  }
  if (unreachable_sample < 0) return {{-std::numbers::pi, std::numbers::pi}};
  // Bisect between a reachable and an unreachable angle down to the boundary.
  const auto boundary = [&](double inside, double outside) {
    while (std::abs(outside - inside) > boundary_tolerance) {
      const double middle = 0.5 * (inside + outside);
      (reachable(middle) ? inside : outside) = middle;
    }
    return inside;
  };
  std::vector<AngleInterval> intervals;
  // Walk once round the circle starting just after an unreachable sample, so no run is split.
  double low = 0.0;
  for (int step = 1; step <= samples; ++step) {
    const int i = (unreachable_sample + step) % samples;
    const int before = (i + samples - 1) % samples;
    // Unwrapped angles keep each interval increasing across ±π.
    const double angle = angle_at(unreachable_sample) + two_pi * step / samples;
    const double previous = angle - two_pi / samples;
    if (feasible[i] && !feasible[before]) low = boundary(angle, previous);
    if (!feasible[i] && feasible[before]) {
      const double high = boundary(previous, angle);
      const double shift = two_pi * std::floor((low + std::numbers::pi) / two_pi);
      intervals.push_back({low - shift, high - shift});
    }
  }
  std::sort(intervals.begin(), intervals.end(),
            [](const AngleInterval& a, const AngleInterval& b) { return a.low < b.low; });
  return intervals;
}

WorkspaceSummary Kinematics::summarize_workspace(int samples_per_cylinder) const {
  WorkspaceSummary summary{0.0,
                           -std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity(),
                           std::numeric_limits<double>::infinity(),
                           -std::numeric_limits<double>::infinity()};
  const Vec3 low = machine_.min_coordinates(), span = machine_.max_coordinates() - low;
  const double steps = std::max(1, samples_per_cylinder - 1);
  for (int i = 0; i < samples_per_cylinder; ++i) {
    for (int j = 0; j < samples_per_cylinder; ++j) {
      for (int k = 0; k < samples_per_cylinder; ++k) {
        const Vec3 lengths = low + span.cwiseProduct(Vec3(i, j, k) / steps);
        Vec3 joints;
        if (!joints_from_cylinders(lengths, joints).ok()) continue;
        const ToolPose pose = tool_from_joints(joints);
        summary.max_reach = std::max(summary.max_reach, std::hypot(pose.x, pose.y));
        summary.max_x = std::max(summary.max_x, pose.x);
        summary.min_y = std::min(summary.min_y, pose.y);
        summary.max_y = std::max(summary.max_y, pose.y);
        summary.min_phi = std::min(summary.min_phi, pose.phi);
        summary.max_phi = std::max(summary.max_phi, pose.phi);
      }
    }
  }
  return summary;
}

}  // namespace exmo
