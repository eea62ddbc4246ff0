#include "exmo/core/units.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "exmo/core/error.hpp"

namespace exmo {
namespace {

struct Unit {
  std::string_view symbol;
  double to_si;
  //! Another spelling of a unit before it in the list, read but not listed in messages.
  bool alias{false};
};

struct DimensionInfo {
  std::string_view name;
  std::array<Unit, 8> units;  // empty symbols pad the list
};

constexpr double degree = std::numbers::pi / 180.0;
constexpr double inch = 0.0254, foot = 0.3048, us_survey_foot = 1200.0 / 3937.0;

constexpr DimensionInfo info(Dimension dimension) {
  switch (dimension) {
    case Dimension::Length:
      return {"a length", {{{"mm", 1e-3}, {"cm", 1e-2}, {"m", 1.0}, {"in", inch}, {"ft", foot}}}};
    case Dimension::Angle:
      return {
          "an angle",
          {{{"deg", degree}, {"rad", 1.0}, {"degree", degree, true}, {"degrees", degree, true}}}};
    case Dimension::Time:
      return {"a time", {{{"ms", 1e-3}, {"s", 1.0}, {"sec", 1.0, true}}}};
    case Dimension::Flow:
      return {"a flow", {{{"l/min", 1e-3 / 60.0}, {"m3/s", 1.0}, {"lpm", 1e-3 / 60.0, true}}}};
    case Dimension::Pressure:
      return {"a pressure", {{{"bar", 1e5}, {"MPa", 1e6}, {"kPa", 1e3}, {"Pa", 1.0}}}};
    case Dimension::Speed:
      return {"a speed",
              {{{"mm/s", 1e-3}, {"m/s", 1.0}, {"mm/sec", 1e-3, true}, {"m/sec", 1.0, true}}}};
    case Dimension::Acceleration:
      return {"an acceleration", {{{"mm/s2", 1e-3}, {"m/s2", 1.0}}}};
    case Dimension::AngularSpeed:
      return {
          "an angular speed",
          {{{"deg/s", degree}, {"rad/s", 1.0}, {"deg/sec", degree, true}, {"rad/sec", 1.0, true}}}};
    case Dimension::AngularAcceleration:
      return {"an angular acceleration", {{{"deg/s2", degree}, {"rad/s2", 1.0}}}};
    case Dimension::Mass:
      return {"a mass", {{{"kg", 1.0}, {"t", 1e3}}}};
    case Dimension::ForcePerLength:
      return {"a force per length", {{{"N/m", 1.0}, {"kN/m", 1e3}}}};
    case Dimension::Coordinate:
      return {"a site coordinate",
              {{{"mm", 1e-3},
                {"cm", 1e-2},
                {"m", 1.0},
                {"in", inch},
                {"ft", foot},
                {"usft", us_survey_foot}}}};
    case Dimension::Dimensionless:
      break;
  }
  return {"a number", {}};
}

std::string_view trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t");
  return text.substr(first, last - first + 1);
}

//! The symbol as the table above spells it: the spellings people also write, `L/min` for l/min,
//! `°` for deg, `m/s^2` and `m/s²` for m/s2, `m³/s` for m3/s, folded onto it.
constexpr std::array<std::pair<std::string_view, std::string_view>, 5> spellings{
    {{"°", "deg"}, {"²", "2"}, {"³", "3"}, {"^", ""}, {"L", "l"}}};

std::string canonical_symbol(std::string_view symbol) {
  std::string canonical;
  for (std::size_t k = 0; k < symbol.size();) {
    const auto* found = std::find_if(spellings.begin(), spellings.end(), [&](const auto& spelling) {
      return symbol.substr(k).starts_with(spelling.first);
    });
    if (found == spellings.end()) {
      canonical += symbol[k++];
    } else {
      canonical += found->second;
      k += found->first.size();
    }
  }
  return canonical;
}

//! The range of sizes exmo reads of a kind of quantity, in SI. A size above `largest` or nonzero
//! below `smallest` is no excavator's (a 10 km boom, a 1e-300 s motion): exmo would overflow or
//! divide by nearly 0 in its use, so the reader refuses it.
struct SizeRange {
  std::string_view si;  //!< the SI unit's symbol; empty for a number
  double smallest, largest;
};

constexpr SizeRange size_range(Dimension dimension) {
  switch (dimension) {
    case Dimension::Length:
      return {"m", 1e-9, 1e4};
    case Dimension::Angle:
      return {"rad", 1e-12, 1e4};
    case Dimension::Time:
      return {"s", 1e-6, 1e6};
    case Dimension::Flow:
      return {"m3/s", 1e-9, 10.0};
    case Dimension::Pressure:
      return {"Pa", 1e-3, 1e10};
    case Dimension::Speed:
      return {"m/s", 1e-9, 1e3};
    case Dimension::Acceleration:
      return {"m/s2", 1e-9, 1e5};
    case Dimension::AngularSpeed:
      return {"rad/s", 1e-9, 1e3};
    case Dimension::AngularAcceleration:
      return {"rad/s2", 1e-9, 1e5};
    case Dimension::Mass:
      return {"kg", 1e-6, 1e7};
    case Dimension::ForcePerLength:
      return {"N/m", 1e-6, 1e9};
    case Dimension::Coordinate:  // a national grid's northing reaches 10^7 m
      return {"m", 1e-9, 1e8};
    case Dimension::Dimensionless:
      break;
  }
  return {"", 1e-9, 1e9};
}

//! `value` (SI), or a refusal of a size outside its kind's range naming the text and the bound.
double checked_size(std::string_view text, double value, Dimension dimension) {
  const SizeRange range = size_range(dimension);
  const std::string_view name = info(dimension).name;
  const std::string unit = range.si.empty() ? "" : fmt::format(" {}", range.si);
  if (std::abs(value) > range.largest) {
    throw Error(ErrorKind::Value,
                fmt::format("'{}' is outside the range of {}: its size must be at most {:g}{}",
                            std::string(text), name, range.largest, unit),
                ErrorContext::of_value(value, range.largest));
  }
  if (value != 0.0 && std::abs(value) < range.smallest) {
    throw Error(ErrorKind::Value,
                fmt::format("'{}' is outside the range of {}: a size below {:g}{} must be 0",
                            std::string(text), name, range.smallest, unit),
                ErrorContext::of_value(value, range.smallest));
  }
  return value;
}

}  // namespace

