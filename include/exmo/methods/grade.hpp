// Grading to a design (docs/site.md): a work cycle whose passes run from the existing ground down
// to a LandXML design profile, each at most depth_per_pass deeper than the last, the last one
// along the design, corners included, and no sample below the design by more than
// grade_tolerance.
#pragma once

#include <vector>

#include "exmo/methods/cycle.hpp"

namespace exmo {

//! The surfaces of a grade between to_x and from_x, on one grid of stations: every vertex of the
//! design and the existing ground there, and every station where a pass meets the design.
struct GradePasses {
  std::vector<double> x;                    //!< m, rising from to_x to from_x
  std::vector<double> existing;             //!< m, the existing ground's y at each x
  std::vector<std::vector<double>> passes;  //!< m, each pass's y at each x; the last the design's
  double deepest_cut{0.0};  //!< m, the most the existing ground lies over the design
};

//! The passes of a grade on a machine whose ground, without an existing surface, is `ground_y`:
//! pass k runs at max(design, existing − k·depth_per_pass), linear between the stations, for k =
//! 1 … ⌈deepest cut / depth_per_pass⌉. Throws PlanError when the design or the existing ground
//! has a gap between to_x and from_x, or when the design lies nowhere below the existing ground.
GradePasses grade_passes(const GradeProgram& grade, double ground_y);

//! Pass k's path (0-based) from from_x to to_x: its stations' polyline, with the points that
//! add no corner left out and the corners rounded within half of `grade_tolerance`, which a
//! cutting angle can be held through.
ToolPath grade_pass_path(const GradePasses& passes, std::size_t k, double grade_tolerance);

//! Plans a grade into one validated table and says where each part lies in it. Throws PlanError
//! naming the pass when one cannot be cut, and naming the sample and its station when one would
//! go below the design by more than grade_tolerance.
CyclePlan plan_grade_parts(const Program& program);

//! Plans a grade program (`plan()` calls this for method grade).
Plan plan_grade(const Program& program);

}  // namespace exmo
