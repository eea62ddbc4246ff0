#include "exmo/methods/planner.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <string>
#include <type_traits>
#include <variant>

#include "exmo/methods/cpc.hpp"
#include "exmo/methods/cycle.hpp"
#include "exmo/methods/grade.hpp"
#include "exmo/methods/ptp1.hpp"
#include "exmo/methods/ptp2.hpp"
#include "exmo/methods/teach_in.hpp"

namespace exmo {

namespace {

//! The times at which the tip passes each node: each node's nearest row after the last node's.
std::vector<double> node_times(const SetPointTable& table, const std::vector<Vec2>& node_tips) {
  std::vector<double> times;
  std::size_t from = 0;
  for (const Vec2& node : node_tips) {
    std::size_t nearest = from;
    double distance = std::numeric_limits<double>::infinity();
    for (std::size_t i = from; i < table.rows.size(); ++i) {
      const double d = (Vec2(table.rows[i].tool.x, table.rows[i].tool.y) - node).norm();
      if (d < distance) {
        distance = d;
        nearest = i;
      }
    }
    times.push_back(table.rows[nearest].t);
    from = nearest;
  }
  return times;
}

//! Where a fence break is in the program's words: at a node or between two, else where the
//! teeth were.
std::string where_in_program(const Plan& plan, const FenceApproach& approach) {
  const std::vector<double> times = node_times(plan.table, plan.marks.node_tips);
  const double near = 2.0 * plan.table.sample_time;
  for (std::size_t k = 0; k < times.size(); ++k) {
    if (std::abs(approach.t - times[k]) <= near) return fmt::format(", at node {}", k);
    if (k + 1 < times.size() && approach.t < times[k + 1]) {
      return fmt::format(", between node {} and node {}", k, k + 1);
    }
  }
  return fmt::format(", with the teeth at ({:.3f}, {:.3f}) m", approach.tip.x(), approach.tip.y());
}

}  // namespace

Plan plan(const Program& program, const std::optional<Vec3>& current) {
  // The present position is honoured only where a program starts from it; elsewhere it is
  // refused rather than silently ignored.
  const bool starts_current =
      std::holds_alternative<Ptp2Program>(program.method) && program.ptp2().start_current;
  if (current && !starts_current) {
    throw PlanError(
        std::holds_alternative<Ptp2Program>(program.method)
            ? std::string("current position: the ptp2 program has no start: current, so the "
                          "fixture's present position would be ignored: add start: current or "
                          "leave it out")
            : fmt::format("current position: a {} program starts where its own path starts, not "
                          "at the fixture's present position (only ptp2's start: current does): "
                          "leave it out",
                          program.method_name()));
  }
  Plan result = std::visit(
      [&](const auto& method) -> Plan {
        using Method = std::decay_t<decltype(method)>;
        if constexpr (std::is_same_v<Method, Ptp1Program>) return plan_ptp1(program);
        if constexpr (std::is_same_v<Method, Ptp2Program>) return plan_ptp2(program, current);
        if constexpr (std::is_same_v<Method, TeachInProgram>) return plan_teach_in(program);
        if constexpr (std::is_same_v<Method, CpcProgram>) return plan_cpc(program);
        if constexpr (std::is_same_v<Method, CycleProgram>) return plan_cycle(program);
        if constexpr (std::is_same_v<Method, GradeProgram>) return plan_grade(program);
      },
      program.method);
  result.machine = program.machine;
  result.fences = program.fences;
  if (!program.fences.empty()) {
    try {
      result.summary.fences = check_fences(
          Kinematics(program.machine), result.table, program.fences,
          [&](const FenceApproach& approach) { return where_in_program(result, approach); });
    } catch (const FenceError& error) {
      throw PlanError(fmt::format("{}: {}", program.method_name(), error.what()), error);
    }
  }
  // The table's space decides; on a joint machine it is joints whatever the method planned in.
  result.summary.space = result.table.space;
  return result;
}

}  // namespace exmo
