// Quantities in files and on the command line: a bare number is SI, a string may carry a unit.
#pragma once

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace exmo {

//! The physical kind of a quantity, which decides the units it accepts.
enum class Dimension {
  Length,               //!< m; accepts mm, cm, m, in, ft
  Angle,                //!< rad; accepts deg (degree, degrees), rad
  Time,                 //!< s; accepts ms, s (sec)
  Flow,                 //!< m³/s; accepts l/min (lpm), m3/s
  Pressure,             //!< Pa; accepts bar, MPa, kPa, Pa
  Speed,                //!< m/s; accepts mm/s, m/s (mm/sec, m/sec)
  Acceleration,         //!< m/s²; accepts mm/s2, m/s2
  AngularSpeed,         //!< rad/s; accepts deg/s, rad/s (deg/sec, rad/sec)
  AngularAcceleration,  //!< rad/s²; accepts deg/s2, rad/s2
  Mass,                 //!< kg; accepts kg, t
  ForcePerLength,       //!< N/m; accepts N/m, kN/m
  Coordinate,           //!< m, a position on a site's survey grid; accepts mm, cm, m, in, ft, usft
  Dimensionless         //!< a plain number
};

//! Human-readable name and accepted units, for error messages ("a length (mm, cm, m)").
std::string describe(Dimension dimension);

//! Parses "2650 mm", "30 deg", "120 l/min" or "1.2" to SI; the symbols are also read as people
//! write them: `L/min`, `°`, `°/s`, `m/s^2`, `m/s²`, `m³/s`. Throws std::invalid_argument with a
//! message naming the text and the accepted units; rejects NaN and Inf, and a size outside the
//! kind's range (docs/formats.md "Quantities and units": a time at most 10⁶ s, and 0 or at least
//! 1 µs, say), naming the bound.
double parse_quantity(std::string_view text, Dimension dimension);

//! One symbol a quantity accepts, with its factor to SI.
struct UnitSymbol {
  std::string_view symbol;
  double to_si;
};
//! Every symbol `dimension` accepts as parse_quantity reads it (after unit_spellings()), its other
//! spellings (`degrees`, `lpm`, `m/sec`) included; none for a plain number.
std::vector<UnitSymbol> units_of(Dimension dimension);
//! The replacements parse_quantity makes in a symbol before it looks it up: `°` → `deg`,
//! `²` → `2`, `³` → `3`, `^` → nothing, `L` → `l`; for readers of its table elsewhere (the desk).
std::vector<std::pair<std::string_view, std::string_view>> unit_spellings();

}  // namespace exmo
