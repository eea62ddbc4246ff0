// PTP2's online stepper (timing/online_stepper.hpp): the paper's 4.1 real-time law, one
// sampling period per step() with no allocation.
#include "exmo/core/timing/online_stepper.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace exmo {
namespace {

constexpr double infinity = std::numeric_limits<double>::infinity();

}  // namespace

namespace {

//! The length of s before a corner passed at ṡ = `exit` over which the online stepper's straight
//! piece holds its speed instead of braking (0 before a stop): two periods at the exit speed and
//! one period's change of speed, more than the step that finishes the braking can carry.
double final_stretch(double exit, double sddot, double sample_time) {
  if (exit == 0.0) return 0.0;
  return (2.0 * exit + sddot * sample_time) * sample_time;
}

}  // namespace

OnlineStepper::OnlineStepper(const CylinderLimits& limits, double sample_time)
    : limits_(limits), sample_time_(sample_time) {}

std::string_view name(StepperResult result) {
  switch (result) {
    case StepperResult::Working:
      return "working";
    case StepperResult::Finished:
      return "finished";
    case StepperResult::NoNodes:
      return "no_nodes";
    case StepperResult::TooManyNodes:
      return "too_many_nodes";
    case StepperResult::CurrentNotFinite:
      return "current_not_finite";
    case StepperResult::NodeNotFinite:
      return "node_not_finite";
    case StepperResult::SampleTimeNotPositive:
      return "sample_time_not_positive";
    case StepperResult::SpeedLimitNotPositive:
      return "speed_limit_not_positive";
    case StepperResult::AccelerationLimitNotPositive:
      return "acceleration_limit_not_positive";
    case StepperResult::NodeToleranceNotValid:
      return "node_tolerance_not_valid";
    case StepperResult::NotStarted:
      return "not_started";
  }
  return "unknown";
}

std::string_view describe(StepperResult result) {
  switch (result) {
    case StepperResult::Working:
      return "the motion goes on";
    case StepperResult::Finished:
      return "the last nodal point is reached at rest";
    case StepperResult::NoNodes:
      return "no nodal point to move to";
    case StepperResult::TooManyNodes:
      return "more nodal points than the stepper holds";
    case StepperResult::CurrentNotFinite:
      return "the present cylinder lengths are not finite";
    case StepperResult::NodeNotFinite:
      return "a nodal point is not finite";
    case StepperResult::SampleTimeNotPositive:
      return "the sample time is not positive";
    case StepperResult::SpeedLimitNotPositive:
      return "a cylinder's speed limit is not positive";
    case StepperResult::AccelerationLimitNotPositive:
      return "a cylinder's acceleration limit is not positive";
    case StepperResult::NodeToleranceNotValid:
      return "the node tolerance is negative or not finite";
    case StepperResult::NotStarted:
      return "no motion was started";
  }
  return "unknown stepper result";
}

StepperResult OnlineStepper::check(const Vec3& current, std::span<const Vec3> nodes,
                                   double node_tolerance) const {
  if (!(sample_time_ > 0.0)) return StepperResult::SampleTimeNotPositive;
  if (!(limits_.max_speed.array() > 0.0).all()) return StepperResult::SpeedLimitNotPositive;
  if (!(limits_.max_acceleration.array() > 0.0).all()) {
    return StepperResult::AccelerationLimitNotPositive;
  }
  if (!(node_tolerance >= 0.0 && std::isfinite(node_tolerance))) {
    return StepperResult::NodeToleranceNotValid;
  }
  if (nodes.empty()) return StepperResult::NoNodes;
  if (static_cast<int>(nodes.size()) > max_nodes - 1) return StepperResult::TooManyNodes;
  if (!current.allFinite()) return StepperResult::CurrentNotFinite;
  if (!std::all_of(nodes.begin(), nodes.end(), [](const Vec3& node) { return node.allFinite(); })) {
    return StepperResult::NodeNotFinite;
  }
  return StepperResult::Working;
}

