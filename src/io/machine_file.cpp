#include "exmo/io/machine_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <set>

#include "exmo/core/fences.hpp"
#include "exmo/core/kinematics.hpp"
#include "exmo/core/units.hpp"
#include "io/control_reader.hpp"
#include "io/yaml_reader.hpp"

namespace exmo {

namespace {

//! `bucket.outline`: the bucket's outline in the bucket frame, 2 to max_bucket_outline points.
std::vector<Vec2> read_outline(const YamlReader& reader, const YAML::Node& node) {
  if (!node.IsSequence() || node.size() < 2 || node.size() > max_bucket_outline) {
    reader.fail(node, "bucket.outline",
                fmt::format("expected an outline of 2 to {} points [x, y] in the bucket frame",
                            max_bucket_outline));
  }
  std::vector<Vec2> outline;
  for (std::size_t k = 0; k < node.size(); ++k) {
    outline.push_back(reader.point(node[k], fmt::format("bucket.outline[{}]", k)));
  }
  return outline;
}

Assembly read_assembly(const YamlReader& reader, const YAML::Node& node, const std::string& key) {
  const std::string text = reader.string(node, key);
  if (text == "ccw") return Assembly::Ccw;
  if (text == "cw") return Assembly::Cw;
  reader.fail(node, key, fmt::format("expected ccw or cw, got '{}'", text));
}

Cylinder read_cylinder(const YamlReader& reader, const YAML::Node& node, const std::string& key,
                       bool hydraulics_given) {
  reader.expect_keys(node, key, {"min_length", "max_length"}, {"bore", "rod", "count"});
  Cylinder cylinder;
  cylinder.min_length = reader.positive(node["min_length"], key + ".min_length", Dimension::Length);
  cylinder.max_length = reader.positive(node["max_length"], key + ".max_length", Dimension::Length);
  if (cylinder.min_length >= cylinder.max_length) {
    reader.fail(node["max_length"], key + ".max_length",
                fmt::format("must be greater than min_length ({} m), got {} m", cylinder.min_length,
                            cylinder.max_length));
  }
  if (node["bore"]) cylinder.bore = reader.positive(node["bore"], key + ".bore", Dimension::Length);
  if (node["rod"]) cylinder.rod = reader.positive(node["rod"], key + ".rod", Dimension::Length);
  if (node["count"]) cylinder.count = reader.positive_integer(node["count"], key + ".count");
  if (node["rod"] && !node["bore"]) reader.fail(node, key, "rod is given without bore");
  if (cylinder.rod >= cylinder.bore && node["rod"]) {
    reader.fail(
        node["rod"], key + ".rod",
        fmt::format("must be smaller than the bore ({} m), got {} m", cylinder.bore, cylinder.rod));
  }
  if (hydraulics_given && !(node["bore"] && node["rod"])) {
    reader.fail(node, key,
                "bore and rod are required when hydraulics is given: the pump-flow limit needs "
                "the piston and annulus areas");
  }
  return cylinder;
}

Vec3 read_triple(const YamlReader& reader, const YAML::Node& node, const std::string& key,
                 Dimension dimension) {
  reader.expect_keys(node, key, {"boom", "arm", "bucket"}, {});
  Vec3 triple;
  for (const Drive drive : drives) {
    const std::string drive_key = std::string(name(drive));
    triple[index(drive)] = reader.positive(node[drive_key], key + "." + drive_key, dimension);
  }
  return triple;
}

JointLimits read_joint(const YamlReader& reader, const YAML::Node& node, const std::string& key) {
  reader.expect_keys(node, key, {"min", "max", "max_speed"},
                     {"max_acceleration", "urdf_joint", "urdf_sign", "urdf_offset"});
  JointLimits joint;
  joint.min = reader.quantity(node["min"], key + ".min", Dimension::Angle);
  joint.max = reader.quantity(node["max"], key + ".max", Dimension::Angle);
  if (!(joint.max > joint.min && joint.max - joint.min <= 2.0 * std::numbers::pi)) {
    reader.fail(node["max"], key + ".max",
                fmt::format("must be greater than min ({} rad) and at most 2π above it, got {} rad",
                            joint.min, joint.max));
  }
  joint.max_speed = reader.positive(node["max_speed"], key + ".max_speed", Dimension::AngularSpeed);
  if (node["max_acceleration"]) {
    joint.max_acceleration = reader.positive(node["max_acceleration"], key + ".max_acceleration",
                                             Dimension::AngularAcceleration);
  }
  // The URDF mapping θ = urdf_sign·q + urdf_offset is all there or not at all.
  const int urdf_keys =
      bool(node["urdf_joint"]) + bool(node["urdf_sign"]) + bool(node["urdf_offset"]);
  if (urdf_keys != 0 && urdf_keys != 3) {
    reader.fail(node, key, "urdf_joint, urdf_sign and urdf_offset go together: give all three");
  }
  if (urdf_keys == 3) {
    joint.urdf_joint = reader.string(node["urdf_joint"], key + ".urdf_joint");
    joint.urdf_sign =
        reader.quantity(node["urdf_sign"], key + ".urdf_sign", Dimension::Dimensionless);
    if (joint.urdf_sign != 1.0 && joint.urdf_sign != -1.0) {
      reader.fail(node["urdf_sign"], key + ".urdf_sign",
                  fmt::format("must be 1 or -1, got {}", joint.urdf_sign));
    }
    joint.urdf_offset =
        reader.quantity(node["urdf_offset"], key + ".urdf_offset", Dimension::Angle);
  }
  return joint;
}

//! `urdf_frame`: where an imported machine's plane lies in the URDF's root link.
UrdfFrame read_urdf_frame(const YamlReader& reader, const YAML::Node& node) {
  reader.expect_keys(node, "urdf_frame", {"root_link", "origin", "rpy"}, {});
  UrdfFrame frame;
  frame.root_link = reader.string(node["root_link"], "urdf_frame.root_link");
  const auto origin = reader.list(node["origin"], "urdf_frame.origin", 3, Dimension::Length);
  frame.origin = Eigen::Vector3d(origin[0], origin[1], origin[2]);
  const auto rpy = reader.list(node["rpy"], "urdf_frame.rpy", 3, Dimension::Angle);
  frame.rpy = Eigen::Vector3d(rpy[0], rpy[1], rpy[2]);
  return frame;
}

//! A machine driven in joint angles: link lengths and joint limits, no cylinders or linkage.
Machine parse_joint_machine(const YamlReader& reader, const YAML::Node& root) {
  if (root["cylinders"]) {
    reader.fail(root["cylinders"], "cylinders",
                "a machine gives either cylinders (driven by cylinder lengths) or joints (driven "
                "by joint angles), not both");
  }
  if (root["hydraulics"]) {
    reader.fail(root["hydraulics"], "hydraulics",
                "a machine driven in joint angles has no cylinders, so no pump limit; its speed "
                "and acceleration limits are joints.*.max_speed and max_acceleration");
  }
  reader.expect_keys(root, "", {"name", "boom", "arm", "bucket", "joints"},
                     {"source", "ground_y", "urdf_frame"});
  Machine m;
  m.coordinates = Space::Joints;
  if (root["urdf_frame"]) m.urdf_frame = read_urdf_frame(reader, root["urdf_frame"]);
  m.file = reader.file();
  m.name = reader.string(root["name"], "name");
  if (root["source"]) m.source = reader.string(root["source"], "source");
  if (root["ground_y"])
    m.ground_y = reader.quantity(root["ground_y"], "ground_y", Dimension::Length);
  reader.expect_keys(root["boom"], "boom", {"length"}, {});
  m.boom_length = reader.positive(root["boom"]["length"], "boom.length", Dimension::Length);
  reader.expect_keys(root["arm"], "arm", {"length"}, {});
  m.arm_length = reader.positive(root["arm"]["length"], "arm.length", Dimension::Length);
  const YAML::Node bucket = root["bucket"];
  reader.expect_keys(bucket, "bucket", {"length"}, {"teeth_angle", "outline"});
  m.bucket_length = reader.positive(bucket["length"], "bucket.length", Dimension::Length);
  if (bucket["teeth_angle"]) {
    m.teeth_angle = reader.quantity(bucket["teeth_angle"], "bucket.teeth_angle", Dimension::Angle);
  }
  if (bucket["outline"]) m.bucket_outline = read_outline(reader, bucket["outline"]);
  const YAML::Node joints = root["joints"];
  reader.expect_keys(joints, "joints", {"boom", "arm", "bucket"}, {});
  for (const Drive drive : drives) {
    const std::string key(name(drive));
    m.joints[index(drive)] = read_joint(reader, joints[key], "joints." + key);
  }
  m.hydraulics = joint_hydraulics(m.joints);
  return m;
}

//! The optional plant parameters of `hydraulics`, for simulation.
void read_plant(const YamlReader& reader, const YAML::Node& node, Hydraulics& hydraulics) {
  const auto optional = [&](const char* key, Dimension dimension, std::optional<double>& value,
                            bool zero_allowed) {
    if (!node[key]) return;
    const std::string dotted = std::string("hydraulics.") + key;
    value = zero_allowed ? reader.quantity(node[key], dotted, dimension)
                         : reader.positive(node[key], dotted, dimension);
    if (*value < 0.0) reader.fail(node[key], dotted, fmt::format("must be >= 0, got {}", *value));
  };
  optional("max_pressure", Dimension::Pressure, hydraulics.max_pressure, false);
  optional("valve_time_constant", Dimension::Time, hydraulics.valve_time_constant, false);
  optional("valve_dead_band", Dimension::Dimensionless, hydraulics.valve_dead_band, true);
  optional("sensor_resolution", Dimension::Length, hydraulics.sensor_resolution, true);
  optional("sensor_noise", Dimension::Length, hydraulics.sensor_noise, true);
  optional("transport_delay", Dimension::Time, hydraulics.transport_delay, true);
  if (hydraulics.valve_dead_band && *hydraulics.valve_dead_band >= 0.5) {
    reader.fail(
        node["valve_dead_band"], "hydraulics.valve_dead_band",
        fmt::format("must be below 0.5 (half the command), got {}", *hydraulics.valve_dead_band));
  }
  if (node["valve_flow"]) {
    hydraulics.valve_flow =
        read_triple(reader, node["valve_flow"], "hydraulics.valve_flow", Dimension::Flow);
  }
}

Machine parse_machine(const YamlReader& reader, const YAML::Node& root) {
  if (root.IsMap() && root["joints"]) return parse_joint_machine(reader, root);
  reader.expect_keys(root, "",
                     {"name", "base", "boom", "arm", "bucket", "linkage", "assembly", "cylinders"},
                     {"source", "ground_y", "hydraulics", "masses", "control"});
  Machine m;
  m.file = reader.file();
  m.name = reader.string(root["name"], "name");
  if (root["source"]) m.source = reader.string(root["source"], "source");
  if (root["ground_y"])
    m.ground_y = reader.quantity(root["ground_y"], "ground_y", Dimension::Length);

  const YAML::Node base = root["base"];
  reader.expect_keys(base, "base", {"boom_cylinder_base"}, {});
  m.boom_cylinder_base = reader.point(base["boom_cylinder_base"], "base.boom_cylinder_base");

  const YAML::Node boom = root["boom"];
  reader.expect_keys(boom, "boom", {"length", "boom_cylinder_rod", "arm_cylinder_base"}, {});
  m.boom_length = reader.positive(boom["length"], "boom.length", Dimension::Length);
  m.boom_cylinder_rod = reader.point(boom["boom_cylinder_rod"], "boom.boom_cylinder_rod");
  m.arm_cylinder_base = reader.point(boom["arm_cylinder_base"], "boom.arm_cylinder_base");

  const YAML::Node arm = root["arm"];
  reader.expect_keys(arm, "arm",
                     {"length", "arm_cylinder_rod", "bucket_cylinder_base", "rocker_pivot"}, {});
  m.arm_length = reader.positive(arm["length"], "arm.length", Dimension::Length);
  m.arm_cylinder_rod = reader.point(arm["arm_cylinder_rod"], "arm.arm_cylinder_rod");
  m.bucket_cylinder_base = reader.point(arm["bucket_cylinder_base"], "arm.bucket_cylinder_base");
  m.rocker_pivot = reader.point(arm["rocker_pivot"], "arm.rocker_pivot");

  const YAML::Node bucket = root["bucket"];
  reader.expect_keys(bucket, "bucket", {"length", "link_pin"}, {"teeth_angle", "outline"});
  m.bucket_length = reader.positive(bucket["length"], "bucket.length", Dimension::Length);
  m.link_pin = reader.point(bucket["link_pin"], "bucket.link_pin");
  if (bucket["teeth_angle"]) {
    m.teeth_angle = reader.quantity(bucket["teeth_angle"], "bucket.teeth_angle", Dimension::Angle);
  }
  if (bucket["outline"]) m.bucket_outline = read_outline(reader, bucket["outline"]);

  const YAML::Node linkage = root["linkage"];
  reader.expect_keys(linkage, "linkage", {"rocker_length", "link_length"}, {});
  m.rocker_length =
      reader.positive(linkage["rocker_length"], "linkage.rocker_length", Dimension::Length);
  m.link_length = reader.positive(linkage["link_length"], "linkage.link_length", Dimension::Length);

  const YAML::Node assembly = root["assembly"];
  reader.expect_keys(assembly, "assembly", {"boom", "arm", "rocker", "link"}, {});
  m.assembly = {read_assembly(reader, assembly["boom"], "assembly.boom"),
                read_assembly(reader, assembly["arm"], "assembly.arm"),
                read_assembly(reader, assembly["rocker"], "assembly.rocker"),
                read_assembly(reader, assembly["link"], "assembly.link")};

  const YAML::Node hydraulics = root["hydraulics"];
  const YAML::Node cylinders = root["cylinders"];
  reader.expect_keys(cylinders, "cylinders", {"boom", "arm", "bucket"}, {});
  for (const Drive drive : drives) {
    const std::string key = std::string(name(drive));
    m.cylinders[index(drive)] =
        read_cylinder(reader, cylinders[key], "cylinders." + key, bool(hydraulics));
  }

  if (hydraulics) {
    reader.expect_keys(hydraulics, "hydraulics", {"pump_flow", "max_speed", "max_acceleration"},
                       {"max_pressure", "valve_time_constant", "valve_dead_band", "valve_flow",
                        "sensor_resolution", "sensor_noise", "transport_delay"});
    m.hydraulics.given = true;
    m.hydraulics.pump_flow_m3s =
        reader.positive(hydraulics["pump_flow"], "hydraulics.pump_flow", Dimension::Flow);
    m.hydraulics.max_speed =
        read_triple(reader, hydraulics["max_speed"], "hydraulics.max_speed", Dimension::Speed);
    m.hydraulics.max_acceleration =
        read_triple(reader, hydraulics["max_acceleration"], "hydraulics.max_acceleration",
                    Dimension::Acceleration);
    read_plant(reader, hydraulics, m.hydraulics);
  }
  if (root["masses"]) m.masses = read_triple(reader, root["masses"], "masses", Dimension::Mass);
  if (root["control"]) read_control(reader, root["control"], m.control);
  return m;
}

}  // namespace

Machine load_machine_file(const std::filesystem::path& file) {
  const YamlReader reader = YamlReader::open(
      file, [](const std::string& message, ErrorKind kind, const ErrorContext& context) -> void {
        throw MachineError(message, kind, context);
      });
  Machine machine = parse_machine(reader, reader.root());
  // The linkage must assemble over every stroke; Kinematics checks that and names the key.
  try {
    Kinematics check(machine);
  } catch (const MachineError& error) {
    reader.fail(reader.find(error.key()), error.key(),
                std::string(error.what()).substr(error.key().size() + 2));
  }
  return machine;
}

std::vector<std::filesystem::path> preset_directories() {
  std::vector<std::filesystem::path> directories;
  if (const char* override_dir = std::getenv("EXMO_MACHINES_DIR")) {
    directories.emplace_back(override_dir);
  }
  const std::string built_in = EXMO_PRESET_DIRS;
  std::size_t start = 0;
  while (start <= built_in.size()) {
    const std::size_t end = std::min(built_in.find(':', start), built_in.size());
    if (end > start) directories.emplace_back(built_in.substr(start, end - start));
    start = end + 1;
  }
  return directories;
}

std::vector<std::string> preset_names() {
  std::set<std::string> names;
  for (const auto& directory : preset_directories()) {
    std::error_code error;
    for (const auto& entry : std::filesystem::directory_iterator(directory, error)) {
      if (entry.path().extension() == ".yaml") names.insert(entry.path().stem().string());
    }
  }
  return {names.begin(), names.end()};
}

bool names_a_file(std::string_view name_or_path) {
  const std::filesystem::path as_path(name_or_path);
  return as_path.has_parent_path() || as_path.extension() == ".yaml" ||
         as_path.extension() == ".yml";
}

Machine load_machine(std::string_view name_or_path) {
  const std::filesystem::path as_path(name_or_path);
  if (names_a_file(name_or_path)) {
    if (!std::filesystem::exists(as_path)) {
      throw MachineError(fmt::format("machine file '{}' does not exist", as_path.string()));
    }
    return load_machine_file(as_path);
  }
  for (const auto& directory : preset_directories()) {
    const auto candidate = directory / (std::string(name_or_path) + ".yaml");
    if (std::filesystem::exists(candidate)) return load_machine_file(candidate);
  }
  std::string known;
  for (const auto& preset : preset_names()) known += (known.empty() ? "" : ", ") + preset;
  throw MachineError(fmt::format("unknown machine '{}': not a file, and the presets are: {}",
                                 std::string(name_or_path),
                                 known.empty() ? "(none found)" : known));
}

}  // namespace exmo
