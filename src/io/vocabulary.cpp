#include "exmo/io/vocabulary.hpp"

#include <utility>
#include <variant>

#include "exmo/core/error.hpp"
#include "exmo/core/path.hpp"
#include "exmo/core/units.hpp"
#include "exmo/methods/program.hpp"
#include "exmo/sim/hydraulics.hpp"

namespace exmo {
namespace {

//! The names of an enum's values from `first` to `last`, which must be consecutive.
template <class Enum, class Name>
std::vector<std::string> names_of(Enum first, Enum last, Name name_of) {
  std::vector<std::string> names;
  for (int k = static_cast<int>(first); k <= static_cast<int>(last); ++k) {
    names.emplace_back(name_of(static_cast<Enum>(k)));
  }
  return names;
}

template <std::size_t... Index>
std::vector<std::string> method_names_of(std::index_sequence<Index...>) {
  return {std::string(method_name(MethodProgram(std::in_place_index<Index>)))...};
}

//! The quantities a file's values have, by the names the program schema gives them ($defs).
constexpr std::pair<Dimension, std::string_view> quantity_names[] = {
    {Dimension::Length, "length"},
    {Dimension::Angle, "angle"},
    {Dimension::Time, "time"},
    {Dimension::Flow, "flow"},
    {Dimension::Pressure, "pressure"},
    {Dimension::Speed, "speed"},
    {Dimension::Acceleration, "acceleration"},
    {Dimension::AngularSpeed, "angular_speed"},
    {Dimension::AngularAcceleration, "angular_acceleration"},
    {Dimension::Mass, "mass"},
    {Dimension::ForcePerLength, "force_per_length"}};

}  // namespace

nlohmann::json units_json() {
  nlohmann::json quantities = nlohmann::json::object();
  for (const auto& [dimension, quantity] : quantity_names) {
    nlohmann::json symbols = nlohmann::json::object();
    for (const UnitSymbol& unit : units_of(dimension))
      symbols[std::string(unit.symbol)] = unit.to_si;
    quantities[std::string(quantity)] = {{"description", describe(dimension)}, {"units", symbols}};
  }
  nlohmann::json spellings = nlohmann::json::array();
  for (const auto& [written, read] : unit_spellings()) spellings.push_back({written, read});
  return {{"quantities", quantities}, {"spellings", spellings}};
}

std::string_view space_name(Space space) { return space == Space::Joints ? "joints" : "cylinders"; }

std::vector<std::string> method_names() {
  return method_names_of(std::make_index_sequence<std::variant_size_v<MethodProgram>>());
}

std::vector<std::string> timing_mode_names() {
  return names_of(TimingMode::Proportional, TimingMode::TimeOptimal,
                  [](TimingMode mode) { return name(mode); });
}

std::vector<std::string> interpolation_names() {
  return names_of(Interpolation::Linear, Interpolation::Cubic,
                  [](Interpolation interpolation) { return name(interpolation); });
}

std::vector<std::string> space_names() {
  return names_of(Space::Cylinders, Space::Joints, space_name);
}

std::vector<std::string> fault_kind_names() {
  return names_of(FaultKind::PumpDrop, FaultKind::EmergencyStop,
                  [](FaultKind kind) { return name(kind); });
}

std::vector<std::string> drive_names() {
  std::vector<std::string> names;
  for (const Drive drive : drives) names.emplace_back(name(drive));
  return names;
}

std::vector<std::string> error_kind_names() {
  return names_of(ErrorKind::Syntax, ErrorKind::Limit, [](ErrorKind kind) { return name(kind); });
}

nlohmann::json vocabulary_json() {
  nlohmann::json error_kinds = nlohmann::json::array();
  for (int k = static_cast<int>(ErrorKind::Syntax); k <= static_cast<int>(ErrorKind::Limit); ++k) {
    const auto kind = static_cast<ErrorKind>(k);
    error_kinds.push_back({{"name", name(kind)}, {"infeasible", is_infeasible(kind)}});
  }
  return {{"methods", method_names()},
          {"timing_modes", timing_mode_names()},
          {"interpolations", interpolation_names()},
          {"spaces", space_names()},
          {"fault_kinds", fault_kind_names()},
          {"drives", drive_names()},
          {"error_kinds", error_kinds},
          {"units", units_json()}};
}

}  // namespace exmo
