// CPC, continuous path control (the paper's 4.3, Fig. 7–8): the tool follows a work-space path
// (line, polyline, arc) at a set speed, holding the cutting angle δ between the direction of
// motion and the teeth. Where holding δ₀ would leave the workspace, δ is changed by eq. (7),
// δ = δ₀ − n·Δδ, n = ±1, ±2, …, inside the allowed range; the cycle may be closed by a cosine run
// of every cylinder back to its initial length.
#pragma once

#include <optional>
#include <vector>

#include "exmo/methods/plan.hpp"

namespace exmo {

//! One stretch of the path over which the cutting angle was changed by eq. (7).
struct CuttingAngleChange {
  double from_length{0.0}, to_length{0.0};  //!< m along the path
  double held_angle{0.0};                   //!< rad, the δ held through the middle of it
  int steps{0};                             //!< n of eq. (7): δ = δ₀ − n·Δδ
};

//! The cutting angle along the path: δ at every grid point, and where it left δ₀.
struct CuttingAnglePlan {
  std::vector<double> lengths;  //!< m, the grid
  std::vector<double> angles;   //!< rad, δ at each grid point
  std::vector<CuttingAngleChange> changes;
};

//! The first candidate at which the tip can be at `position` moving along `tangent`, if any.
std::optional<double> holdable_cutting_angle(const CpcProgram& cpc, const Kinematics& kinematics,
                                             const Vec2& position, const Vec2& tangent);

//! Plans δ(l) by eq. (7) for a CPC program. Throws PlanError naming the place where no δ in
//! the allowed range can be held.
CuttingAnglePlan plan_cutting_angle(const CpcProgram& cpc, const Kinematics& kinematics);

//! Plans a CPC program into a validated table (the cut, then the closing cosine run if asked).
Plan plan_cpc(const Program& program);

}  // namespace exmo
