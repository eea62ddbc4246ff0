// time_optimal on a 1,000-point grid, 3 cylinders, a curved path, with speed, acceleration and
// pump limits (target: under 0.25 ms), including the safety check between grid points.
#include <benchmark/benchmark.h>

#include <cmath>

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

void BM_TimeOptimal1000(benchmark::State& state) {
  const exmo::PathGrid grid = curved_grid(1000);
  exmo::CylinderLimits limits;
  limits.max_speed = {0.25, 0.30, 0.35};
  limits.max_acceleration = {1.0, 1.2, 1.5};
  limits.pump_flow_m3s = 2e-4;
  limits.extend_area = {3e-3, 2e-3, 1e-3};
  limits.retract_area = {2e-3, 1.5e-3, 0.8e-3};
  for (auto _ : state) {
    exmo::TimeLaw law = exmo::time_optimal(grid, limits);
    benchmark::DoNotOptimize(law);
  }
}
BENCHMARK(BM_TimeOptimal1000)->Unit(benchmark::kMicrosecond);

}  // namespace
