#include "errors.hpp"

namespace exmo::app {

std::optional<InputError> input_error(const std::exception& error) {
  const auto* input = dynamic_cast<const Error*>(&error);
  if (!input) return std::nullopt;
  return InputError{is_infeasible(input->kind()) ? InputFault::Infeasible : InputFault::Unreadable,
                    input->what(), input->kind(), input->context()};
}

}  // namespace exmo::app
