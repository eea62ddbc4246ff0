#include "loads.hpp"

#include <array>
#include <cmath>

namespace exmo::detail {

namespace {

constexpr double gravity{9.81};  // m/s²

}  // namespace

CylinderForces cylinder_loads(const Machine& machine, const PlantParameters& plant,
                              const LoadModel& load, const LinkageState& state,
                              const Vec2& tip_velocity) {
  const Vec3& q = state.joints;
  const Vec2 arm_pin = machine.boom_length * Vec2(std::cos(q[0]), std::sin(q[0]));
  const Vec2 bucket_pin =
      arm_pin + machine.arm_length * Vec2(std::cos(q[0] + q[1]), std::sin(q[0] + q[1]));
  const Vec2 tip(state.tool.x, state.tool.y);
  const std::array<Vec2, 3> pivots{Vec2::Zero(), arm_pin, bucket_pin};
  const std::array<Vec2, 3> centres{arm_pin / 2.0, (arm_pin + bucket_pin) / 2.0,
                                    (bucket_pin + tip) / 2.0};
  Vec3 generalized = Vec3::Zero();
  if (load.gravity) {
    // Turning joint j turns every body after it about pivot j: ∂y_c/∂θ_j = x_c − x_pivot.
    for (int j = 0; j < 3; ++j) {
      for (int k = j; k < 3; ++k) {
        generalized[j] -= gravity * plant.masses[k] * (centres[k].x() - pivots[j].x());
      }
    }
  }
  const double depth = machine.ground_y - tip.y();
  const double speed = tip_velocity.norm();
  if (load.cutting_resistance > 0.0 && depth > 0.0 && speed > at_rest_speed) {
    const Vec2 force = -load.cutting_resistance * depth * tip_velocity / speed;
    generalized += state.tool_jacobian.topRows<2>().transpose() * force;
  }
  return -generalized.cwiseQuotient(state.length_rates);
}

void PlantLoads::apply(HydraulicPlant& hydraulics) {
  if (!load_.gravity && !(load_.cutting_resistance > 0.0)) return;
  // Outside the workspace the loads stay as they were; the run stops there at the next sample.
  if (!kinematics_.state_from_cylinders(hydraulics.lengths(), state_).ok()) return;
  // θ̇_i = L̇_i / (dL_i/dθ_i), and the tip moves with the first two rows of the tool Jacobian.
  const Vec3 joint_rates = hydraulics.valves().velocities().cwiseQuotient(state_.length_rates);
  const Vec2 tip_velocity = state_.tool_jacobian.topRows<2>() * joint_rates;
  hydraulics.set_loads(cylinder_loads(kinematics_.machine(), plant_, load_, state_, tip_velocity));
}

}  // namespace exmo::detail