std::string describe(Dimension dimension) {
  const DimensionInfo dim = info(dimension);
  std::string units;
  for (const Unit& unit : dim.units) {
    if (unit.symbol.empty() || unit.alias) continue;
    units += units.empty() ? "" : ", ";
    units += unit.symbol;
  }
  if (units.empty()) return std::string(dim.name);
  return fmt::format("{} (a number in SI, or a string with a unit: {})", dim.name, units);
}

double parse_quantity(std::string_view text, Dimension dimension) {
  const std::string_view body = trim(text);
  double value = 0.0;
  const auto [end, error] = std::from_chars(body.data(), body.data() + body.size(), value);
  if (error != std::errc{} || end == body.data()) {
    throw Error(ErrorKind::Value,
                fmt::format("'{}' is not {}", std::string(text), describe(dimension)));
  }
  if (!std::isfinite(value)) {
    throw Error(ErrorKind::Value, fmt::format("'{}' is not finite", std::string(text)));
  }
  const std::string_view symbol = trim(body.substr(static_cast<std::size_t>(end - body.data())));
  if (symbol.empty()) return checked_size(text, value, dimension);
  const std::string canonical = canonical_symbol(symbol);
  for (const Unit& unit : info(dimension).units) {
    if (!unit.symbol.empty() && unit.symbol == canonical) {
      return checked_size(text, value * unit.to_si, dimension);
    }
  }
  throw Error(ErrorKind::Value,
              fmt::format("unknown unit '{}' in '{}': expected {}", std::string(symbol),
                          std::string(text), describe(dimension)));
}

std::vector<UnitSymbol> units_of(Dimension dimension) {
  std::vector<UnitSymbol> units;
  for (const Unit& unit : info(dimension).units) {
    if (!unit.symbol.empty()) units.push_back({unit.symbol, unit.to_si});
  }
  return units;
}

std::vector<std::pair<std::string_view, std::string_view>> unit_spellings() {
  return {spellings.begin(), spellings.end()};
}

}  // namespace exmo
