// Quantities in files and on the command line: a bare number is SI, a string may carry a unit.
#pragma once

#include <string>
#include <string_view>

namespace exmo {

//! The physical kind of a quantity, which decides the units it accepts.
enum class Dimension {
  Length,               //!< m; accepts mm, cm, m
  Angle,                //!< rad; accepts deg, rad
  Time,                 //!< s; accepts ms, s
  Flow,                 //!< m³/s; accepts l/min, m3/s
  Pressure,             //!< Pa; accepts bar, MPa, kPa, Pa
  Speed,                //!< m/s; accepts mm/s, m/s
  Acceleration,         //!< m/s²; accepts mm/s2, m/s2
  AngularSpeed,         //!< rad/s; accepts deg/s, rad/s
  AngularAcceleration,  //!< rad/s²; accepts deg/s2, rad/s2
  Mass,                 //!< kg; accepts kg, t
  ForcePerLength,       //!< N/m; accepts N/m, kN/m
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

}  // namespace exmo
