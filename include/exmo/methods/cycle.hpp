// Work cycles (the paper's section 2): "tool trajectory realization – travelling – tool
// trajectory realization – travelling …", as in digging a trench or forming a slope. Each
// station cuts passes along a design line, deeper by depth_per_pass each, every pass a CPC cut
// (methods/cpc.hpp); between passes the bucket is lifted out, carried over the next pass's
// start and lowered into it; between stations the fixture rests while the machine travels.
#pragma once

#include <vector>

#include "exmo/methods/plan.hpp"

namespace exmo {

//! What a part of a cycle does.
enum class CyclePartKind {
  Pass,   //!< a CPC cut along the design line
  Move,   //!< a rest-to-rest move of the cylinders between cuts (lift, carry, lower)
  Travel  //!< the machine travels; the fixture holds its set points at rest
};

//! One part of a planned cycle, in the order the table runs them.
struct CyclePart {
  CyclePartKind kind{CyclePartKind::Pass};
  int station{1};          //!< 1-based
  int pass{0};             //!< 1-based: the pass cut, or the one a move leads to (0: lift out)
  double depth{0.0};       //!< m below the ground (slope: the face), of the pass cut or led to
  double start_time{0.0};  //!< s in the table
  double end_time{0.0};    //!< s
  double duration() const { return end_time - start_time; }
};

//! A cycle's table and summary, with the parts it is made of.
struct CyclePlan {
  Plan plan;
  std::vector<CyclePart> parts;
};

//! m; a pass whose depth is within this of the final depth is the last one.
constexpr double cycle_depth_tolerance{1e-9};

//! The depth of each pass of a station below the ground (slope: the face through to_x):
//! min(k·depth_per_pass, depth) for k = 1, 2, … until depth is reached.
std::vector<double> cycle_pass_depths(const CycleProgram& cycle);

//! The line pass `depth` cuts, from (from_x, ·) to (to_x, ·), for a machine with its ground at
//! `ground_y`: depth below the ground (trench) or below the face at `grade` through
//! (to_x, ground_y) (slope).
ToolPath cycle_pass_path(const CycleProgram& cycle, double ground_y, double depth);

//! The travel's time: distance / speed rounded up to whole sampling periods.
double cycle_travel_time(const CycleProgram& cycle, double sample_time);

//! Plans a cycle into one validated table and says where each part lies in it. Throws
//! PlanError naming the pass and its depth when a pass cannot be cut.
CyclePlan plan_cycle_parts(const Program& program);

//! Plans a cycle program (`plan()` calls this for method cycle).
Plan plan_cycle(const Program& program);

}  // namespace exmo
