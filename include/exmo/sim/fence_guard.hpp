// The fences under manual control (docs/fences.md, "Manual control"): the operator's levers are
// scaled down, drive by drive, where they move a guarded part toward a fence within its margin,
// so that the part stops at the fence; a lever moving away passes unchanged.
#pragma once

#include <vector>

#include "exmo/core/fences.hpp"
#include "exmo/core/kinematics.hpp"
#include "exmo/sim/hydraulics.hpp"

namespace exmo {

class LeverGuard {
 public:
  //! Guards `fences` on `machine`, whose plant `plant` is read every `sample_time`.
  LeverGuard(const Machine& machine, Fences fences, const PlantParameters& plant,
             double sample_time);

  //! Takes the sensed cylinder lengths (a joint machine's angles) of this sample and sets the
  //! scales levers() applies until the next. Allocates nothing.
  void sense(const Vec3& lengths);
  //! The levers as the guard lets them through: each drive's lever scaled by its scale for the
  //! direction it is pushed in. Allocates nothing.
  Vec3 levers(const Vec3& operator_levers) const;

  //! Per drive, the share of an extending (retracting) lever passed: 1 outside every margin.
  const Vec3& extend_scale() const { return extend_scale_; }
  const Vec3& retract_scale() const { return retract_scale_; }

 private:
  //! The clearance of every guarded part from fence `f` at cylinder lengths L, the nearest.
  double clearance_at(std::size_t f, GuardedPart part, const Vec3& lengths) const;

  Kinematics kinematics_;
  Fences fences_;
  std::vector<Vec2> outline_;
  double sample_time_;
  //! s: how long an approach goes on after its lever is cut, the spool's lag, the transport
  //! delay and a sample of latency: the stopping distance is the approach rate times this.
  double stopping_time_;
  Vec3 last_lengths_{Vec3::Zero()};
  bool sensed_{false};
  Vec3 extend_scale_{Vec3::Ones()};
  Vec3 retract_scale_{Vec3::Ones()};
  mutable FixtureOutline fixture_;
};

}  // namespace exmo
