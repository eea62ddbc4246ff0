// Teach-in (the paper's 4.2, Fig. 5–6): a work cycle recorded under manual control, one row of
// positions per sampling instant, reproduced as the set points. The table may be reduced, to
// every N-th sample or to the nodal points a tolerance needs, and reproduced between the kept
// samples with time as the parameter: by PTP2's cubic of eq. (1)–(3), or by the paper's linear
// PTP2 procedure with its corners rounded within node_tolerance (`reproduce: linear`);
// `close_cycle` adds the supplementary set points from the last back to the first position.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "exmo/core/recording.hpp"
#include "exmo/methods/plan.hpp"

namespace exmo {

//! A recording reduced to nodal points and reproduced between them.
struct TeachInReproduction {
  std::vector<int> kept;          //!< indices of the recorded samples kept as nodal points
  std::vector<Vec3> derivatives;  //!< dq/dt of the reproduction at the kept samples
  std::vector<Vec3> positions;    //!< the reproduction at every sampling instant of the recording
  Vec3 cylinder_deviation{Vec3::Zero()};  //!< m, largest |reproduced − recorded| per cylinder
  double tool_deviation{0.0};  //!< m, largest distance of the reproduced tip from the recorded
};

//! Resamples the program's recording to its sample time if it is off that grid (any rate,
//! non-uniform times: resample()), reduces it (decimate or tolerance) and reproduces it at the
//! sampling instants: between kept samples j and j+1 each coordinate is the cubic of eq. (3)
//! with l running over the segment's duration, so the recorded timing is kept (or, with
//! `reproduce: linear`, the straight segment, its corners rounded: docs/teach_in.md). The node
//! derivatives are the recording's (five-point differences, exact for a cubic; zero at an end
//! that rests within its noise), limited so that
//! no reproduced sample leaves the range the recording spans between the two nodes. With N = 1
//! every sample is a node and the reproduction is the recording. Throws PlanError.
TeachInReproduction reproduce_teach_in(const Program& program);

//! Plans a teach-in program: the reproduced recording as set points, t = 0 at the first row,
//! timed by the shared pipeline at the recording's own pace (slower only where the limits need
//! it), then with close_cycle a straight segment in the program's space from the last back to
//! the first position, starting at rest one period after the recording, as fast as the limits
//! allow. The row's `s` is the time within the recording, then the recording's duration plus
//! the closing segment's parameter (0…1). Validates the whole table and throws
//! PlanError naming the sample and the limit; never returns a table that breaks a limit. The
//! summary's notes give the kept samples and the largest deviations from the recording.
Plan plan_teach_in(const Program& program);

//! One line of the decimation study.
struct DecimationResult {
  int decimate{1};      //!< N
  int kept_samples{0};  //!< nodal points kept (every N-th and the last)
  int recorded_samples{0};
  Vec3 cylinder_deviation{Vec3::Zero()};  //!< m, per cylinder
  double tool_deviation{0.0};             //!< m, tool tip
  bool valid{false};                      //!< the planned table passed the validator
  std::string error;                      //!< why not, when not
};

//! The paper's claim of 4.2 measured: the program's recording reproduced at each decimation
//! factor (its tolerance and close_cycle ignored), with the table size and the deviations.
std::vector<DecimationResult> decimation_study(const Program& program,
                                               std::span<const int> factors);

}  // namespace exmo
