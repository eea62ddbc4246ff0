// PTP2's online stepper, one step() (target: under 200 ns, no allocation), and the sampling of
// a 20 s time-optimal trajectory at 10 ms into set points with kinematics (target: under 0.35 ms).
#include <benchmark/benchmark.h>

#include <cstdint>
#include <vector>

#include "exmo/exmo.hpp"

namespace {

//! s, the machine's control period.
constexpr double sample_time = 0.01;

//! Cylinder lengths that cross most of the `exact` preset's strokes, back and forth.
std::vector<exmo::Vec3> sweep(int count) {
  const std::vector<exmo::Vec3> corners{
      {1.0, 1.2, 1.0}, {1.25, 1.5, 1.2}, {0.95, 1.1, 0.9}, {1.2, 1.3, 1.15}, {1.05, 1.45, 0.95}};
  std::vector<exmo::Vec3> nodes;
  for (int k = 0; k < count; ++k) nodes.push_back(corners[k % corners.size()]);
  return nodes;
}

void BM_OnlineStepperStep(benchmark::State& state) {
  const exmo::CylinderLimits limits = exmo::CylinderLimits::from(exmo::load_machine("exact"));
  // The longest motion the stepper holds (about 2 s per segment, 25,000 steps), so that a
  // restart, outside the timing, is rare.
  const std::vector<exmo::Vec3> nodes = sweep(exmo::OnlineStepper::max_nodes - 1);
  const exmo::Vec3 current{1.1, 1.3, 1.05};
  exmo::OnlineStepper stepper(limits, sample_time);
  stepper.start(current, nodes);
  exmo::StepperOutput output;
  std::int64_t restarts = 0;
  for (auto _ : state) {
    if (stepper.step(output) != exmo::StepperResult::Working) {
      state.PauseTiming();
      stepper.start(current, nodes);
      ++restarts;
      state.ResumeTiming();
    }
    benchmark::DoNotOptimize(output);
  }
  state.counters["restarts"] = static_cast<double>(restarts);
}
BENCHMARK(BM_OnlineStepperStep)->Unit(benchmark::kNanosecond);

void BM_SampleTable20s(benchmark::State& state) {
  const exmo::Kinematics kinematics(exmo::load_machine("exact"));
  const exmo::CylinderLimits limits = exmo::CylinderLimits::from(kinematics.machine());
  // A PTP2 program in cylinder space: a cubic through the sweep's nodal points, time optimal.
  const exmo::ConfigurationDrivePath path(kinematics, exmo::ConfigurationPath::cubic(sweep(8)),
                                          exmo::Space::Cylinders);
  const exmo::TimeLaw law = exmo::time_optimal_law(path, limits, 1000);
  std::size_t rows = 0;
  for (auto _ : state) {
    const exmo::SetPointTable table = exmo::sample_table(kinematics, path, law, sample_time);
    rows = table.rows.size();
    benchmark::DoNotOptimize(table.rows.data());
  }
  state.counters["duration_s"] = law.duration();
  state.counters["set_points"] = static_cast<double>(rows);
}
BENCHMARK(BM_SampleTable20s)->Unit(benchmark::kMicrosecond);

}  // namespace
