#include "exmo/core/error.hpp"

#include <array>

namespace exmo {

std::string_view name(ErrorKind kind) {
  constexpr std::array<std::string_view, 6> names{"syntax",      "key",         "value",
                                                  "unsupported", "unreachable", "limit"};
  return names[static_cast<int>(kind)];
}

bool is_infeasible(ErrorKind kind) {
  return kind == ErrorKind::Unreachable || kind == ErrorKind::Limit;
}

}  // namespace exmo
