// PTP2 (the paper's 4.1): nodal points in configuration space — cylinder lengths or joint
// angles — joined by linear, blended or cubic segments, and timed by any timing mode, the
// paper's own being `pump`: the online law under the pump output.
#pragma once

#include "exmo/methods/plan.hpp"

namespace exmo {

//! Plans a PTP2 program: path, time law, sampled and validated set-point table. `current` is
//! the fixture's present position in the program's space, required by `start: current`.
//! Throws PlanError naming the input and the limit it broke; never returns a table that breaks
//! a limit.
Plan plan_ptp2(const Program& program, const std::optional<Vec3>& current = std::nullopt);

//! Whether a program's set points are computed online on the machine: PTP2 timed by the pump on
//! linear cylinder paths, the paper's real-time law.
bool runs_online(const Program& program);

}  // namespace exmo
