// CPC, continuous path control (the paper's 4.3, Fig. 7–8): the tool follows a work-space path
// (line, polyline, arc) at a set speed, holding the cutting angle δ between the direction of
// motion and the teeth. Where holding δ₀ would leave the workspace, δ is changed by eq. (7),
// δ = δ₀ − n·Δδ, n = ±1, ±2, …, inside the allowed range; the cycle may be closed by a cosine run
// of every cylinder back to its initial length.
#pragma once

#include <optional>
#include <string>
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

//! Bounds on eq. (7)'s search, so that a fine cutting_angle_step, a wide cutting_angle_range or
//! a long path cannot make it unbounded: the candidates δ₀ − n·Δδ at one point, the points of
//! the planning grid (one per 2 mm of path), and the inverse kinematics solves of all of them.
inline constexpr double max_cutting_angle_candidates{2000};
inline constexpr double max_cutting_angle_points{500000};
inline constexpr double max_cutting_angle_solves{2e7};

//! Why eq. (7)'s search would be too large: the key at fault and what the search would take.
struct CuttingAngleSearchExcess {
  std::string key;     //!< cutting_angle_step, cutting_angle_range or path
  std::string reason;  //!< "0.0001 rad: eq. (7) would try 20001 cutting angles …"
  double value{0.0}, limit{0.0};
};

//! The excess of eq. (7)'s search at `points` points of the path, if any; counted before any
//! candidate is made.
std::optional<CuttingAngleSearchExcess> cutting_angle_search_excess(const CpcProgram& cpc,
                                                                    double points);

//! The first candidate at which the tip can be at `position` moving along `tangent`, if any.
//! Throws PlanError when there would be more than max_cutting_angle_candidates.
std::optional<double> holdable_cutting_angle(const CpcProgram& cpc, const Kinematics& kinematics,
                                             const Vec2& position, const Vec2& tangent);

//! Plans δ(l) by eq. (7) for a CPC program. Throws PlanError naming the place where no δ in
//! the allowed range can be held, or the key whose search would be too large.
CuttingAnglePlan plan_cutting_angle(const CpcProgram& cpc, const Kinematics& kinematics);

//! Plans a CPC program into a validated table (the cut, then the closing cosine run if asked).
Plan plan_cpc(const Program& program);

}  // namespace exmo
