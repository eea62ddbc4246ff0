#include "exmo/io/run.hpp"

#include <span>
#include <stdexcept>

#include "exmo/methods/ptp2.hpp"
#include "exmo/sim/control.hpp"

namespace exmo {

SimulationResult simulate_program(const Program& program, const Plan& plan,
                                  const SimulationOptions& options) {
  if (!runs_online(program))
    return simulate(plan.machine, plan.table, plan.summary.limits, options);
  const Vec3 start = plan.table.rows.front().cylinders;
  std::vector<Vec3> nodes = program.ptp2().points;
  if (program.ptp2().start_current) nodes.insert(nodes.begin(), start);
  OnlineStepper stepper(plan.summary.limits, plan.table.sample_time);
  if (stepper.start(start, std::span(nodes).subspan(1)) == StepperResult::Error) {
    throw std::invalid_argument("the online stepper cannot start this program's motion");
  }
  OnlineSetPoints source(stepper, start);
  return simulate(plan.machine, plan.table, plan.summary.limits, source, options);
}

}  // namespace exmo
