#include "exmo/core/error.hpp"

#include <algorithm>
#include <array>
#include <vector>

namespace exmo {

std::string_view name(ErrorKind kind) {
  constexpr std::array<std::string_view, 6> names{"syntax",      "key",         "value",
                                                  "unsupported", "unreachable", "limit"};
  return names[static_cast<int>(kind)];
}

bool is_infeasible(ErrorKind kind) {
  return kind == ErrorKind::Unreachable || kind == ErrorKind::Limit;
}

namespace {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace

std::string_view nearest_name(std::string_view typed, const std::vector<std::string_view>& names) {
  std::string_view nearest;
  std::size_t best = 0;
  for (const std::string_view name : names) {
    const std::size_t distance = edit_distance(typed, name);
    const std::size_t allowed = std::max<std::size_t>(1, std::max(typed.size(), name.size()) / 3);
    if (distance <= allowed && (nearest.empty() || distance < best)) {
      nearest = name;
      best = distance;
    }
  }
  return nearest;
}

}  // namespace exmo
