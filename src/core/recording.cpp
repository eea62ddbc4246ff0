#include "exmo/core/recording.hpp"

#include <fmt/format.h>

#include <algorithm>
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

int clamp_to_strokes(std::vector<Vec3>& positions, Space space, const Machine& machine) {
  if (space != Space::Cylinders) return 0;
  const Vec3 low = machine.min_lengths(), high = machine.max_lengths();
  int clamped = 0;
  for (Vec3& position : positions) {
    const Vec3 read = position;
    for (int i = 0; i < 3; ++i) {
      if (read[i] < low[i] && read[i] >= low[i] - end_stop_noise) position[i] = low[i];
      if (read[i] > high[i] && read[i] <= high[i] + end_stop_noise) position[i] = high[i];
    }
    clamped += position != read ? 1 : 0;
  }
  return clamped;
}

std::optional<RecordingFault> next_sample_fault(const Recording& recording, double t,
                                                const Vec3& position, Space space,
                                                const Kinematics& kinematics) {
  if (!recording.times.empty() && !(t > recording.times.back())) {
    return RecordingFault{
        "t", fmt::format("{:.6f} s is not after the previous row's {:.6f} s: the rows must be "
                         "sorted by time",
                         t, recording.times.back())};
  }
  std::vector<Vec3> clamped{position};
  clamp_to_strokes(clamped, space, kinematics.machine());
  Vec3 other;
  const KinematicsResult result = space == Space::Cylinders
                                      ? kinematics.joints_from_cylinders(clamped[0], other)
                                      : kinematics.cylinders_from_joints(clamped[0], other);
  if (!result.ok()) return stroke_failure(result, space, position);
  return std::nullopt;
}

std::optional<RecordingGap> recording_gap(const std::vector<double>& times) {
  if (times.size() < 3) return std::nullopt;
  std::vector<double> intervals(times.size() - 1);
  for (std::size_t k = 1; k < times.size(); ++k) intervals[k - 1] = times[k] - times[k - 1];
  std::vector<double> sorted = intervals;
  const auto middle = sorted.begin() + static_cast<std::ptrdiff_t>(sorted.size() / 2);
  std::nth_element(sorted.begin(), middle, sorted.end());
  const double median = *middle;
  for (std::size_t k = 0; k < intervals.size(); ++k) {
    if (intervals[k] > recording_gap_ratio * median) {
      return RecordingGap{
          k + 1, fmt::format("a gap of {:.6f} s after the previous row's {:.6f} s, more than {} × "
                             "the recording's median interval {:.6f} s",
                             intervals[k], times[k], recording_gap_ratio, median)};
    }
  }
  return std::nullopt;
}

bool on_sampling_grid(const std::vector<double>& times, double sample_time) {
  for (std::size_t k = 0; k < times.size(); ++k) {
    const double expected = times.front() + static_cast<double>(k) * sample_time;
    if (!(std::abs(times[k] - expected) <= recording_time_tolerance)) return false;
  }
  return true;
}

Recording resample(const Recording& recording, double sample_time) {
  if (on_sampling_grid(recording.times, sample_time)) return recording;
  const std::vector<double>& t = recording.times;
  const std::vector<Vec3>& q = recording.positions;
  const std::size_t n = t.size();
  // The natural spline's second derivatives m (m₀ = mₙ₋₁ = 0) by the tridiagonal system
  // hₖ₋₁mₖ₋₁ + 2(hₖ₋₁ + hₖ)mₖ + hₖmₖ₊₁ = 6(Δₖ − Δₖ₋₁), solved by elimination.
  std::vector<Vec3> m(n, Vec3::Zero());
  std::vector<double> diagonal(n, 1.0);
  std::vector<Vec3> right(n, Vec3::Zero());
  for (std::size_t k = 1; k + 1 < n; ++k) {
    const double before = t[k] - t[k - 1], after = t[k + 1] - t[k];
    const Vec3 slope_change = (q[k + 1] - q[k]) / after - (q[k] - q[k - 1]) / before;
    diagonal[k] = 2.0 * (before + after);
    right[k] = 6.0 * slope_change;
    if (k > 1) {
      const double factor = before / diagonal[k - 1];
      diagonal[k] -= factor * before;
      right[k] -= factor * right[k - 1];
    }
  }
  for (std::size_t k = n - 2; k >= 1; --k) {
    m[k] = (right[k] - (t[k + 1] - t[k]) * m[k + 1]) / diagonal[k];
  }
  Recording out;
  const auto rows = static_cast<std::size_t>(std::floor(
                        (t.back() - t.front() + recording_time_tolerance) / sample_time)) +
                    1;
  out.times.reserve(rows);
  out.positions.reserve(rows);
  std::size_t segment = 0;
  for (std::size_t k = 0; k < rows; ++k) {
    const double time = std::min(t.front() + static_cast<double>(k) * sample_time, t.back());
    while (segment + 2 < n && time > t[segment + 1]) ++segment;
    const double h = t[segment + 1] - t[segment];
    const double a = (t[segment + 1] - time) / h, b = 1.0 - a;
    out.times.push_back(t.front() + static_cast<double>(k) * sample_time);
    out.positions.push_back(a * q[segment] + b * q[segment + 1] +
                            ((a * a * a - a) * m[segment] + (b * b * b - b) * m[segment + 1]) *
                                (h * h / 6.0));
  }
  return out;
}

}  // namespace exmo
