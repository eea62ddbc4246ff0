#include "exmo/core/recording.hpp"

#include <fmt/format.h>

#include <cmath>

namespace exmo {

RecordingFault stroke_failure(const KinematicsResult& result, Space space, const Vec3& position) {
  const std::string column(name(result.drive));
  if (result.status != KinematicsStatus::CylinderOutOfRange) return {column, describe(result)};
  const std::string stroke =
      fmt::format("outside its stroke [{:.6f}, {:.6f}] m", result.low, result.high);
  if (space == Space::Joints) {
    return {column, fmt::format("{:.6f} rad needs a cylinder length of {:.6f} m, {}",
                                position[index(result.drive)], result.value, stroke)};
  }
  return {column, fmt::format("{:.6f} m is {}", result.value, stroke)};
}

std::optional<RecordingFault> next_sample_fault(const Recording& recording, double t,
                                                const Vec3& position, Space space,
                                                double sample_time, const Kinematics& kinematics) {
  const std::size_t k = recording.times.size();
  if (k > 0) {
    const double previous = recording.times.back();
    if (!(t > previous)) {
      return RecordingFault{
          "t", fmt::format("{:.6f} s is not after the previous row's {:.6f} s: the rows must be "
                           "sorted by time",
                           t, previous)};
    }
    const double expected = recording.times.front() + k * sample_time;
    if (!(std::abs(t - expected) <= recording_time_tolerance)) {
      return RecordingFault{
          "t", fmt::format("{:.6f} s is off the uniform sampling: expected {:.6f} s (the first "
                           "row's time + {} × the sample time {} s, within {} s)",
                           t, expected, k, sample_time, recording_time_tolerance)};
    }
  }
  Vec3 other;
  const KinematicsResult result = space == Space::Cylinders
                                      ? kinematics.joints_from_cylinders(position, other)
                                      : kinematics.cylinders_from_joints(position, other);
  if (!result.ok()) return stroke_failure(result, space, position);
  return std::nullopt;
}

}  // namespace exmo
