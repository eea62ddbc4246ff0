#include "errors.hpp"

#include "exmo/machine.hpp"
#include "exmo/plan.hpp"
#include "exmo/program.hpp"
#include "exmo/setpoints.hpp"

namespace exmo::app {

std::optional<InputError> input_error(const std::exception& error) {
  if (dynamic_cast<const UsageError*>(&error) || dynamic_cast<const MachineError*>(&error) ||
      dynamic_cast<const ProgramError*>(&error)) {
    return InputError{InputFault::Unreadable, error.what()};
  }
  if (dynamic_cast<const PlanError*>(&error) || dynamic_cast<const ValidationError*>(&error)) {
    return InputError{InputFault::Infeasible, error.what()};
  }
  return std::nullopt;
}

}  // namespace exmo::app
