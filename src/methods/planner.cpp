#include "exmo/methods/planner.hpp"

#include <type_traits>
#include <variant>

#include "exmo/methods/cpc.hpp"
#include "exmo/methods/cycle.hpp"
#include "exmo/methods/ptp1.hpp"
#include "exmo/methods/ptp2.hpp"
#include "exmo/methods/teach_in.hpp"

namespace exmo {

Plan plan(const Program& program, const std::optional<Vec3>& current) {
  Plan result = std::visit(
      [&](const auto& method) -> Plan {
        using Method = std::decay_t<decltype(method)>;
        if constexpr (std::is_same_v<Method, Ptp1Program>) return plan_ptp1(program);
        if constexpr (std::is_same_v<Method, Ptp2Program>) return plan_ptp2(program, current);
        if constexpr (std::is_same_v<Method, TeachInProgram>) return plan_teach_in(program);
        if constexpr (std::is_same_v<Method, CpcProgram>) return plan_cpc(program);
        if constexpr (std::is_same_v<Method, CycleProgram>) return plan_cycle(program);
      },
      program.method);
  result.machine = program.machine;
  // The table's space decides; on a joint machine it is joints whatever the method planned in.
  result.summary.space = result.table.space;
  return result;
}

}  // namespace exmo
