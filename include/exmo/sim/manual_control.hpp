// Manual control (the paper's 4.2): the operator at the desk driving the valves by hand, with no
// position controller, while the sensors are recorded every sampling period: the recording that
// the teach-in method reproduces.
#pragma once

#include <vector>

#include "exmo/core/recording.hpp"
#include "exmo/core/timing.hpp"
#include "exmo/sim/fence_guard.hpp"
#include "exmo/sim/hydraulics.hpp"

namespace exmo {

//! An operator's levers at the desk: times and lever positions in [−1, 1] (+ extends), held
//! linear between rows.
struct LeverScript {
  std::vector<double> times;
  std::vector<Vec3> levers;
  Vec3 at(double t) const;
  double duration() const { return times.empty() ? 0.0 : times.back(); }
};

//! A generated dig cycle: lower and reach out, drag the arm in while curling the bucket, lift,
//! dump, from `start` (cylinder lengths). The levers are sized so that the motion stays within
//! the strokes, 80% of each planning speed and 90% of the pump's flow.
LeverScript dig_cycle_levers(const PlantParameters& plant, const CylinderLimits& limits,
                             const Vec3& start);

//! The plant a teach-in recording is made on, at the desk and by `exmo teach` alike: the
//! machine's own, sensor noise and resolution included (teach-in takes a recording's ends as at
//! rest where they rest within that noise).
PlantParameters recording_plant(const Machine& machine);

//! Where manual control starts when no start is given: every cylinder at mid-stroke.
Vec3 mid_stroke(const Machine& machine);

//! Drives the plant from `start` by the script (no controller), sampling the sensors every
//! `sample_time` until the script ends: what they read is a teach-in Recording. With a `guard`,
//! the levers pass through it, which senses the fixture every sample (the E-Fence under levers).
Recording record_manual(const PlantParameters& plant, const LeverScript& script, const Vec3& start,
                        double sample_time, unsigned seed = 1, LeverGuard* guard = nullptr);

}  // namespace exmo
