// Issue 27's loaded runs: random healthy plans under gravity and the documented cutting
// resistance of 20 kN/m, with the loads stepped with the plant, raise no fault: each runs
// through, or stalls where its cut is deeper than the cylinders can push (docs/simulation.md
// "Loads").
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "../src/sim/loads.hpp"  // the simulation's private load model
#include "allocation_counter.hpp"
#include "exmo/exmo.hpp"
#include "random_programs.hpp"

namespace {

//! Plans simulated; EXMO_LOADED_PROGRAMS=30 runs the thirty (docs/simulation.md).
int loaded_runs() {
  const char* text = std::getenv("EXMO_LOADED_PROGRAMS");
  return text ? std::max(1, std::atoi(text)) : 30;
}

TEST(LoadedRuns, RandomPlansUnderGravityAndCuttingResistanceRaiseNoFault) {
  exmo::testing::RandomPrograms programs(27);
  exmo::SimulationOptions options;
  options.load.gravity = true;
  options.load.cutting_resistance = 20e3;  // N/m, the value docs/simulation.md gives
  int simulated = 0, stopped = 0, below_ground = 0;
  for (int n = 0; simulated < loaded_runs() && n < 10 * loaded_runs(); ++n) {
    exmo::Program program = programs.pick(n);
    const auto plan = programs.plan_at_limits(program);
    if (!plan) continue;
    ++simulated;
    const exmo::SimulationResult result = exmo::simulate_program(program, *plan, options);
    const std::string what = exmo::testing::RandomPrograms::describe(n, program, *plan);
    bool cut = false;
    for (const auto& sample : result.samples) cut = cut || sample.tool.y < plan->machine.ground_y;
    below_ground += cut;
    if (result.metrics.stop_time) {
      ++stopped;
      // The one stop a healthy loaded run may end in: a cut deeper than the cylinders can push
      // through. The drive's valve is then open in full and its load, at the relief pressure,
      // holds it; time scaling holds the set points, and the run is stalled. No supervision of
      // the drives' model may fire.
      const auto stop = std::find_if(result.events.begin(), result.events.end(),
                                     [](const auto& event) { return event.kind == "stop"; });
      ASSERT_NE(stop, result.events.end()) << what;
      EXPECT_NE(stop->detail.find("(stalled)"), std::string::npos) << what << ": " << stop->detail;
      const auto at_stop =
          std::find_if(result.samples.begin(), result.samples.end(),
                       [&](const auto& sample) { return sample.t >= *result.metrics.stop_time; });
      ASSERT_NE(at_stop, result.samples.end());
      EXPECT_EQ(at_stop->command.cwiseAbs().maxCoeff(), 1.0) << what << ": " << stop->detail;
    } else {
      EXPECT_TRUE(exmo::reached_end(result.metrics)) << what;
    }
  }
  std::printf(
      "%d of %d loaded plans stalled by a cut deeper than the cylinders can push; %d cut "
      "below the ground\n",
      stopped, simulated, below_ground);
  EXPECT_EQ(simulated, loaded_runs());
  EXPECT_GT(below_ground, simulated / 4) << "the cutting resistance must bite in enough of them";
}

TEST(LoadedRuns, LoadsSteppedWithThePlantAllocateNothing) {
  const exmo::Machine machine = exmo::load_machine("exact");
  const exmo::PlantParameters plant = exmo::plant_parameters(machine);
  const exmo::LoadModel load{true, 20e3};
  exmo::detail::PlantLoads loads(machine, plant, load);
  // Low in the stroke of the boom and far out on the arm: the tip below the ground, cutting.
  exmo::HydraulicPlant hydraulics(plant, exmo::Vec3(0.95, 1.2, 1.0));
  const std::size_t before = exmo::testing::allocations();
  for (int k = 0; k < 1000; ++k) {
    loads.apply(hydraulics);
    hydraulics.step(exmo::Vec3(-0.3, 0.5, 0.2));
  }
  EXPECT_EQ(exmo::testing::allocations(), before);
  EXPECT_NE(hydraulics.loads(), exmo::Vec3::Zero()) << "the loads were set";
}

}  // namespace
