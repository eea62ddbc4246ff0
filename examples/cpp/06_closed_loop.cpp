// 06: the cylinders' position control in the 10 ms loop: the online stepper gives set points, the
// PI controllers (the paper's gains) turn them and the sensors' readings into valve commands, and
// a simulated plant stands for the machine. FixtureController::step() allocates nothing; this is
// the controller side that would run on the machine (docs/api/control.md).
#include <array>
#include <cstdio>

#include "exmo/core/timing/online_stepper.hpp"
#include "exmo/io/machine_file.hpp"
#include "exmo/sim/control.hpp"
#include "exmo/sim/hydraulics.hpp"

int main() {
  const exmo::Machine machine = exmo::load_machine("exact");
  const exmo::PlantParameters plant = exmo::plant_parameters(machine);  // the 40 l/min pump
  // The motion is planned to 30 l/min, so the controllers keep a reserve of flow for their
  // corrections; they add the set points' speed to the PI (velocity feed-forward).
  exmo::CylinderLimits limits = exmo::CylinderLimits::from(machine);
  limits.pump_flow_m3s = 30e-3 / 60.0;
  constexpr double sample_time = 0.01;
  exmo::FixtureController controller(exmo::default_gains(plant), plant,
                                     exmo::default_supervision(plant, limits, sample_time),
                                     sample_time, true);

  const exmo::Vec3 current(1.0, 1.2, 1.0);  // m, the cylinders' present lengths
  const std::array<exmo::Vec3, 2> nodes{exmo::Vec3(1.2, 1.4, 1.1), exmo::Vec3(1.1, 1.3, 0.9)};
  exmo::OnlineStepper stepper(limits, sample_time);
  if (stepper.start(current, nodes) != exmo::StepperResult::Working) return 1;
  exmo::OnlineSetPoints source(stepper, current);

  exmo::HydraulicPlant drives(plant, current);  // on the machine: the valves and cylinders
  exmo::PositionSensors sensors(plant, 1);
  exmo::Vec3 set_points, largest_error = exmo::Vec3::Zero();
  int periods = 0;
  for (int after_end = 0; after_end < 200 && periods < 100000; ++periods) {  // 2 s to settle
    if (!source.next(set_points)) ++after_end;
    const exmo::ControlOutput& out =
        controller.step(set_points, sensors.read(drives.lengths()), false);
    for (int step = 0; step < 10; ++step) drives.step(out.commands);  // 10 ms of the plant
    largest_error = largest_error.cwiseMax((set_points - drives.lengths()).cwiseAbs());
  }
  const exmo::Vec3 final_error = set_points - drives.lengths();
  std::printf("%d periods of 10 ms; largest tracking error boom %.1f, arm %.1f, bucket %.1f mm\n",
              periods, largest_error[0] * 1e3, largest_error[1] * 1e3, largest_error[2] * 1e3);
  std::printf("final lengths %.4f, %.4f, %.4f m\n", drives.lengths()[0], drives.lengths()[1],
              drives.lengths()[2]);
  return controller.state() == exmo::ControllerState::Running &&
                 final_error.cwiseAbs().maxCoeff() < 2e-3
             ? 0
             : 1;
}