StepperResult OnlineStepper::start(const Vec3& current, std::span<const Vec3> nodes,
                                   double node_tolerance) {
  // A refused motion leaves none behind: step() then reports NotStarted and moves nothing.
  finished_ = true;
  node_count_ = 0;
  if (const StepperResult refused = check(current, nodes, node_tolerance); failed(refused)) {
    return refused;
  }
  // The present position is the first nodal point; repeated points are skipped (no motion).
  nodes_[node_count_++] = current;
  for (const Vec3& node : nodes) {
    if (node != nodes_[node_count_ - 1]) nodes_[node_count_++] = node;
  }
  segment_index_ = 0;
  s_ = 0.0;
  sdot_ = 0.0;
  finished_ = node_count_ < 2;
  if (finished_) return StepperResult::Finished;

  const int last = node_count_ - 1;
  for (int k = 0; k < last; ++k) caps_[k] = straight_caps(nodes_[k + 1] - nodes_[k], limits_);
  half_width_[0] = half_width_[last] = 0.0;
  for (int k = 1; k < last; ++k) {
    half_width_[k] = node_tolerance > 0.0
                         ? corner_half_width(nodes_[k] - nodes_[k - 1], nodes_[k + 1] - nodes_[k],
                                             node_tolerance)
                         : 0.0;
  }
  // The look-ahead, backwards from the last node at rest: each corner is passed at constant ṡ,
  // no faster than its bend allows (L''·ṡ² within the share of the acceleration limits) nor
  // than the segment after it can still brake from for the next corner.
  corner_speed_[last] = 0.0;
  for (int k = last - 1; k >= 1; --k) {
    const double straight = std::max(0.0, 1.0 - half_width_[k] - half_width_[k + 1]);
    const double exit = corner_speed_[k + 1];
    // The braking after the piece's first step must still reach the exit speed before the
    // piece's last stretch (step()): the step that enters the piece may travel a whole period at
    // v, so v² + 2a·v·Ts ≤ exit² + 2a·(straight − stretch). Entering at the exit speed is safe.
    const double a = caps_[k].max_sddot, ts = sample_time_;
    const double room = std::max(0.0, straight - final_stretch(exit, a, ts));
    const double reachable = std::min(
        caps_[k].max_sdot,
        std::max(exit, -a * ts + std::sqrt(a * a * ts * ts + exit * exit + 2.0 * a * room)));
    corner_speed_[k] = 0.0;
    corner_sddot_[k] = 0.0;
    if (half_width_[k] == 0.0) continue;
    const Vec3 incoming = nodes_[k] - nodes_[k - 1], outgoing = nodes_[k + 1] - nodes_[k];
    const Vec3 bend = (outgoing - incoming) / (2.0 * half_width_[k]);
    double speed = std::min({reachable, caps_[k - 1].max_sdot, caps_[k].max_sdot});
    for (int i = 0; i < 3; ++i) {
      if (bend[i] != 0.0) {
        speed = std::min(speed, std::sqrt(corner_acceleration_share * limits_.max_acceleration[i] /
                                          std::abs(bend[i])));
      }
    }
    // What the bend leaves of each limit at that speed, for changing ṡ within the blend (|dq/ds|
    // is largest at the blend's ends).
    double sddot = infinity;
    for (int i = 0; i < 3; ++i) {
      const double rate = std::max(std::abs(incoming[i]), std::abs(outgoing[i]));
      const double room = limits_.max_acceleration[i] - std::abs(bend[i]) * speed * speed;
      if (rate > 0.0) sddot = std::min(sddot, std::max(0.0, room) / rate);
    }
    corner_speed_[k] = speed;
    corner_sddot_[k] = sddot;
  }
  return StepperResult::Working;
}

int OnlineStepper::corner_at(double s) const {
  const int last = node_count_ - 1;
  for (const int k : {static_cast<int>(std::floor(s)), static_cast<int>(std::floor(s)) + 1}) {
    if (k >= 1 && k < last && half_width_[k] > 0.0 && s >= k - half_width_[k] &&
        s < k + half_width_[k]) {
      return k;
    }
  }
  return 0;
}

