// PTP1 (the paper's 4.1, Fig. 1–2): nodal points in the work space, each the tool's (x, y), the
// module r and angle g of its conventional velocity, and the cutting angle f. Position, speed and
// cutting angle are interpolated linearly between nodes; the total time is divided among the
// segments in inverse proportion to their conventional speeds; IK gives the cylinder set points.
// The speeds are the program of the shared timing pipeline (core/timing/timed_path.hpp): where
// the limits do not allow them, the motion slows there only.
#pragma once

#include "exmo/methods/plan.hpp"

namespace exmo {

//! The direction of motion at each node (rad from the x axis), to which its cutting angle f is
//! held, "the cutting angle as referred to the velocity vector": the first segment's at the
//! first node, the last's at the last, and halfway round the turn at an interior node (where the
//! bucket turns from one segment's direction to the next).
std::vector<double> ptp1_node_directions(const std::vector<Ptp1Node>& nodes);

//! Plans a PTP1 program. The tool runs the polyline through the nodes, its corners rounded within
//! node_tolerance (stopping at each at tolerance 0); the bucket holds the cutting angle f,
//! interpolated linearly along the path, to the direction of motion, turning through each node
//! over a stretch around it (ToolPath::with_heading_turns). Timed by `timing`: the conventional
//! speeds changing linearly in time from node to node, scaled together to total_time and slowed
//! where the limits need it; a trapezoid; or time-optimal. Throws PlanError naming the node and
//! the limit.
Plan plan_ptp1(const Program& program);

}  // namespace exmo
