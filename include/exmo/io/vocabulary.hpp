// The names a program file gives each of its enums (methods, timing modes, interpolations, spaces,
// fault kinds, drives) and the kinds of exmo::Error, in the enums' order, taken from the same
// name functions the readers and writers use: for a front end to offer them (`GET /api/schema`)
// without a second copy of the lists.
#pragma once

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "exmo/core/machine.hpp"

namespace exmo {

//! "cylinders" or "joints", as program and machine files spell a space.
std::string_view space_name(Space space);

std::vector<std::string> method_names();         //!< "ptp1", …, "cycle", "grade"
std::vector<std::string> timing_mode_names();    //!< `timing.mode`: "proportional", …
std::vector<std::string> interpolation_names();  //!< "linear", "blend", "cubic"
std::vector<std::string> space_names();          //!< "cylinders", "joints"
std::vector<std::string> fault_kind_names();     //!< `faults[k].kind`: "pump_drop", …, "estop"
std::vector<std::string> drive_names();          //!< "boom", "arm", "bucket"
std::vector<std::string> error_kind_names();     //!< exmo::Error's kinds: "syntax", …, "limit"

//! The units values may carry, as units.hpp reads them: {quantities: {length: {description,
//! units: {mm: 0.001, …}}, angle: …}, spellings: [["°", "deg"], …]}, for a front end to read
//! "2700 mm" as the files do.
nlohmann::json units_json();

//! All of them: {methods, timing_modes, interpolations, spaces, fault_kinds, drives,
//! error_kinds, units}, each a list of names; error_kinds as {name, infeasible}; units as
//! units_json().
nlohmann::json vocabulary_json();

}  // namespace exmo
