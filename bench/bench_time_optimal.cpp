// time_optimal on a 1,000-point grid, 3 cylinders, a curved path, with speed, acceleration and
// pump limits held between the grid points too; the same on the node-aware grid
// of a PTP2 cubic (target: under 0.15 ms), its cost per grid point against N, and a straight
// cylinder-space segment in closed form (target: under 1 µs).
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdint>
#include <vector>

#include "exmo/exmo.hpp"

namespace {

exmo::PathGrid curved_grid(int points) {
  // L_i(s) = c_i + r_i sin(w_i s + p_i), s in [0, 1].
  const exmo::Vec3 amplitude{0.15, 0.2, 0.18};
  const exmo::Vec3 frequency{3.0, 5.0, 7.0};
  const exmo::Vec3 phase{0.3, -1.0, 2.0};
  exmo::PathGrid grid;
  for (int k = 0; k < points; ++k) {
    const double s = static_cast<double>(k) / (points - 1);
    exmo::Vec3 first, second;
    for (int i = 0; i < 3; ++i) {
      const double angle = frequency[i] * s + phase[i];
      first[i] = amplitude[i] * frequency[i] * std::cos(angle);
      second[i] = -amplitude[i] * frequency[i] * frequency[i] * std::sin(angle);
    }
    grid.s.push_back(s);
    grid.first.push_back(first);
    grid.second.push_back(second);
  }
  return grid;
}

exmo::CylinderLimits bench_limits() {
  exmo::CylinderLimits limits;
  limits.max_speed = {0.25, 0.30, 0.35};
  limits.max_acceleration = {1.0, 1.2, 1.5};
  limits.pump_flow_m3s = 2e-4;
  limits.extend_area = {3e-3, 2e-3, 1e-3};
  limits.retract_area = {2e-3, 1.5e-3, 0.8e-3};
  return limits;
}

//! The node-aware grid of a 6-node cubic PTP2 path in cylinder lengths, about `points` points:
//! uniform within each segment, two points at each node (incoming and outgoing derivatives).
exmo::PathGrid cubic_node_grid(int points) {
  const exmo::ConfigurationPath path = exmo::ConfigurationPath::cubic({{1.0, 1.2, 1.0},
                                                                       {1.15, 1.35, 1.1},
                                                                       {1.1, 1.5, 1.2},
                                                                       {1.25, 1.4, 1.05},
                                                                       {1.3, 1.25, 1.15},
                                                                       {1.2, 1.3, 1.0}});
  exmo::PathGrid grid;
  const int per_segment = points / path.segments();
  for (int k = 0; k < path.segments(); ++k) {
    for (int j = 0; j <= per_segment; ++j) {
      const double s = k + static_cast<double>(j) / per_segment;
      const exmo::PathPoint point =
          path.at(s, j == per_segment ? exmo::Side::Before : exmo::Side::After);
      grid.s.push_back(s);
      grid.first.push_back(point.dq);
      grid.second.push_back(point.ddq);
    }
  }
  return grid;
}

void BM_TimeOptimal1000(benchmark::State& state) {
  const exmo::PathGrid grid = curved_grid(1000);
  const exmo::CylinderLimits limits = bench_limits();
  for (auto _ : state) {
    exmo::TimeLaw law = exmo::time_optimal(grid, limits);
    benchmark::DoNotOptimize(law);
  }
}
BENCHMARK(BM_TimeOptimal1000)->Unit(benchmark::kMicrosecond);

//! The solver alone on the node-aware grid of a cubic; items are grid points, so the
//! benchmark's items_per_second gives the cost per point at each N, and the fit of the time to
//! a · N (the `_BigO` and `_RMS` rows: a per point, and the fit's relative error) shows whether
//! it grows linearly.
void BM_TimeOptimalNodeGrid(benchmark::State& state) {
  const exmo::PathGrid grid = cubic_node_grid(static_cast<int>(state.range(0)));
  const exmo::CylinderLimits limits = bench_limits();
  for (auto _ : state) {
    exmo::TimeLaw law = exmo::time_optimal(grid, limits);
    benchmark::DoNotOptimize(law);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(grid.s.size()));
  state.SetComplexityN(static_cast<std::int64_t>(grid.s.size()));
}
BENCHMARK(BM_TimeOptimalNodeGrid)
    ->Arg(250)
    ->Arg(500)
    ->Arg(1000)
    ->Arg(2000)
    ->Arg(4000)
    ->Complexity(benchmark::oN)
    ->Unit(benchmark::kMicrosecond);

//! One straight rest-to-rest segment in cylinder lengths through time_optimal_law: the closed
//! form (the chord's caps, bang–coast–bang) with the kinematics of its one evaluation.
void BM_StraightSegmentClosedForm(benchmark::State& state) {
  const exmo::Machine machine = exmo::load_machine("exact");
  const exmo::Kinematics kinematics(machine);
  const exmo::ConfigurationDrivePath path(
      kinematics, exmo::ConfigurationPath::linear({{1.0, 1.2, 1.0}, {1.2, 1.4, 1.1}}),
      exmo::Space::Cylinders);
  const exmo::CylinderLimits limits = exmo::CylinderLimits::from(machine);
  for (auto _ : state) {
    exmo::TimeLaw law = exmo::time_optimal_law(path, limits, 100);
    benchmark::DoNotOptimize(law);
  }
}
BENCHMARK(BM_StraightSegmentClosedForm)->Unit(benchmark::kNanosecond);

}  // namespace
