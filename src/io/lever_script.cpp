#include "exmo/io/lever_script.hpp"

#include <cmath>

namespace exmo {

std::optional<LeverRowFault> lever_row_fault(const LeverScript& script, double t,
                                             const Vec3& levers) {
  for (const Drive drive : drives) {
    const double lever = levers[index(drive)];
    if (!(std::abs(lever) <= 1.0)) {
      return LeverRowFault{LeverRowFault::What::LeverOutside, drive, lever, 0.0};
    }
  }
  if (!script.times.empty() && !(t > script.times.back())) {
    return LeverRowFault{LeverRowFault::What::TimeNotAfter, Drive::Boom, t, script.times.back()};
  }
  return std::nullopt;
}

}  // namespace exmo
