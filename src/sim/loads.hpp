// The load model of a simulation (not installed): the forces the fixture's weight and the cutting
// resistance put on the cylinders, sample by sample.
#pragma once

#include "exmo/core/kinematics.hpp"
#include "exmo/sim/hydraulics.hpp"

namespace exmo::detail {

//! m/s, slower than this is standing still (a tip that cuts nothing, a cylinder at rest).
constexpr double at_rest_speed{1e-6};

//! What each cylinder must push with (N, + extends) to carry the fixture's weight and the cutting
//! resistance at this state, by virtual work: Q = −∂V/∂θ + J_xyᵀ·F_cut, F_i = −Q_i / (dL_i/dθ_i).
CylinderForces cylinder_loads(const Machine& machine, const PlantParameters& plant,
                              const LoadModel& load, const LinkageState& state,
                              const Vec2& tip_velocity);

//! The loads of one run: each sample, from the fixture's state and the tip's velocity since the
//! last sample (zero at the first), set on the plant. Nothing is set when the model is off.
class SampledLoads {
 public:
  SampledLoads(const Machine& machine, const PlantParameters& plant, const LoadModel& load,
               double sample_time)
      : machine_(machine), plant_(plant), load_(load), sample_time_(sample_time) {}

  void apply(const LinkageState& state, HydraulicPlant& hydraulics);

 private:
  const Machine& machine_;
  const PlantParameters& plant_;
  const LoadModel& load_;
  double sample_time_;
  Vec2 last_tip_{Vec2::Zero()};
  bool first_{true};
};

}  // namespace exmo::detail
