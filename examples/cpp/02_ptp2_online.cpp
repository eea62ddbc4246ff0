// 02: PTP2's online stepper in the 10 ms loop: each period it advances every cylinder as far as
// its speed and acceleration limits and the pump output allow, braking in time for each node.
// step() allocates nothing; this is the loop that would run on the machine (docs/api/timing.md).
#include <array>
#include <cstdio>
#include <string_view>

#include "exmo/core/timing/online_stepper.hpp"
#include "exmo/io/machine_file.hpp"

int main() {
  const exmo::Machine machine = exmo::load_machine("exact");
  exmo::CylinderLimits limits = exmo::CylinderLimits::from(machine);
  limits.pump_flow_m3s = 30e-3 / 60.0;  // the pump gives 30 l/min to the fixture
  exmo::OnlineStepper stepper(limits, 0.01);

  const exmo::Vec3 current(1.0, 1.2, 1.0);  // m, the cylinders' present lengths
  const std::array<exmo::Vec3, 2> nodes{exmo::Vec3(1.2, 1.4, 1.1), exmo::Vec3(1.1, 1.3, 0.9)};
  if (const exmo::StepperResult started = stepper.start(current, nodes);
      started != exmo::StepperResult::Working) {
    const std::string_view why = exmo::describe(started);
    std::fprintf(stderr, "the stepper cannot start: %.*s\n", static_cast<int>(why.size()),
                 why.data());
    return 1;
  }

  exmo::StepperOutput out;
  int periods = 0;
  double peak_flow = 0.0;
  exmo::StepperResult result = exmo::StepperResult::Working;
  while (result == exmo::StepperResult::Working && periods < 100000) {
    result = stepper.step(out);  // send out.position to the cylinders' position controllers
    peak_flow = std::max(peak_flow, out.pump_flow);
    ++periods;
  }
  std::printf("%d periods of 10 ms (%.2f s); peak pump flow %.1f l/min\n", periods, periods * 0.01,
              peak_flow * 60e3);
  std::printf("final set points %.6f, %.6f, %.6f m\n", out.position[0], out.position[1],
              out.position[2]);
  const bool arrived = (out.position - nodes.back()).norm() < 1e-9;
  return result == exmo::StepperResult::Finished && arrived &&
                 peak_flow <= limits.pump_flow_m3s * (1.0 + 1e-9)
             ? 0
             : 1;
}
