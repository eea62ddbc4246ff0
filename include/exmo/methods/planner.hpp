// The planner: any program, by its method (PTP1, PTP2, teach-in, CPC or a work cycle), from
// machine + program through path and time law to a validated set-point table.
#pragma once

#include <optional>

#include "exmo/methods/plan.hpp"
#include "exmo/methods/program.hpp"

namespace exmo {

//! Plans any program by its method. `current` is the fixture's present position in the
//! program's space, for PTP2's `start: current`; given to any other program it is refused, never
//! ignored. Throws PlanError; never returns a table that breaks a limit.
Plan plan(const Program& program, const std::optional<Vec3>& current = std::nullopt);

}  // namespace exmo
