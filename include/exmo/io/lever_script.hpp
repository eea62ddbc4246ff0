// The rules of an operator's lever script (exmo/sim/manual_control.hpp's LeverScript), whoever
// reads it: a CSV (load_lever_script) or a request's columns (`POST /api/teach`). Each reader
// names the row and the column at fault in its own terms; the rules are these.
#pragma once

#include <cstddef>
#include <optional>

#include "exmo/core/machine.hpp"
#include "exmo/sim/manual_control.hpp"

namespace exmo {

//! The fewest rows a lever script has: a lever is held linear between two rows.
constexpr std::size_t min_lever_rows{2};

//! Why a row may not follow a script's rows.
struct LeverRowFault {
  enum class What {
    LeverOutside,  //!< a lever outside [−1, 1]
    TimeNotAfter   //!< a time not after the previous row's
  };
  What what{What::LeverOutside};
  Drive drive{Drive::Boom};  //!< LeverOutside: the first such lever
  double value{0.0};         //!< the lever, or the time (s)
  double previous{0.0};      //!< TimeNotAfter: the previous row's time, s
};

//! The first fault of the row (t, levers) after `script`'s rows: a lever outside [−1, 1] (boom,
//! arm, bucket), then a time not after the last row's; nothing when the row may follow.
std::optional<LeverRowFault> lever_row_fault(const LeverScript& script, double t,
                                             const Vec3& levers);

}  // namespace exmo