Vec3 OnlineStepper::position_at(double s, Vec3& rate) const {
  if (const int k = corner_at(s); k > 0) {
    // The parabola of ConfigurationPath::blend, from s = k − b to s = k + b.
    const BlendPoint<Vec3> blend =
        parabolic_blend(nodes_[k], Vec3(nodes_[k] - nodes_[k - 1]), Vec3(nodes_[k + 1] - nodes_[k]),
                        half_width_[k], s - k);
    rate = blend.rate;
    return blend.position;
  }
  const int k = std::min(static_cast<int>(std::floor(s)), node_count_ - 2);
  rate = nodes_[k + 1] - nodes_[k];
  return nodes_[k] + (s - k) * rate;
}

StepperResult OnlineStepper::step(StepperOutput& output) {
  if (finished_) {
    output.velocity.setZero();
    output.pump_flow = 0.0;
    if (node_count_ == 0) return StepperResult::NotStarted;  // no motion: hold the set point
    output.position = nodes_[node_count_ - 1];
    return StepperResult::Finished;
  }
  const double ts = sample_time_;
  const int k = segment_index_;
  double next = 0.0;
  bool arrived = false;
  double advanced = 0.0;
  if (const int corner = corner_at(s_); corner > 0) {
    // Within a blend: at most its corner speed, which the look-ahead made safe to leave at.
    next = std::min(sdot_ + corner_sddot_[corner] * ts, corner_speed_[corner]);
    advanced = s_ + 0.5 * (sdot_ + next) * ts;
  } else {
    // On segment k's straight piece, up to the next corner (or node, where it stops).
    const double accel = caps_[k].max_sddot;
    const double end = k + 1 - half_width_[k + 1];
    const double exit = corner_speed_[k + 1];
    // Braking ends at the exit speed a stretch before a corner, which is then entered at constant
    // ṡ: the bend takes its share of the acceleration limits, and braking into it would add to it.
    const double brake_end = end - final_stretch(exit, accel, ts);
    double braking = 0.0;
    if (exit > 0.0 && s_ >= brake_end) {
      next = std::min(sdot_, exit);
    } else {
      // The fastest next ṡ from which brake_end is still reached at the exit speed: with
      // trapezoidal integration of s, ṡ'² + a·Ts·ṡ' ≤ exit² + 2a·(what remains after the
      // step). A step that crosses brake_end then leaves ṡ' ≤ exit.
      const double budget = std::max(0.0, brake_end - s_ - 0.5 * sdot_ * ts);
      braking = 0.5 * (-accel * ts + std::sqrt(accel * accel * ts * ts +
                                               4.0 * (exit * exit + 2.0 * accel * budget)));
      next = std::min({sdot_ + accel * ts, caps_[k].max_sdot, braking});
      next = std::max({next, sdot_ - accel * ts, 0.0});
    }
    advanced = s_ + 0.5 * (sdot_ + next) * ts;
    if (exit == 0.0) {
      arrived = advanced >= end - 1e-12 || (next == 0.0 && sdot_ == 0.0 && braking == 0.0);
      if (arrived) {
        advanced = end;
        next = 0.0;
      }
    }
  }
  const int last = node_count_ - 1;
  advanced = std::min(advanced, static_cast<double>(last));
  while (segment_index_ < last - 1 && advanced >= segment_index_ + 1) ++segment_index_;
  output.state = {advanced, next, (next - sdot_) / ts};
  output.segment = segment_index_;
  Vec3 rate;
  // On arrival the node itself: node + (next − node) need not round to next.
  output.position = arrived ? nodes_[k + 1] : position_at(advanced, rate);
  if (arrived) rate = nodes_[k + 1] - nodes_[k];
  output.velocity = next * rate;
  output.pump_flow = limits_.flow(output.velocity);
  s_ = advanced;
  sdot_ = next;
  if (arrived && k + 1 == last) {
    finished_ = true;
    output.state.s = last;
    return StepperResult::Finished;
  }
  return StepperResult::Working;
}

}  // namespace exmo
