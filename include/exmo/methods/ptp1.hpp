// PTP1 (the paper's 4.1, Fig. 1–2): nodal points in the work space, each the tool's (x, y), the
// module r and angle g of its conventional velocity, and the cutting angle f. Position, speed and
// cutting angle are interpolated linearly between nodes; the total time is divided among the
// segments in inverse proportion to their conventional speeds; IK gives the cylinder set points.
#pragma once

#include "exmo/methods/plan.hpp"

namespace exmo {

//! The bucket angle a node programs: its velocity's direction g plus its cutting angle f, less
//! the teeth's angle on the bucket (docs/formats.md: teeth direction = φ + teeth_angle).
double bucket_angle_of(const Ptp1Node& node, const Machine& machine);

//! Plans a PTP1 program. The tool runs the polyline through the nodes; its speed changes
//! linearly in time from node to node, all speeds scaled together so that the motion takes
//! total_time. The bucket angle φ = g + f − teeth_angle is interpolated linearly along each
//! segment (g the short way round). Throws PlanError naming the node and the limit.
Plan plan_ptp1(const Program& program);

}  // namespace exmo
