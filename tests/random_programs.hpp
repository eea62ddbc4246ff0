// Random programs on `exact` for the closed-loop tests: PTP2 nodes inside the strokes, PTP1 and
// CPC cuts in the work space, half of them with a smaller pump, each planned at its limits.
#pragma once

#include <fmt/format.h>

#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <variant>

#include "exmo/exmo.hpp"

namespace exmo::testing {

using Vec3 = exmo::Vec3;

//! Random PTP2 nodes inside the strokes, or PTP1 and CPC cuts in the work space.
class RandomPrograms {
 public:
  explicit RandomPrograms(std::uint64_t seed = 2026) : random(seed) {}

  exmo::Machine machine{exmo::load_machine("exact")};
  exmo::Kinematics kinematics{machine};
  std::mt19937_64 random;
  std::uniform_real_distribution<double> unit{0.0, 1.0};

  Vec3 random_lengths() {
    const Vec3 low = machine.min_lengths(), span = machine.max_lengths() - low;
    return low + 0.05 * span +
           0.9 * span.cwiseProduct(Vec3(unit(random), unit(random), unit(random)));
  }
  exmo::ToolPose tool_at(const Vec3& lengths) {
    Vec3 joints;
    exmo::ToolPose pose;
    kinematics.tool_from_cylinders(lengths, joints, pose);
    return pose;
  }
  exmo::Program base() {
    exmo::Program program;
    program.machine = machine;
    program.limits = machine.hydraulics;
    // Half the programs with a smaller pump, where it is the pump that limits.
    if (unit(random) < 0.5) program.limits.pump_flow_m3s *= 0.4 + 0.6 * unit(random);
    return program;
  }

  exmo::Program random_ptp2(exmo::TimingMode mode) {
    exmo::Program program = base();
    exmo::Ptp2Program ptp2;
    ptp2.timing.mode = mode;
    const int nodes = 2 + static_cast<int>(unit(random) * 4);
    for (int k = 0; k < nodes; ++k) ptp2.points.push_back(random_lengths());
    const double pick = unit(random);
    if (mode != exmo::TimingMode::Pump) {
      ptp2.interpolation = pick < 0.4   ? exmo::Interpolation::Linear
                           : pick < 0.7 ? exmo::Interpolation::Blend
                                        : exmo::Interpolation::Cubic;
    }
    if (mode == exmo::TimingMode::Proportional || mode == exmo::TimingMode::Conventional) {
      ptp2.interpolation = exmo::Interpolation::Cubic;
      ptp2.timing.total_time = 1.0;  // raised below to the minimum feasible
    }
    program.method = ptp2;
    return program;
  }

  exmo::Program random_ptp1() {
    exmo::Program program = base();
    exmo::Ptp1Program ptp1;
    const exmo::ToolPose start = tool_at(random_lengths()), end = tool_at(random_lengths());
    const double heading = std::atan2(end.y - start.y, end.x - start.x);
    for (const double f : {0.0, 0.5, 1.0}) {
      const double phi = start.phi + f * (end.phi - start.phi);
      ptp1.points.push_back({start.x + f * (end.x - start.x), start.y + f * (end.y - start.y),
                             0.05 + 0.3 * unit(random), heading, phi - heading});
    }
    ptp1.total_time = 1.0;  // raised below to the minimum feasible
    program.method = ptp1;
    return program;
  }

  exmo::Program random_cpc() {
    exmo::Program program = base();
    exmo::CpcProgram cpc;
    const double y = -1.3 + 0.7 * unit(random), from = 1.7 + 0.9 * unit(random);
    const double to = from - 0.3 - 0.5 * unit(random);
    cpc.path = exmo::ToolPath::line({from, y}, {to, y});
    cpc.speed = 0.05 + 0.3 * unit(random);
    cpc.cutting_angle = 0.2 + 0.4 * unit(random);
    program.method = cpc;
    return program;
  }

  //! Plans `program`; a total time too short is raised to the minimum the planner names, so the
  //! plan is at its limits. Nothing when the program cannot be planned at all.
  std::optional<exmo::Plan> plan_at_limits(exmo::Program& program) {
    for (int attempt = 0; attempt < 2; ++attempt) {
      try {
        return exmo::plan(program);
      } catch (const exmo::PlanError& error) {
        const exmo::ErrorContext& context = error.context();
        if (attempt > 0 || !context.limit || context.key.find("total_time") == std::string::npos)
          return std::nullopt;
        if (auto* ptp1 = std::get_if<exmo::Ptp1Program>(&program.method))
          ptp1->total_time = *context.limit;
        if (auto* ptp2 = std::get_if<exmo::Ptp2Program>(&program.method))
          ptp2->timing.total_time = *context.limit;
      }
    }
    return std::nullopt;
  }

  //! The n-th program of a run: 60% PTP2 (the timing modes in turn), 20% PTP1, 20% CPC.
  exmo::Program pick(int n) {
    const double pick = unit(random);
    if (pick < 0.6) {
      constexpr exmo::TimingMode modes[] = {
          exmo::TimingMode::TimeOptimal,  exmo::TimingMode::Pump,
          exmo::TimingMode::Trapezoid,    exmo::TimingMode::CylinderSpeed,
          exmo::TimingMode::Proportional, exmo::TimingMode::Conventional};
      return random_ptp2(modes[n % 6]);
    }
    return pick < 0.8 ? random_ptp1() : random_cpc();
  }

  //! What a failure message says of run `n`: the method, its timing and path, a PTP2's nodes
  //! and the pump.
  static std::string describe(int n, const exmo::Program& program, const exmo::Plan& plan) {
    std::string what = "run " + std::to_string(n) + " (" + std::string(program.method_name()) +
                       ", " + plan.summary.timing + ", " + plan.summary.path + ")";
    if (const auto* ptp2 = std::get_if<exmo::Ptp2Program>(&program.method)) {
      for (const Vec3& p : ptp2->points)
        what += fmt::format(" [{:.6f},{:.6f},{:.6f}]", p[0], p[1], p[2]);
      what += fmt::format(" pump {:.6f} l/min", program.limits.pump_flow_m3s * 60e3);
    }
    return what;
  }
};

}  // namespace exmo::testing
