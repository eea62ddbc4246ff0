// A program run as the CLI and the server run it: planned by its method, then simulated the way
// the machine would run it, from PTP2's online stepper where the plan is the paper's real-time
// law, else from the plan's table.
#pragma once

#include "exmo/methods/plan.hpp"
#include "exmo/methods/program.hpp"
#include "exmo/sim/simulation.hpp"

namespace exmo {

//! Simulates a planned program: sample by sample from PTP2's online stepper when runs_online,
//! else from the plan's table.
SimulationResult simulate_program(const Program& program, const Plan& plan,
                                  const SimulationOptions& options);

}  // namespace exmo
