// fk and ik per configuration (target: under 150 ns each), over a fixed set of valid poses.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "exmo/exmo.hpp"

namespace {

struct Workload {
  exmo::Kinematics kinematics{exmo::load_machine("exact")};
  std::vector<exmo::Vec3> lengths;
  std::vector<exmo::ToolPose> poses;

  Workload() {
    std::mt19937_64 random(1);
    const exmo::Vec3 low = kinematics.machine().min_lengths();
    const exmo::Vec3 span = kinematics.machine().max_lengths() - low;
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    for (int i = 0; i < 1024; ++i) {
      const exmo::Vec3 l =
          low + span.cwiseProduct(exmo::Vec3(unit(random), unit(random), unit(random)));
      exmo::Vec3 joints;
      kinematics.joints_from_cylinders(l, joints);
      lengths.push_back(l);
      poses.push_back(kinematics.tool_from_joints(joints));
    }
  }
};

const Workload& workload() {
  static const Workload instance;
  return instance;
}

void BM_FkCylindersToTool(benchmark::State& state) {
  const Workload& w = workload();
  std::size_t i = 0;
  for (auto _ : state) {
    exmo::Vec3 joints;
    exmo::ToolPose pose;
    benchmark::DoNotOptimize(w.kinematics.tool_from_cylinders(w.lengths[i++ & 1023], joints, pose));
    benchmark::DoNotOptimize(pose);
  }
}
BENCHMARK(BM_FkCylindersToTool);

void BM_IkToolToCylinders(benchmark::State& state) {
  const Workload& w = workload();
  std::size_t i = 0;
  for (auto _ : state) {
    exmo::Vec3 lengths;
    benchmark::DoNotOptimize(w.kinematics.cylinders_from_tool(w.poses[i++ & 1023], lengths));
    benchmark::DoNotOptimize(lengths);
  }
}
BENCHMARK(BM_IkToolToCylinders);

void BM_Jacobians(benchmark::State& state) {
  const Workload& w = workload();
  std::size_t i = 0;
  for (auto _ : state) {
    exmo::Vec3 joints;
    w.kinematics.joints_from_cylinders(w.lengths[i++ & 1023], joints);
    benchmark::DoNotOptimize(w.kinematics.cylinder_jacobian(joints));
    benchmark::DoNotOptimize(w.kinematics.tool_jacobian(joints));
  }
}
BENCHMARK(BM_Jacobians);

}  // namespace
