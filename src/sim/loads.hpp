// The load model of a simulation (not installed): the forces the fixture's weight and the cutting
// resistance put on the cylinders, at every integration step of the plant.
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

//! The loads of one run, set on the plant before each of its integration steps from the plant's
//! own state: gravity from its lengths, and the cutting resistance against the tip's motion that
//! its valves drive (Valves::velocities, through the linkage), so that a resistance that stalls
//! the tip still holds it, instead of vanishing with the motion it stopped. Nothing is set when
//! the model is off. apply() allocates nothing.
class PlantLoads {
 public:
  PlantLoads(const Machine& machine, const PlantParameters& plant, const LoadModel& load)
      : kinematics_(machine), plant_(plant), load_(load) {}

  void apply(HydraulicPlant& hydraulics);

 private:
  Kinematics kinematics_;
  const PlantParameters& plant_;
  const LoadModel& load_;
  LinkageState state_;
};

}  // namespace exmo::detail
