// The closed loop: a 27 s cycle through the PI controllers and the hydraulic plant at 1 ms
// integration steps (target: at least 5,000 times faster than real time; the issue asks it of a 20
// s cycle), and one controller step on its own (what runs in the machine's 10 ms loop).
#include <benchmark/benchmark.h>

#include "exmo/exmo.hpp"

namespace {

//! A PTP2 cycle through the `exact` preset's strokes, stretched to 27 s (26.34 s is the least the
//! planning limits allow).
exmo::Plan cycle_plan() {
  const exmo::Program program = exmo::parse_program(R"(machine: exact
method: ptp2
points: [[1.00, 1.20, 1.00], [1.25, 1.50, 1.20], [0.95, 1.10, 0.90], [1.20, 1.30, 1.15],
         [1.05, 1.45, 0.95], [1.00, 1.20, 1.00]]
interpolation: cubic
timing: {mode: proportional, total_time: 27 s}
)",
                                                    ".", "bench.yaml");
  return exmo::plan(program);
}

void BM_SimulateCycle(benchmark::State& state) {
  const exmo::Plan plan = cycle_plan();
  const exmo::SimulationOptions options;
  double simulated = 0.0;
  for (auto _ : state) {
    const exmo::SimulationResult result =
        exmo::simulate(plan.machine, plan.table, plan.summary.limits, options);
    simulated = result.samples.back().t;
    benchmark::DoNotOptimize(result.metrics.max_error);
  }
  state.counters["simulated_s"] = simulated;
  state.counters["real_time_factor"] = benchmark::Counter(
      simulated * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimulateCycle)->Unit(benchmark::kMillisecond);

//! A cycle time-optimal to the planning limits whose pump drops to half at 1 s: the set-point
//! clock runs slow for most of it, so this is the closed loop with time scaling at work.
void BM_SimulateTimeScaledCycle(benchmark::State& state) {
  const exmo::Program program = exmo::parse_program(R"(machine: exact
method: ptp2
points: [[1.0, 1.2, 1.0], [1.2, 1.45, 1.15], [1.1, 1.1, 0.9], [1.0, 1.2, 1.0]]
timing: {mode: time_optimal}
)",
                                                    ".", "bench.yaml");
  const exmo::Plan plan = exmo::plan(program);
  exmo::SimulationOptions options;
  options.faults.push_back(exmo::parse_fault("{kind: pump_drop, at: 1 s, fraction: 0.5}"));
  double simulated = 0.0, scaled = 0.0;
  for (auto _ : state) {
    const exmo::SimulationResult result =
        exmo::simulate(plan.machine, plan.table, plan.summary.limits, options);
    simulated = result.samples.back().t;
    scaled = result.metrics.scaled_periods * result.sample_time;
    benchmark::DoNotOptimize(result.metrics.max_error);
  }
  state.counters["simulated_s"] = simulated;
  state.counters["scaled_s"] = scaled;
  state.counters["real_time_factor"] = benchmark::Counter(
      simulated * static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SimulateTimeScaledCycle)->Unit(benchmark::kMillisecond);

void BM_FixtureControllerStep(benchmark::State& state) {
  const exmo::Machine machine = exmo::load_machine("exact");
  const exmo::PlantParameters plant = exmo::plant_parameters(machine);
  exmo::FixtureController controller(
      exmo::default_gains(plant), plant,
      exmo::default_supervision(plant, exmo::CylinderLimits::from(machine), 0.01), 0.01);
  const exmo::Vec3 set_points(1.1, 1.3, 1.05);
  const exmo::Vec3 half_quantum = exmo::Vec3::Constant(0.5 * plant.sensor_resolution);
  exmo::Vec3 measured = set_points;
  bool up = false;
  for (auto _ : state) {
    // Readings that change by a quantum about the set points, as their noise makes them: the
    // integral does not wind up, and no check trips.
    up = !up;
    measured = up ? exmo::Vec3(set_points + half_quantum) : exmo::Vec3(set_points - half_quantum);
    benchmark::DoNotOptimize(controller.step(set_points, measured, false));
  }
  if (controller.state() != exmo::ControllerState::Running) state.SkipWithError("it stopped");
}
BENCHMARK(BM_FixtureControllerStep);

}  // namespace
