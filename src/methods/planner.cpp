#include "exmo/methods/planner.hpp"

#include <fmt/format.h>

#include <type_traits>
#include <variant>

#include "exmo/methods/cpc.hpp"
#include "exmo/methods/cycle.hpp"
#include "exmo/methods/grade.hpp"
#include "exmo/methods/ptp1.hpp"
#include "exmo/methods/ptp2.hpp"
#include "exmo/methods/teach_in.hpp"

namespace exmo {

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
  // The table's space decides; on a joint machine it is joints whatever the method planned in.
  result.summary.space = result.table.space;
  return result;
}

}  // namespace exmo
