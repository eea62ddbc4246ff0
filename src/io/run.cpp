#include "exmo/io/run.hpp"

#include <fmt/format.h>

#include <span>
#include <stdexcept>
#include <string>

#include "exmo/core/timing/online_stepper.hpp"
#include "exmo/methods/ptp2.hpp"
#include "exmo/sim/control.hpp"

namespace exmo {

namespace {

//! Why the stepper refused the motion through `nodes` (those after the start; the first is the
//! program's points[first]), with the count or the point where they tell more.
std::string refusal(StepperResult result, std::span<const Vec3> nodes, std::size_t first) {
  std::string text(describe(result));
  if (result == StepperResult::TooManyNodes) {
    text +=
        fmt::format(", {} after the start, at most {}", nodes.size(), OnlineStepper::max_nodes - 1);
  } else if (result == StepperResult::NodeNotFinite) {
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      if (!nodes[k].allFinite()) {
        text += fmt::format(": points[{}]", first + k);
        break;
      }
    }
  }
  return text;
}

}  // namespace

SimulationResult simulate_program(const Program& program, const Plan& plan,
                                  const SimulationOptions& options) {
  if (!runs_online(program))
    return simulate(plan.machine, plan.table, plan.summary.limits, options);
  const Vec3 start = plan.table.rows.front().cylinders;
  std::vector<Vec3> nodes = program.ptp2().points;
  if (program.ptp2().start_current) nodes.insert(nodes.begin(), start);
  OnlineStepper stepper(plan.summary.planning_limits, plan.table.sample_time);
  const std::span<const Vec3> all(nodes);
  const std::span<const Vec3> after_start = all.empty() ? all : all.subspan(1);
  if (const StepperResult started =
          stepper.start(start, after_start, program.ptp2().node_tolerance);
      failed(started)) {
    throw std::invalid_argument(
        fmt::format("the online stepper cannot start this program's motion ({}): {}", name(started),
                    refusal(started, after_start, program.ptp2().start_current ? 0 : 1)));
  }
  OnlineSetPoints source(stepper, start);
  return simulate(plan.machine, plan.table, plan.summary.limits, source, options);
}

}  // namespace exmo
