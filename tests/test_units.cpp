// Quantities spelled as people write them (issue 17): `L/min`, `°`, `m/s^2`, `m/s²`, … read as
// the table's own symbols, and what is not a unit of the quantity still refused by name.
#include <gtest/gtest.h>

#include <numbers>
#include <string>

#include "exmo/core/error.hpp"
#include "exmo/core/units.hpp"

namespace {

using exmo::Dimension;
using exmo::parse_quantity;

constexpr double degree = std::numbers::pi / 180.0;

struct Spelling {
  const char* text;
  Dimension dimension;
  double si;
};

TEST(Units, SpellingsPeopleWriteReadAsTheirUnits) {
  for (const Spelling& s : {
           Spelling{"150 L/min", Dimension::Flow, 150e-3 / 60},
           Spelling{"150 l/min", Dimension::Flow, 150e-3 / 60},
           Spelling{"150L/min", Dimension::Flow, 150e-3 / 60},
           Spelling{"0.0025 m³/s", Dimension::Flow, 0.0025},
           Spelling{"0.0025 m^3/s", Dimension::Flow, 0.0025},
           Spelling{"30°", Dimension::Angle, 30 * degree},
           Spelling{"-30 °", Dimension::Angle, -30 * degree},
           Spelling{"30 deg", Dimension::Angle, 30 * degree},
           Spelling{"40 °/s", Dimension::AngularSpeed, 40 * degree},
           Spelling{"200 °/s²", Dimension::AngularAcceleration, 200 * degree},
           Spelling{"0.7 rad/s^2", Dimension::AngularAcceleration, 0.7},
           Spelling{"0.5 m/s^2", Dimension::Acceleration, 0.5},
           Spelling{"0.5 m/s²", Dimension::Acceleration, 0.5},
           Spelling{"500 mm/s²", Dimension::Acceleration, 0.5},
           Spelling{"150 mm/s", Dimension::Speed, 0.15},
           Spelling{"250 bar", Dimension::Pressure, 250e5},
           Spelling{"30 degrees", Dimension::Angle, 30 * degree},
           Spelling{"1 degree", Dimension::Angle, degree},
           Spelling{"150 lpm", Dimension::Flow, 150e-3 / 60},
           Spelling{"0.3 m/sec", Dimension::Speed, 0.3},
           Spelling{"300 mm/sec", Dimension::Speed, 0.3},
           Spelling{"20 deg/sec", Dimension::AngularSpeed, 20 * degree},
           Spelling{"2 sec", Dimension::Time, 2.0},
           Spelling{"10 in", Dimension::Length, 0.254},
           Spelling{"3 ft", Dimension::Length, 0.9144},
           // A site coordinate in US survey feet, 1200/3937 m, 2 ppm longer than the foot.
           Spelling{"3937 usft", Dimension::Coordinate, 1200.0},
           Spelling{"8765.2 m", Dimension::Coordinate, 8765.2},
       }) {
    EXPECT_DOUBLE_EQ(parse_quantity(s.text, s.dimension), s.si) << s.text;
  }
}

std::string message_of(const char* text, Dimension dimension) {
  try {
    parse_quantity(text, dimension);
  } catch (const exmo::Error& error) {
    EXPECT_EQ(error.kind(), exmo::ErrorKind::Value) << text;
    return error.what();
  }
  return "(accepted)";
}

TEST(Units, ASizeNoExcavatorHasIsRefusedNamingTheBound) {
  // Past the largest, after the unit is applied (1e306 kN/m would be Inf in SI).
  EXPECT_EQ(message_of("1e308", Dimension::Time),
            "'1e308' is outside the range of a time: its size must be at most 1e+06 s");
  EXPECT_EQ(message_of("-2e4 m", Dimension::Length),
            "'-2e4 m' is outside the range of a length: its size must be at most 10000 m");
  EXPECT_EQ(message_of("1e306 kN/m", Dimension::ForcePerLength),
            "'1e306 kN/m' is outside the range of a force per length: its size must be at most "
            "1e+09 N/m");
  // A national grid's northing is far beyond a length, but not beyond a coordinate.
  EXPECT_DOUBLE_EQ(parse_quantity("5000000 m", Dimension::Coordinate), 5e6);
  EXPECT_EQ(message_of("2e8 m", Dimension::Coordinate),
            "'2e8 m' is outside the range of a site coordinate: its size must be at most 1e+08 m");
  EXPECT_EQ(message_of("2e9", Dimension::Dimensionless),
            "'2e9' is outside the range of a number: its size must be at most 1e+09");
  // Nonzero and nearer 0 than the smallest.
  EXPECT_EQ(message_of("1e-300", Dimension::Time),
            "'1e-300' is outside the range of a time: a size below 1e-06 s must be 0");
  EXPECT_EQ(message_of("-1e-300 s", Dimension::Time),
            "'-1e-300 s' is outside the range of a time: a size below 1e-06 s must be 0");
  EXPECT_EQ(message_of("0.0001 ms", Dimension::Time),
            "'0.0001 ms' is outside the range of a time: a size below 1e-06 s must be 0");
  // The bounds themselves, and 0, read.
  EXPECT_DOUBLE_EQ(parse_quantity("1e6 s", Dimension::Time), 1e6);
  EXPECT_DOUBLE_EQ(parse_quantity("-1e6", Dimension::Time), -1e6);
  EXPECT_DOUBLE_EQ(parse_quantity("0.001 ms", Dimension::Time), 1e-6);
  EXPECT_DOUBLE_EQ(parse_quantity("0", Dimension::Time), 0.0);
  EXPECT_DOUBLE_EQ(parse_quantity("-0 mm", Dimension::Length), 0.0);
  EXPECT_DOUBLE_EQ(parse_quantity("1e-9", Dimension::Angle), 1e-9);  // eq. (7)'s step bound
  // The refusal carries the value and the bound it broke.
  try {
    parse_quantity("1e308", Dimension::Time);
    ADD_FAILURE() << "1e308 s was read";
  } catch (const exmo::Error& error) {
    EXPECT_EQ(error.kind(), exmo::ErrorKind::Value);
    EXPECT_EQ(error.context().value, 1e308);
    EXPECT_EQ(error.context().limit, 1e6);
  }
}

TEST(Units, AUnitOfAnotherQuantityIsRefusedAsTyped) {
  // An acceleration is not a speed, whichever way it is spelled; the message quotes the text.
  EXPECT_EQ(message_of("0.5 m/s²", Dimension::Speed),
            "unknown unit 'm/s²' in '0.5 m/s²': expected a speed (a number in SI, or a string "
            "with a unit: mm/s, m/s)");
  EXPECT_EQ(message_of("30°", Dimension::Length),
            "unknown unit '°' in '30°': expected a length (a number in SI, or a string with a "
            "unit: mm, cm, m, in, ft)");
  // Case still matters where it means something: milli-pascal is no unit here.
  EXPECT_EQ(message_of("2 mpa", Dimension::Pressure).substr(0, 25), "unknown unit 'mpa' in '2 ");
}

// The table the desk reads units by (GET /api/schema's `units`) is parse_quantity's own: every
// symbol it lists, after its spellings, reads as its factor.
TEST(Units, TheTableForOtherReadersIsTheParsersOwn) {
  for (const Dimension dimension : {Dimension::Length, Dimension::Angle, Dimension::Flow,
                                    Dimension::Speed, Dimension::AngularAcceleration}) {
    const auto units = exmo::units_of(dimension);
    ASSERT_FALSE(units.empty());
    for (const exmo::UnitSymbol& unit : units) {
      EXPECT_DOUBLE_EQ(parse_quantity("2 " + std::string(unit.symbol), dimension), 2 * unit.to_si)
          << unit.symbol;
    }
  }
  EXPECT_TRUE(exmo::units_of(Dimension::Dimensionless).empty());
  bool degree_sign = false;
  for (const auto& [written, read] : exmo::unit_spellings()) {
    degree_sign = degree_sign || (written == "°" && read == "deg");
  }
  EXPECT_TRUE(degree_sign);
}

}  // namespace
