// PTP2's online stepper (the paper's 4.1): a path timed in real time under the pump output, one
// sampling period per step() with no allocation.
#pragma once

#include <array>
#include <span>
#include <string_view>

#include "exmo/core/timing.hpp"

namespace exmo {

//! What the online stepper reports after each sampling period.
struct StepperOutput {
  Vec3 position{Vec3::Zero()};  //!< m, the cylinder set points
  Vec3 velocity{Vec3::Zero()};  //!< m/s
  double pump_flow{0.0};        //!< m³/s the motion draws
  int segment{0};               //!< the segment being travelled
  TimeLaw::Sample state{};      //!< s (global: node k at s = k), ṡ, mean s̈ over the period
};

//! What OnlineStepper's start() and step() report: the motion goes on, is finished, or why the
//! stepper holds none (every value after Finished is an error; failed() tells them apart).
enum class StepperResult {
  Working,   //!< the motion goes on
  Finished,  //!< the last node is reached at rest
  // start() refused the motion:
  NoNodes,                       //!< no nodal point was given
  TooManyNodes,                  //!< more than max_nodes - 1 nodal points
  CurrentNotFinite,              //!< the present lengths are not finite
  NodeNotFinite,                 //!< a nodal point is not finite
  SampleTimeNotPositive,         //!< the sample time is not > 0
  SpeedLimitNotPositive,         //!< a cylinder's max_speed is not > 0
  AccelerationLimitNotPositive,  //!< a cylinder's max_acceleration is not > 0
  NodeToleranceNotValid,         //!< the node tolerance is negative or not finite
  // step() has nothing to advance:
  NotStarted  //!< start() was not called, or refused its motion
};
//! Whether `result` is one of the errors (neither Working nor Finished).
constexpr bool failed(StepperResult result) {
  return result != StepperResult::Working && result != StepperResult::Finished;
}
//! The value's name in snake case: "working", "too_many_nodes", "not_started", ...
std::string_view name(StepperResult result);
//! What the value means, one clause for a message: "more nodal points than the stepper holds".
std::string_view describe(StepperResult result);

//! PTP2's real-time law (the paper's 4.1): linear segments of cylinder length between stored
//! nodal points; each sampling period the permissible advance of every cylinder is computed from
//! its speed and acceleration limits and the pump output, Σ area·|v| ≤ Q (piston area extending,
//! annulus retracting). With a node tolerance the corners are rounded as
//! ConfigurationPath::rounded() rounds them and passed at a speed their bend allows; a look-ahead
//! computed by start() brakes in time for every corner and for the last node, where the motion
//! stops (at every node with tolerance 0). `step()` is O(1) and allocates nothing; it is what
//! would run in the machine's 10 ms loop.
//!
//!     OnlineStepper stepper(limits, 0.01);
//!     stepper.start(current_lengths, nodes, 0.002);
//!     StepperOutput out;
//!     while (stepper.step(out) == StepperResult::Working) send(out.position);
class OnlineStepper {
 public:
  //! Nodal points one motion can hold, so that start() needs no allocation.
  constexpr static int max_nodes{128};
  //! Share of each acceleration limit a corner's bend may take at the corner's speed; the rest
  //! lets the speed change within the blend.
  constexpr static double corner_acceleration_share{0.9};

  OnlineStepper(const CylinderLimits& limits, double sample_time);

  //! Starts from the fixture's present cylinder lengths through `nodes`, passing each interior
  //! node within `node_tolerance` (m): Working, or Finished when every node equals the present
  //! position. Otherwise the first of these that applies, and the stepper then holds no motion:
  //! SampleTimeNotPositive, SpeedLimitNotPositive, AccelerationLimitNotPositive (the stepper's
  //! own settings), NodeToleranceNotValid, NoNodes, TooManyNodes (more than max_nodes - 1),
  //! CurrentNotFinite, NodeNotFinite.
  StepperResult start(const Vec3& current, std::span<const Vec3> nodes,
                      double node_tolerance = 0.0);
  //! Advances one sampling period and writes the new set points. Finished when the last node is
  //! reached at rest (that call's output is the final set point, repeated by later calls).
  //! NotStarted, with zero velocity and the position left as it was, when no motion was started
  //! or start() refused it.
  StepperResult step(StepperOutput& output);

  int nodes() const { return node_count_; }
  //! The speed ṡ (1/s) at which the corner at node k is passed: 0 where the motion stops.
  double corner_speed(int k) const { return corner_speed_[k]; }

 private:
  //! Working, or why start() refuses this motion.
  StepperResult check(const Vec3& current, std::span<const Vec3> nodes,
                      double node_tolerance) const;
  //! The path's point at s (node k at s = k) and its derivative dq/ds there.
  Vec3 position_at(double s, Vec3& rate) const;
  //! The interior node whose blend contains s, or 0 on a straight piece.
  int corner_at(double s) const;

  CylinderLimits limits_;
  double sample_time_{0.01};
  std::array<Vec3, max_nodes> nodes_{};
  std::array<double, max_nodes> half_width_{};    //!< the blend's at each node, 0 for none
  std::array<double, max_nodes> corner_speed_{};  //!< ṡ through each blend, 0 at a stop
  std::array<double, max_nodes> corner_sddot_{};  //!< s̈ a blend leaves room for
  std::array<StraightCaps, max_nodes> caps_{};    //!< of each segment's chord
  int node_count_{0};
  int segment_index_{0};  //!< the segment containing s_
  double s_{0.0};         //!< node k at s = k
  double sdot_{0.0};      //!< 1/s
  bool finished_{true};
};

}  // namespace exmo
