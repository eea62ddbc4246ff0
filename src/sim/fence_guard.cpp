#include "exmo/sim/fence_guard.hpp"

#include <algorithm>
#include <cmath>

namespace exmo {

namespace {

//! m; the step of the finite differences that give each drive's effect on a clearance.
constexpr double probe_step{1e-5};
//! m of clearance per m of stroke below which a drive is taken as not moving the part toward
//! the fence (a pin the drive does not move, or one it moves along the fence).
constexpr double toward_threshold{1e-2};

}  // namespace

LeverGuard::LeverGuard(const Machine& machine, Fences fences, const PlantParameters& plant,
                       double sample_time)
    : kinematics_(machine),
      fences_(std::move(fences)),
      outline_(bucket_outline(machine)),
      sample_time_(sample_time),
      stopping_time_(plant.valve_time_constant + plant.transport_delay + sample_time) {}

double LeverGuard::clearance_at(std::size_t f, GuardedPart part, const Vec3& lengths) const {
  Vec3 joints = lengths;
  if (kinematics_.machine().coordinates == Space::Cylinders) {
    kinematics_.joints_from_cylinders(lengths, joints);
  }
  fixture_outline(kinematics_.machine(), outline_, joints, fixture_);
  return clearance(fences_.fences[f], part, fixture_);
}

void LeverGuard::sense(const Vec3& lengths) {
  const Vec3 rates = sensed_ ? Vec3((lengths - last_lengths_) / sample_time_) : Vec3::Zero();
  last_lengths_ = lengths;
  sensed_ = true;
  extend_scale_ = Vec3::Ones();
  retract_scale_ = Vec3::Ones();
  for (std::size_t f = 0; f < fences_.fences.size(); ++f) {
    for (const GuardedPart part : fences_.guard) {
      const double c = clearance_at(f, part, lengths);
      Vec3 gradient;  // dc/dL_i: how each drive's extension moves the part from the fence
      for (int i = 0; i < 3; ++i) {
        Vec3 probe = lengths;
        probe[i] += probe_step;
        gradient[i] = (clearance_at(f, part, probe) - c) / probe_step;
      }
      // Where the part will be once an approach now under way is stopped: its stopping distance
      // is spent from the clearance, so that the part comes to rest at the fence, not past it.
      const double approach = std::min(0.0, gradient.dot(rates));
      const double predicted = c + approach * stopping_time_;
      // Within the margin, a drive that moves the part toward the fence gets a share that falls
      // linearly to 0 at the fence; beyond it, none.
      const double share = fences_.margin > 0.0 ? std::clamp(predicted / fences_.margin, 0.0, 1.0)
                                                : (predicted > 0.0 ? 1.0 : 0.0);
      for (int i = 0; i < 3; ++i) {
        if (gradient[i] < -toward_threshold) extend_scale_[i] = std::min(extend_scale_[i], share);
        if (gradient[i] > toward_threshold) retract_scale_[i] = std::min(retract_scale_[i], share);
      }
    }
  }
}

Vec3 LeverGuard::levers(const Vec3& operator_levers) const {
  Vec3 passed;
  for (int i = 0; i < 3; ++i) {
    const double lever = operator_levers[i];
    passed[i] = lever * (lever > 0.0 ? extend_scale_[i] : retract_scale_[i]);
  }
  return passed;
}

}  // namespace exmo
