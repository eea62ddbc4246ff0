// The cost of checking fences against planning (target: at most 10% of planning time): a
// program of each method planned without fences, and its table checked against five fences, one
// of each type, that it clears (every period is bounded, the nearest ones searched).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cstddef>
#include <string>
#include <vector>

#include "exmo/exmo.hpp"

namespace {

exmo::Program example(const std::string& name) {
  return exmo::load_program(std::string(EXMO_SOURCE_DIR) + "/examples/" + name + ".yaml");
}

//! One fence of each type, each 2 cm beyond the farthest reach toward it of any guarded part
//! (every one is guarded), so that the search works where it is hardest: close to every fence.
exmo::Fences near_fences(const exmo::Plan& plan) {
  double top = -1e9, bottom = 1e9, front = -1e9, back = 1e9;
  const std::vector<exmo::Vec2> outline = exmo::bucket_outline(plan.machine);
  exmo::FixtureOutline fixture;
  for (const exmo::SetPoint& row : plan.table.rows) {
    exmo::fixture_outline(plan.machine, outline, row.joints, fixture);
    std::vector<exmo::Vec2> points{fixture.arm_pin, fixture.bucket_pin, fixture.teeth};
    points.insert(points.end(), fixture.bucket.begin(),
                  fixture.bucket.begin() + static_cast<std::ptrdiff_t>(fixture.bucket_vertices));
    for (const exmo::Vec2& p : points) {
      top = std::max(top, p.y());
      bottom = std::min(bottom, p.y());
      front = std::max(front, p.x());
      back = std::min(back, p.x());
    }
  }
  exmo::Fences fences;
  fences.fences = {
      {exmo::FenceType::Ceiling, top + 0.02, {}},
      {exmo::FenceType::Floor, bottom - 0.02, {}},
      {exmo::FenceType::FrontWall, front + 0.02, {}},
      {exmo::FenceType::CabWall, back - 0.02, {}},
      {exmo::FenceType::Zone,
       0.0,
       {{front + 0.02, bottom}, {front + 0.2, bottom}, {front + 0.2, top}, {front + 0.02, top}}}};
  return fences;
}

void BM_Plan(benchmark::State& state, const std::string& name) {
  const exmo::Program program = example(name);
  for (auto _ : state) benchmark::DoNotOptimize(exmo::plan(program));
}

void BM_CheckFences(benchmark::State& state, const std::string& name) {
  const exmo::Program program = example(name);
  const exmo::Plan plan = exmo::plan(program);
  const exmo::Fences fences = near_fences(plan);
  const exmo::Kinematics kinematics(program.machine);
  for (auto _ : state) {
    benchmark::DoNotOptimize(exmo::check_fences(kinematics, plan.table, fences));
  }
  state.counters["rows"] = static_cast<double>(plan.table.rows.size());
}

}  // namespace

BENCHMARK_CAPTURE(BM_Plan, ptp1_fig1, std::string("ptp1-fig1"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CheckFences, ptp1_fig1, std::string("ptp1-fig1"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Plan, ptp2_fig4, std::string("ptp2-fig4"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CheckFences, ptp2_fig4, std::string("ptp2-fig4"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Plan, teach_in_cycle, std::string("teach-in-cycle"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CheckFences, teach_in_cycle, std::string("teach-in-cycle"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Plan, cpc_fig7, std::string("cpc-fig7"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CheckFences, cpc_fig7, std::string("cpc-fig7"))->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Plan, cycle_trench, std::string("cycle-trench"))
    ->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_CheckFences, cycle_trench, std::string("cycle-trench"))
    ->Unit(benchmark::kMillisecond);
