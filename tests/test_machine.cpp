#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "exmo/exmo.hpp"

namespace {

std::string preset_text() {
  std::ifstream in(std::string(EXMO_SOURCE_DIR) + "/machines/exact.yaml");
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

//! The exact preset with `from` replaced by `to` (which must occur), written to a temp file.
std::filesystem::path edited_preset(const std::string& from, const std::string& to) {
  std::string text = preset_text();
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test edit not found: " << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  const auto path =
      std::filesystem::temp_directory_path() /
      ("exmo_machine_" + std::to_string(std::hash<std::string>{}(from + to)) + ".yaml");
  std::ofstream(path) << text;
  return path;
}

std::string load_error(const std::filesystem::path& path) {
  try {
    exmo::load_machine_file(path);
  } catch (const exmo::MachineError& error) {
    return error.what();
  }
  return "(no error)";
}

//! Expects loading to fail with `file:line: key: ...message...`.
void expect_error(const std::string& from, const std::string& to, int line, const std::string& key,
                  const std::string& message) {
  const auto path = edited_preset(from, to);
  const std::string error = load_error(path);
  const std::string where = path.string() + ":" + std::to_string(line) + ": " + key + ": ";
  EXPECT_EQ(error.rfind(where, 0), 0u) << error;
  EXPECT_NE(error.find(message), std::string::npos) << error;
}

TEST(MachineFile, ExactPresetLoadsWithItsNumbers) {
  const exmo::Machine m = exmo::load_machine("exact");
  EXPECT_EQ(m.name, "eXact arm");
  EXPECT_DOUBLE_EQ(m.ground_y, -0.95737);
  EXPECT_DOUBLE_EQ(m.boom_length, 2.050);
  EXPECT_DOUBLE_EQ(m.rocker_pivot.x(), 0.880);
  EXPECT_DOUBLE_EQ(m.cylinder(exmo::Drive::Bucket).max_length, 1.260);
  EXPECT_EQ(m.assembly[1], exmo::Assembly::Cw);
  EXPECT_TRUE(m.hydraulics.given);
  EXPECT_NEAR(m.hydraulics.pump_flow_m3s, 40e-3 / 60.0, 1e-15);
  EXPECT_NEAR(m.cylinder(exmo::Drive::Boom).piston_area(), M_PI / 4 * 0.063 * 0.063, 1e-15);
  EXPECT_NEAR(m.cylinder(exmo::Drive::Boom).annulus_area(),
              M_PI / 4 * (0.063 * 0.063 - 0.035 * 0.035), 1e-15);
  EXPECT_NE(m.source.find("assumptions"), std::string::npos);
}

TEST(MachineFile, EveryPresetHasASourceAndLoads) {
  const auto names = exmo::preset_names();
  ASSERT_GE(names.size(), 2u);
  for (const auto& name : names) {
    const exmo::Machine m = exmo::load_machine(name);
    EXPECT_FALSE(m.source.empty()) << name;
  }
}

TEST(MachineFile, Mid20tRegressionAtMidStroke) {
  // Independent numbers from the preset's design script (same conventions as docs/formats.md).
  const exmo::Kinematics kinematics(exmo::load_machine("mid20t"));
  exmo::Vec3 joints;
  ASSERT_TRUE(kinematics.joints_from_cylinders({2.895, 2.885, 2.415}, joints).ok());
  EXPECT_NEAR(joints[0], -0.01290427839014785, 1e-9);
  EXPECT_NEAR(joints[1], -1.5773773411657181, 1e-9);
  EXPECT_NEAR(joints[2], -0.6385927230798324, 1e-9);
  const exmo::ToolPose pose = kinematics.tool_from_joints(joints);
  EXPECT_NEAR(pose.x, 4.725625598242294, 1e-9);
  EXPECT_NEAR(pose.y, -4.159755590542806, 1e-9);
  EXPECT_NEAR(pose.phi, -2.2288743426356983, 1e-9);
}

TEST(MachineFile, ValuesMayCarryUnits) {
  const auto path = edited_preset("boom:   {length: 2.050,", "boom:   {length: \"2050 mm\",");
  EXPECT_DOUBLE_EQ(exmo::load_machine_file(path).boom_length, 2.050);
}

TEST(MachineFileErrors, UnknownTopLevelKey) {
  expect_error("ground_y: -0.95737", "ground_y: -0.95737\ncolour: yellow", 9, "colour",
               "unknown key (expected one of: name, base, boom");
}

TEST(MachineFileErrors, TypoInANestedKey) {
  expect_error("boom:   {length: 2.050,", "boom:   {lenght: 2.050,", 10, "boom.lenght",
               "unknown key");
}

TEST(MachineFileErrors, MissingRequiredKey) {
  expect_error("linkage: {rocker_length: 0.240, link_length: 0.240}\n", "", 6, "linkage",
               "missing required key");
}

TEST(MachineFileErrors, MissingNestedKey) {
  expect_error("rocker_length: 0.240, ", "", 14, "linkage.rocker_length", "missing required key");
}

TEST(MachineFileErrors, WrongType) {
  expect_error("boom:   {length: 2.050,", "boom:   {length: [2, 0],", 10, "boom.length",
               "expected a length");
}

TEST(MachineFileErrors, NotANumber) {
  expect_error("boom:   {length: 2.050,", "boom:   {length: nan,", 10, "boom.length",
               "'nan' is not finite");
  expect_error("boom:   {length: 2.050,", "boom:   {length: inf,", 10, "boom.length",
               "'inf' is not finite");
  expect_error("boom:   {length: 2.050,", "boom:   {length: long,", 10, "boom.length",
               "'long' is not a length");
}

TEST(MachineFileErrors, UnknownUnit) {
  expect_error("boom:   {length: 2.050,", "boom:   {length: 2 furlong,", 10, "boom.length",
               "unknown unit 'furlong' in '2 furlong': expected a length (a number in SI, or a "
               "string with a unit: mm, cm, m, in, ft)");
}

TEST(MachineFileErrors, NonPositiveLength) {
  expect_error("boom:   {length: 2.050,", "boom:   {length: -2.050,", 10, "boom.length",
               "must be positive, got -2.050");
}

TEST(MachineFileErrors, MinNotBelowMax) {
  expect_error("min_length: 0.905, max_length: 1.305", "min_length: 1.305, max_length: 1.305", 17,
               "cylinders.boom.max_length", "must be greater than min_length (1.305 m)");
}

TEST(MachineFileErrors, RodNotSmallerThanBore) {
  expect_error("bore: 0.050, rod: 0.030", "bore: 0.050, rod: 0.060", 19, "cylinders.bucket.rod",
               "must be smaller than the bore");
}

TEST(MachineFileErrors, BadAssemblyName) {
  expect_error("assembly: {boom: ccw,", "assembly: {boom: left,", 15, "assembly.boom",
               "expected ccw or cw, got 'left'");
}

TEST(MachineFileErrors, BoomCylinderThatCannotAssemble) {
  expect_error("min_length: 0.905, max_length: 1.305", "min_length: 0.5, max_length: 1.305", 17,
               "cylinders.boom.min_length",
               "0.500000 m cannot assemble: the boom cylinder's pins can only be (0.765516, "
               "1.358545) m apart");
}

TEST(MachineFileErrors, BucketFourBarThatCannotClose) {
  expect_error("linkage: {rocker_length: 0.240,", "linkage: {rocker_length: 0.05,", 19,
               "cylinders.bucket", "the bucket four-bar cannot close at cylinder length");
}

TEST(MachineFileErrors, HydraulicsNeedBores) {
  expect_error("bore: 0.063, rod: 0.035, count: 1}  # bore, rod assumed\n  arm:",
               "count: 1}\n  arm:", 17, "cylinders.boom", "bore and rod are required");
}

TEST(MachineFile, PlantParametersAndMassesAreRead) {
  const auto path =
      edited_preset("  max_pressure: \"200 bar\"",
                    "  max_pressure: \"150 bar\"\n  valve_time_constant: 20 ms\n"
                    "  valve_dead_band: 0.1\n  sensor_noise: 0.05 mm\n"
                    "  transport_delay: 15 ms\n"
                    "  valve_flow: {boom: 50 l/min, arm: 50 l/min, bucket: 30 l/min}");
  const exmo::Machine machine = exmo::load_machine_file(path);
  EXPECT_DOUBLE_EQ(*machine.hydraulics.max_pressure, 150e5);
  EXPECT_DOUBLE_EQ(*machine.hydraulics.valve_time_constant, 0.02);
  EXPECT_DOUBLE_EQ(*machine.hydraulics.valve_dead_band, 0.1);
  EXPECT_DOUBLE_EQ(*machine.hydraulics.sensor_noise, 0.05e-3);
  EXPECT_DOUBLE_EQ(*machine.hydraulics.transport_delay, 0.015);
  EXPECT_DOUBLE_EQ((*machine.hydraulics.valve_flow)[2], 0.5e-3);
  EXPECT_FALSE(machine.hydraulics.sensor_resolution);
  EXPECT_DOUBLE_EQ(machine.masses[1], 70.0);
}

TEST(MachineFileErrors, PlantParametersOutOfRange) {
  expect_error("  max_pressure: \"200 bar\"", "  valve_dead_band: 0.6", 24,
               "hydraulics.valve_dead_band", "must be below 0.5 (half the command), got 0.6");
  expect_error("  max_pressure: \"200 bar\"", "  sensor_noise: -1 mm", 24,
               "hydraulics.sensor_noise", "must be >= 0");
  expect_error("  max_pressure: \"200 bar\"", "  max_pressure: 0 bar", 24,
               "hydraulics.max_pressure", "must be positive");
  expect_error("masses: {boom: 150,", "masses: {boom: 150 l/min,", 25, "masses.boom",
               "unknown unit 'l/min' in '150 l/min': expected a mass");
}

TEST(MachineFileErrors, MalformedYaml) {
  const auto path = edited_preset("boom:   {length: 2.050,", "boom:   {length: 2.050,,]");
  EXPECT_NE(load_error(path).find(path.string() + ":10: malformed YAML"), std::string::npos)
      << load_error(path);
}

TEST(MachineFileErrors, MissingFileAndUnknownPreset) {
  EXPECT_EQ(load_error("/nonexistent/machine.yaml"),
            "/nonexistent/machine.yaml: cannot open the file");
  try {
    exmo::load_machine("bagger");
    FAIL();
  } catch (const exmo::MachineError& error) {
    EXPECT_NE(std::string(error.what())
                  .find("unknown machine 'bagger': not a file, and the presets are: exact"),
              std::string::npos)
        << error.what();
  }
}

TEST(Units, ParsesEveryDocumentedUnit) {
  using exmo::Dimension;
  EXPECT_DOUBLE_EQ(exmo::parse_quantity("2650 mm", Dimension::Length), 2.65);
  EXPECT_DOUBLE_EQ(exmo::parse_quantity("5 cm", Dimension::Length), 0.05);
  EXPECT_DOUBLE_EQ(exmo::parse_quantity("1.5m", Dimension::Length), 1.5);
  EXPECT_DOUBLE_EQ(exmo::parse_quantity("180 deg", Dimension::Angle), M_PI);
  EXPECT_DOUBLE_EQ(exmo::parse_quantity("0.3 rad", Dimension::Angle), 0.3);
  EXPECT_DOUBLE_EQ(exmo::parse_quantity("10 ms", Dimension::Time), 0.01);
  EXPECT_DOUBLE_EQ(exmo::parse_quantity("120 l/min", Dimension::Flow), 0.002);
  EXPECT_DOUBLE_EQ(exmo::parse_quantity("0.002 m3/s", Dimension::Flow), 0.002);
  EXPECT_DOUBLE_EQ(exmo::parse_quantity("200 bar", Dimension::Pressure), 2e7);
  EXPECT_DOUBLE_EQ(exmo::parse_quantity("20 MPa", Dimension::Pressure), 2e7);
  EXPECT_DOUBLE_EQ(exmo::parse_quantity("250 mm/s", Dimension::Speed), 0.25);
  EXPECT_DOUBLE_EQ(exmo::parse_quantity("1.5 t", Dimension::Mass), 1500.0);
  EXPECT_DOUBLE_EQ(exmo::parse_quantity("20 kN/m", Dimension::ForcePerLength), 2e4);
  EXPECT_DOUBLE_EQ(exmo::parse_quantity("-1.2", Dimension::Length), -1.2);
}

TEST(Units, RejectsWrongUnitsForTheDimension) {
  EXPECT_THROW(exmo::parse_quantity("30 deg", exmo::Dimension::Length), std::invalid_argument);
  EXPECT_THROW(exmo::parse_quantity("", exmo::Dimension::Length), std::invalid_argument);
  EXPECT_THROW(exmo::parse_quantity("1.0 mm", exmo::Dimension::Dimensionless),
               std::invalid_argument);
}

}  // namespace
