#include "exmo/io/program_file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <tuple>

#include "exmo/core/kinematics.hpp"
#include "exmo/core/timing/online_stepper.hpp"
#include "exmo/io/machine_file.hpp"
#include "exmo/io/urdf.hpp"
#include "exmo/sim/control.hpp"
#include "io/control_reader.hpp"
#include "io/fences_reader.hpp"
#include "io/method_readers.hpp"
#include "io/yaml_reader.hpp"

namespace exmo {

namespace {

constexpr std::array<TimingMode, 6> timing_modes{
    TimingMode::Proportional,  TimingMode::Conventional, TimingMode::Trapezoid,
    TimingMode::CylinderSpeed, TimingMode::Pump,         TimingMode::TimeOptimal};

TimingSpec read_timing(const YamlReader& reader, const YAML::Node& node, std::size_t nodes) {
  reader.expect_keys(node, "timing", {"mode"},
                     {"total_time", "speeds", "ramp_fraction", "grid_points"});
  TimingSpec timing;
  const std::string mode = reader.string(node["mode"], "timing.mode");
  std::string known;
  bool found = false;
  for (const TimingMode candidate : timing_modes) {
    known += (known.empty() ? "" : ", ") + std::string(name(candidate));
    if (mode == name(candidate)) {
      timing.mode = candidate;
      found = true;
    }
  }
  if (!found) {
    reader.fail(node["mode"], "timing.mode",
                fmt::format("unknown timing mode '{}' (expected one of: {})", mode, known));
  }
  if (node["total_time"]) {
    if (node["total_time"].IsScalar() && node["total_time"].Scalar() == "min") {
      reader.fail(node["total_time"], "timing.total_time",
                  "'min' is PTP1's shortest feasible time; a PTP2 motion in the shortest time is "
                  "timing mode time_optimal, without total_time");
    }
    timing.total_time = reader.positive(node["total_time"], "timing.total_time", Dimension::Time);
  }
  const bool needs_total =
      timing.mode == TimingMode::Proportional || timing.mode == TimingMode::Conventional;
  if (needs_total && !timing.total_time) {
    reader.fail(node, "timing.total_time", fmt::format("required by timing mode {}", mode));
  }
  const bool takes_total = needs_total || timing.mode == TimingMode::Trapezoid;
  if (timing.total_time && !takes_total) {
    reader.fail(node["total_time"], "timing.total_time",
                fmt::format("timing mode {} finds its own duration; remove total_time", mode));
  }
  if (timing.mode == TimingMode::Conventional) {
    if (!node["speeds"]) {
      reader.fail(node, "timing.speeds", "required by timing mode conventional, one per node");
    }
    timing.node_speeds =
        reader.list(node["speeds"], "timing.speeds", nodes, Dimension::Dimensionless);
    for (std::size_t k = 0; k < nodes; ++k) {
      if (timing.node_speeds[k] < 0.0) {
        reader.fail(node["speeds"][k], fmt::format("timing.speeds[{}]", k),
                    fmt::format("a speed cannot be negative, got {}", timing.node_speeds[k]));
      }
    }
  } else if (node["speeds"]) {
    reader.fail(node["speeds"], "timing.speeds", "only timing mode conventional takes speeds");
  }
  if (node["ramp_fraction"]) {
    timing.ramp_fraction =
        reader.quantity(node["ramp_fraction"], "timing.ramp_fraction", Dimension::Dimensionless);
    if (!(timing.ramp_fraction > 0.0 && timing.ramp_fraction <= 0.5)) {
      reader.fail(node["ramp_fraction"], "timing.ramp_fraction",
                  fmt::format("must be in (0, 0.5], got {}", timing.ramp_fraction));
    }
  }
  if (node["grid_points"]) {
    timing.grid_points = reader.positive_integer(node["grid_points"], "timing.grid_points");
    if (timing.grid_points < 10 || timing.grid_points > 100000) {
      reader.fail(node["grid_points"], "timing.grid_points",
                  fmt::format("must be in [10, 100000], got {}", timing.grid_points));
    }
  }
  return timing;
}

//! A joint machine's speed and acceleration limits, tightened by the program's `limits`, which
//! must give the accelerations the machine lacks. There is no pump limit without cylinders.
Hydraulics read_joint_limits(const YamlReader& reader, const YAML::Node& root,
                             const Machine& machine) {
  Hydraulics limits = machine.hydraulics;
  const YAML::Node node = root["limits"];
  if (node) reader.expect_keys(node, "limits", {}, {"pump_flow", "max_speed", "max_acceleration"});
  if (node && node["pump_flow"]) {
    reader.fail(node["pump_flow"], "limits.pump_flow",
                fmt::format("machine '{}' is driven in joint angles and has no cylinders, so no "
                            "pump flow can be counted",
                            machine.name));
  }
  for (const auto& [key, dimension, target, unit] :
       {std::tuple{"max_speed", Dimension::AngularSpeed, &limits.max_speed, "rad/s"},
        std::tuple{"max_acceleration", Dimension::AngularAcceleration, &limits.max_acceleration,
                   "rad/s2"}}) {
    const bool given = node && node[key];
    const YAML::Node triple = given ? node[key] : root;
    if (given) {
      reader.expect_keys(triple, std::string("limits.") + key, {}, {"boom", "arm", "bucket"});
    }
    for (const Drive drive : drives) {
      const std::string drive_name(name(drive));
      const std::string limit_key = std::string("limits.") + key + "." + drive_name;
      double& limit = (*target)[index(drive)];
      if (given && triple[drive_name]) {
        const double wanted = reader.positive(triple[drive_name], limit_key, dimension);
        if (limit > 0.0 && wanted > limit * (1.0 + 1e-12)) {
          reader.fail(triple[drive_name], limit_key,
                      fmt::format("{:.6g} {} exceeds the machine's {:.6g} {}; a program may only "
                                  "lower a limit",
                                  wanted, unit, limit, unit));
        }
        limit = wanted;
      }
      if (!(limit > 0.0)) {
        reader.fail(given ? triple : (node ? node : root), limit_key,
                    fmt::format("machine '{}' gives no joints.{}.{} (URDF has no acceleration "
                                "limits), so the program's limits must give it",
                                machine.name, drive_name, key));
      }
    }
  }
  limits.given = true;
  return limits;
}

//! The machine's hydraulics, tightened by the program's `limits`. A program may lower a limit,
//! never raise it above the machine's.
Hydraulics read_limits(const YamlReader& reader, const YAML::Node& root, const Machine& machine) {
  if (machine.coordinates == Space::Joints) return read_joint_limits(reader, root, machine);
  Hydraulics limits = machine.hydraulics;
  const YAML::Node node = root["limits"];
  if (!node) {
    if (!limits.given) {
      reader.fail(root, "limits",
                  fmt::format("machine '{}' has no hydraulics, so the program must give limits "
                              "(pump_flow, max_speed, max_acceleration) to time and check it",
                              machine.name));
    }
    return limits;
  }
  reader.expect_keys(node, "limits", {}, {"pump_flow", "max_speed", "max_acceleration"});
  const auto tighten = [&](const YAML::Node& value, const std::string& key, Dimension dimension,
                           double& limit, const char* unit, double to_unit) {
    const double wanted = reader.positive(value, key, dimension);
    if (limits.given && wanted > limit * (1.0 + 1e-12)) {
      reader.fail(value, key,
                  fmt::format("{:.6g} {} exceeds the machine's {:.6g} {}; a program may only lower "
                              "a limit",
                              wanted * to_unit, unit, limit * to_unit, unit));
    }
    limit = wanted;
  };
  if (node["pump_flow"]) {
    tighten(node["pump_flow"], "limits.pump_flow", Dimension::Flow, limits.pump_flow_m3s, "l/min",
            60e3);
  }
  for (const auto& [key, dimension, target, unit] :
       {std::tuple{"max_speed", Dimension::Speed, &limits.max_speed, "m/s"},
        std::tuple{"max_acceleration", Dimension::Acceleration, &limits.max_acceleration,
                   "m/s2"}}) {
    const YAML::Node triple = node[key];
    if (!triple) continue;
    const std::string prefix = std::string("limits.") + key;
    reader.expect_keys(triple, prefix, {}, {"boom", "arm", "bucket"});
    for (const Drive drive : drives) {
      const std::string drive_name(name(drive));
      if (triple[drive_name]) {
        tighten(triple[drive_name], prefix + "." + drive_name, dimension, (*target)[index(drive)],
                unit, 1.0);
      }
    }
  }
  if (!limits.given) {
    const bool complete = node["pump_flow"] && node["max_speed"] && node["max_acceleration"] &&
                          (limits.max_speed.array() > 0.0).all() &&
                          (limits.max_acceleration.array() > 0.0).all();
    if (!complete) {
      reader.fail(node, "limits",
                  fmt::format("machine '{}' has no hydraulics, so limits must give pump_flow and "
                              "max_speed and max_acceleration for every drive",
                              machine.name));
    }
    // The pump limit is Σ area·|v|: without a bore and rod it would count no flow at all.
    for (const Drive drive : drives) {
      const Cylinder& cylinder = machine.cylinder(drive);
      if (!(cylinder.bore > 0.0 && cylinder.rod > 0.0)) {
        reader.fail(node["pump_flow"], "limits.pump_flow",
                    fmt::format("machine '{}' gives no bore and rod for its {} cylinder, so the "
                                "pump flow it draws cannot be known",
                                machine.name, name(drive)));
      }
    }
    limits.given = true;
  }
  return limits;
}

Drive read_drive(const YamlReader& reader, const YAML::Node& node, const std::string& key) {
  const std::string text = reader.string(node, key);
  for (const Drive drive : drives) {
    if (name(drive) == text) return drive;
  }
  reader.fail(node, key, fmt::format("unknown drive '{}' (expected boom, arm or bucket)", text));
}

Fault read_fault(const YamlReader& reader, const YAML::Node& node, const std::string& key) {
  if (!node.IsMap()) reader.fail(node, key, "a fault is a map {kind, at, ...}");
  if (!node["kind"]) reader.fail(node, key + ".kind", "missing required key", ErrorKind::Key);
  const std::string kind_text = reader.string(node["kind"], key + ".kind");
  const std::optional<FaultKind> kind = fault_kind(kind_text);
  if (!kind) {
    reader.fail(node["kind"], key + ".kind",
                fmt::format("unknown fault '{}' (expected pump_drop, sensor_freeze, sensor_jump, "
                            "valve_stuck or estop)",
                            kind_text));
  }
  Fault fault;
  fault.kind = *kind;
  switch (fault.kind) {
    case FaultKind::PumpDrop:
      reader.expect_keys(node, key, {"kind", "at", "fraction"}, {});
      break;
    case FaultKind::SensorFreeze:
    case FaultKind::ValveStuck:
      reader.expect_keys(node, key, {"kind", "at", "drive"}, {});
      break;
    case FaultKind::SensorJump:
      reader.expect_keys(node, key, {"kind", "at", "drive"}, {"offset"});
      break;
    case FaultKind::EmergencyStop:
      reader.expect_keys(node, key, {"kind", "at"}, {});
      break;
  }
  fault.at = reader.quantity(node["at"], key + ".at", Dimension::Time);
  if (fault.at < 0.0)
    reader.fail(node["at"], key + ".at", fmt::format("must be >= 0 s, got {} s", fault.at));
  if (node["drive"]) fault.drive = read_drive(reader, node["drive"], key + ".drive");
  if (node["fraction"]) {
    fault.fraction = reader.quantity(node["fraction"], key + ".fraction", Dimension::Dimensionless);
    if (!(fault.fraction >= 0.0 && fault.fraction <= 1.0)) {
      reader.fail(node["fraction"], key + ".fraction",
                  fmt::format("the share of the pump's flow left must lie in [0, 1], got {}",
                              fault.fraction));
    }
  }
  if (node["offset"])
    fault.offset = reader.quantity(node["offset"], key + ".offset", Dimension::Length);
  return fault;
}

bool read_bool(const YamlReader& reader, const YAML::Node& node, const std::string& key) {
  try {
    return node.as<bool>();
  } catch (const YAML::Exception&) {
    reader.fail(node, key, "expected true or false");
  }
}

//! The program's `utilization`: the shares of the limits a plan may use, each in (0, 1].
Utilization read_utilization(const YamlReader& reader, const YAML::Node& root) {
  Utilization utilization;
  const YAML::Node node = root["utilization"];
  if (!node) return utilization;
  reader.expect_keys(node, "utilization", {}, {"pump", "speed", "acceleration"});
  for (const auto& [key, share] :
       {std::pair{"pump", &utilization.pump}, std::pair{"speed", &utilization.speed},
        std::pair{"acceleration", &utilization.acceleration}}) {
    if (!node[key]) continue;
    const std::string dotted = std::string("utilization.") + key;
    *share = reader.quantity(node[key], dotted, Dimension::Dimensionless);
    if (!(*share > 0.0 && *share <= 1.0)) {
      reader.fail(node[key], dotted,
                  fmt::format("{} is outside (0, 1]: a share of the machine's limit", *share));
    }
  }
  return utilization;
}

void read_simulation(const YamlReader& reader, const YAML::Node& root, const Machine& machine,
                     SimulationOptions& options) {
  if (const YAML::Node faults = root["faults"]) {
    if (!faults.IsSequence()) reader.fail(faults, "faults", "expected a list of faults");
    for (std::size_t k = 0; k < faults.size(); ++k) {
      options.faults.push_back(read_fault(reader, faults[k], fmt::format("faults[{}]", k)));
    }
  }
  if (const YAML::Node control = root["control"]) {
    std::array<ControlSetting, 3> settings = machine.control;
    read_control(reader, control, settings);
    options.gains = gains_with(plant_parameters(machine), settings);
  }
  const YAML::Node node = root["simulation"];
  if (!node) return;
  reader.expect_keys(node, "simulation", {},
                     {"load", "settle_time", "seed", "controller", "time_scaling"});
  if (node["controller"]) {
    const std::string controller = reader.string(node["controller"], "simulation.controller");
    if (controller != "feedforward" && controller != "pi") {
      reader.fail(node["controller"], "simulation.controller",
                  fmt::format("expected feedforward or pi, got '{}'", controller));
    }
    options.velocity_feedforward = controller == "feedforward";
  }
  if (node["time_scaling"]) {
    options.time_scaling.enabled =
        read_bool(reader, node["time_scaling"], "simulation.time_scaling");
  }
  if (node["settle_time"]) {
    options.settle_time =
        reader.quantity(node["settle_time"], "simulation.settle_time", Dimension::Time);
    if (options.settle_time < 0.0 || options.settle_time > 600.0) {
      reader.fail(node["settle_time"], "simulation.settle_time",
                  fmt::format("{} s is outside [0 s, 600 s]", options.settle_time));
    }
  }
  if (node["seed"])
    options.seed = static_cast<unsigned>(reader.positive_integer(node["seed"], "simulation.seed"));
  if (const YAML::Node load = node["load"]) {
    reader.expect_keys(load, "simulation.load", {}, {"gravity", "cutting_resistance"});
    if (load["gravity"]) {
      options.load.gravity = read_bool(reader, load["gravity"], "simulation.load.gravity");
      if (options.load.gravity && machine.masses.isZero()) {
        reader.fail(load["gravity"], "simulation.load.gravity",
                    fmt::format("machine '{}' gives no masses, so there is no weight to load",
                                machine.name));
      }
    }
    if (load["cutting_resistance"]) {
      options.load.cutting_resistance =
          reader.quantity(load["cutting_resistance"], "simulation.load.cutting_resistance",
                          Dimension::ForcePerLength);
      if (options.load.cutting_resistance < 0.0) {
        reader.fail(load["cutting_resistance"], "simulation.load.cutting_resistance",
                    fmt::format("must be >= 0 N/m, got {}", options.load.cutting_resistance));
      }
    }
  }
}

ProgramFile parse(const YamlReader& reader, const std::filesystem::path& base_directory) {
  const YAML::Node& root = reader.root();
  if (!root.IsMap()) reader.fail(root, "", "a program is a map of keys", ErrorKind::Key);
  if (!root["method"]) reader.fail(root, "method", "missing required key", ErrorKind::Key);
  ProgramFile parsed;
  Program& program = parsed.program;
  program.file = reader.file();
  const std::string method = reader.string(root["method"], "method");
  constexpr std::array<std::string_view, 6> methods{"ptp1", "ptp2",  "teach_in",
                                                    "cpc",  "cycle", "grade"};
  if (std::find(methods.begin(), methods.end(), method) == methods.end()) {
    reader.fail(root["method"], "method",
                fmt::format("unknown method '{}' (expected one of: ptp1, ptp2, teach_in, cpc, "
                            "cycle, grade)",
                            method));
  }
  if (!root["machine"]) reader.fail(root, "machine", "missing required key", ErrorKind::Key);
  const std::string machine = reader.string(root["machine"], "machine");
  try {
    program.machine =
        load_machine(names_a_file(machine) ? (base_directory / machine).string() : machine);
  } catch (const MachineError& error) {
    reader.fail(root["machine"], "machine", error.what(), error.kind());
  }
  if (root["sample_time"]) {
    program.sample_time = reader.positive(root["sample_time"], "sample_time", Dimension::Time);
    if (program.sample_time < 1e-4 || program.sample_time > 1.0) {
      reader.fail(root["sample_time"], "sample_time",
                  fmt::format("{} s is outside [0.1 ms, 1 s]", program.sample_time));
    }
  }
  program.limits = read_limits(reader, root, program.machine);
  program.utilization = read_utilization(reader, root);
  program.fences = read_fences(reader, root, base_directory);
  read_simulation(reader, root, program.machine, parsed.simulation);
  const Kinematics kinematics(program.machine);
  if (method == "ptp1") program.method = read_ptp1(reader, root, kinematics);
  if (method == "ptp2") program.method = read_ptp2(reader, root, kinematics);
  if (method == "cpc") program.method = read_cpc(reader, root, kinematics);
  if (method == "cycle") program.method = read_cycle(reader, root, kinematics);
  if (method == "grade") program.method = read_grade(reader, root, kinematics, base_directory);
  if (method == "teach_in") {
    program.method = read_teach_in(reader, root, kinematics, base_directory);
  }
  return parsed;
}

void throw_program_error(const std::string& message, ErrorKind kind, const ErrorContext& context) {
  throw ProgramError(message, kind, context);
}

//! rad; the step of the search for the nearest bucket angle at which a tool node is reachable.
constexpr double tool_node_angle_step{1e-3};

//! A PTP2 nodal point given as a tool pose [x, y, φ], solved by the inverse kinematics into the
//! program's space; an unreachable one is refused naming the node and the nearest φ (to 1 mrad)
//! at which its (x, y) is reachable, or that none is.
Vec3 tool_node(const YamlReader& reader, const YAML::Node& node, std::size_t k, Space space,
               const Kinematics& kinematics) {
  const std::string key = fmt::format("points[{}]", k);
  if (!node.IsSequence() || node.size() != 3) {
    reader.fail(node, key, "expected a tool pose [x, y, phi] (m, m, rad)");
  }
  const ToolPose pose{reader.quantity(node[0], key + "[0]", Dimension::Length),
                      reader.quantity(node[1], key + "[1]", Dimension::Length),
                      reader.quantity(node[2], key + "[2]", Dimension::Angle)};
  Vec3 joints, cylinders;
  const KinematicsResult result = kinematics.joints_from_tool(pose, joints);
  if (!result.ok()) {
    std::string nearest = "no bucket angle reaches it there";
    const int steps = static_cast<int>(std::ceil(std::numbers::pi / tool_node_angle_step));
    for (int n = 1; n <= steps; ++n) {
      const double below = pose.phi - n * tool_node_angle_step;
      const double above = pose.phi + n * tool_node_angle_step;
      if (kinematics.joints_from_tool({pose.x, pose.y, below}, joints).ok()) {
        nearest = fmt::format("the nearest bucket angle that reaches it is {:.3f} rad", below);
        break;
      }
      if (kinematics.joints_from_tool({pose.x, pose.y, above}, joints).ok()) {
        nearest = fmt::format("the nearest bucket angle that reaches it is {:.3f} rad", above);
        break;
      }
    }
    reader.fail(node, key,
                fmt::format("nodal point {} ({:.3f}, {:.3f}) m at {:.3f} rad: {}; {}", k, pose.x,
                            pose.y, pose.phi, describe(result), nearest));
  }
  if (space == Space::Joints) return joints;
  kinematics.cylinders_from_joints(joints, cylinders);
  return cylinders;
}

//! The tip's position for a configuration in the machine's coordinates; none outside the strokes.
std::optional<Vec2> tip_of(const Kinematics& kinematics, Space space, const Vec3& q) {
  Vec3 joints = q;
  ToolPose pose;
  if (space == Space::Cylinders) {
    if (!kinematics.tool_from_cylinders(q, joints, pose).ok()) return std::nullopt;
  } else {
    Vec3 lengths;
    if (!kinematics.cylinders_from_joints(q, lengths).ok()) return std::nullopt;
    pose = kinematics.tool_from_joints(q);
  }
  return Vec2(pose.x, pose.y);
}

//! m or rad; the step of the central differences that estimate d(tip)/dq at a tool node.
constexpr double tip_gain_step{1e-6};

//! The largest gain from the drives to the tip at configuration q: the largest singular value of
//! the 2×3 d(x, y)/dq, by central differences (one-sided at a stroke's end).
double tip_gain(const Kinematics& kinematics, Space space, const Vec3& q) {
  const Vec2 tip = *tip_of(kinematics, space, q);  // a node is inside the strokes
  Eigen::Matrix<double, 2, 3> jacobian;
  for (int i = 0; i < 3; ++i) {
    const Vec3 step = tip_gain_step * Vec3::Unit(i);
    const auto ahead = tip_of(kinematics, space, q + step);
    const auto behind = tip_of(kinematics, space, q - step);
    jacobian.col(i) = ahead && behind ? Vec2((*ahead - *behind) / (2.0 * tip_gain_step))
                      : ahead         ? Vec2((*ahead - tip) / tip_gain_step)
                                      : Vec2((tip - behind.value_or(tip)) / tip_gain_step);
  }
  const Eigen::Matrix2d gram = jacobian * jacobian.transpose();
  const double spread = std::hypot(0.5 * (gram(0, 0) - gram(1, 1)), gram(0, 1));
  return std::sqrt(0.5 * gram.trace() + spread);
}

//! Tool nodes' `node_tolerance` (m of tip) in the drives' own units: the largest for which every
//! corner's blend, at its nearest point node + (outgoing − incoming)·b/4, puts the tip within it
//! of its node's tip, by the forward kinematics (found by fixed-point steps from the first-order
//! bound, the tolerance over the largest tip_gain()). With start: current the first node's corner
//! is not known yet: there the first-order bound holds, whichever way it turns.
double drive_tolerance_of_tool(double tool_tolerance, const std::vector<Vec3>& nodes,
                               bool start_current, Space space, const Kinematics& kinematics) {
  double gain = 0.0;
  for (const Vec3& q : nodes) gain = std::max(gain, tip_gain(kinematics, space, q));
  if (!(tool_tolerance > 0.0 && gain > 0.0)) return 0.0;
  const double cap = start_current ? tool_tolerance / tip_gain(kinematics, space, nodes.front())
                                   : std::numeric_limits<double>::infinity();
  const auto worst_miss = [&](double tolerance) {
    double worst = 0.0;
    for (std::size_t k = 1; k + 1 < nodes.size(); ++k) {
      const Vec3 incoming = nodes[k] - nodes[k - 1], outgoing = nodes[k + 1] - nodes[k];
      const double half_width = corner_half_width(incoming, outgoing, tolerance);
      const auto passed =
          tip_of(kinematics, space, nodes[k] + (outgoing - incoming) * half_width / 4.0);
      worst = passed ? std::max(worst, (*passed - *tip_of(kinematics, space, nodes[k])).norm())
                     : std::numeric_limits<double>::infinity();
    }
    return worst;
  };
  double tolerance = std::min(cap, tool_tolerance / gain);
  double worst = worst_miss(tolerance);
  for (int pass = 0; pass < 20 && worst > 0.0; ++pass) {
    if (worst <= tool_tolerance && (worst >= 0.98 * tool_tolerance || tolerance >= cap)) break;
    const double next =
        std::min(cap, tolerance * (std::isfinite(worst) ? 0.99 * tool_tolerance / worst : 0.5));
    const double next_worst = worst_miss(next);
    // Every corner at its widest blend: a larger tolerance would round none of them more.
    if (next > tolerance && next_worst <= worst * (1.0 + 1e-9)) break;
    tolerance = next;
    worst = next_worst;
  }
  return worst <= tool_tolerance ? tolerance : 0.0;
}

}  // namespace

Space read_space(const YamlReader& reader, const YAML::Node& root, const Machine& machine) {
  const bool joint_machine = machine.coordinates == Space::Joints;
  if (!root["space"]) return machine.coordinates;
  const std::string space = reader.string(root["space"], "space");
  if (space == "joints") return Space::Joints;
  if (space != "cylinders") {
    reader.fail(root["space"], "space",
                fmt::format("expected cylinders or joints, got '{}'", space));
  }
  if (joint_machine) {
    reader.fail(root["space"], "space",
                fmt::format("machine '{}' is driven in joint angles and has no cylinders: use "
                            "space: joints",
                            machine.name));
  }
  return Space::Cylinders;
}

void read_trapezoid(const YamlReader& reader, const YAML::Node& timing, double& speed,
                    double& acceleration) {
  reader.expect_keys(timing, "timing", {"mode", "speed", "acceleration"}, {});
  speed = reader.positive(timing["speed"], "timing.speed", Dimension::Speed);
  acceleration =
      reader.positive(timing["acceleration"], "timing.acceleration", Dimension::Acceleration);
}

double read_node_tolerance(const YamlReader& reader, const YAML::Node& root,
                           const std::vector<double>& segment_lengths, Dimension dimension) {
  double shortest = std::numeric_limits<double>::infinity();
  std::size_t shortest_from = 0;
  for (std::size_t k = 0; k < segment_lengths.size(); ++k) {
    if (segment_lengths[k] > 0.0 && segment_lengths[k] < shortest) {
      shortest = segment_lengths[k];
      shortest_from = k;
    }
  }
  const char* unit = dimension == Dimension::Length ? "m" : "rad";
  if (!root["node_tolerance"]) return std::min(default_node_tolerance, 0.5 * shortest);
  const YAML::Node node = root["node_tolerance"];
  const double tolerance = reader.quantity(node, "node_tolerance", dimension);
  if (!(tolerance >= 0.0)) {
    reader.fail(node, "node_tolerance", fmt::format("must be ≥ 0, got {:g} {}", tolerance, unit));
  }
  if (tolerance > 0.5 * shortest) {
    reader.fail(node, "node_tolerance",
                fmt::format("{:g} {} is more than half the shortest segment, points[{}] to "
                            "points[{}] ({:g} {})",
                            tolerance, unit, shortest_from, shortest_from + 1, shortest, unit));
  }
  return tolerance;
}

Ptp2Program read_ptp2(const YamlReader& reader, const YAML::Node& root,
                      const Kinematics& kinematics) {
  reader.expect_keys(root, "", {"machine", "method", "points", "timing"},
                     {"sample_time", "limits", "utilization", "faults", "simulation", "control",
                      "fences", "fence_margin", "guard",
                      "space", "interpolation", "derivatives", "blend", "node_tolerance", "start"});
  Ptp2Program ptp2;
  const bool tool_nodes =
      root["space"] && root["space"].IsScalar() && root["space"].Scalar() == "tool";
  ptp2.space = tool_nodes ? kinematics.machine().coordinates
                          : read_space(reader, root, kinematics.machine());
  const YAML::Node points = root["points"];
  if (!points.IsSequence() || points.size() < 1) {
    reader.fail(points, "points",
                tool_nodes ? "expected a list of nodal points [x, y, phi]"
                           : "expected a list of nodal points [boom, arm, bucket]");
  }
  if (tool_nodes) {
    if (root["derivatives"]) {
      reader.fail(root["derivatives"], "derivatives",
                  "space: tool takes no derivatives (they are in the drives' coordinates: give "
                  "the nodes in cylinders or joints)");
    }
    for (std::size_t k = 0; k < points.size(); ++k) {
      ptp2.points.push_back(tool_node(reader, points[k], k, ptp2.space, kinematics));
    }
  }
  const Dimension dimension = ptp2.space == Space::Cylinders ? Dimension::Length : Dimension::Angle;
  // On a machine imported from URDF, joint nodes are the URDF's joint positions (docs/urdf.md).
  const bool urdf_positions_given =
      ptp2.space == Space::Joints && in_urdf_positions(kinematics.machine());
  for (std::size_t k = 0; k < (tool_nodes ? 0 : points.size()); ++k) {
    const std::string key = fmt::format("points[{}]", k);
    const auto values = reader.list(points[k], key, 3, dimension);
    Vec3 point(values[0], values[1], values[2]);
    if (urdf_positions_given) {
      const std::string fault = urdf_position_fault(kinematics.machine(), point);
      if (!fault.empty()) reader.fail(points[k], key, fmt::format("nodal point {}: {}", k, fault));
      point = angles_from_urdf(kinematics.machine(), point);
    }
    Vec3 other;
    const KinematicsResult result = ptp2.space == Space::Cylinders
                                        ? kinematics.joints_from_cylinders(point, other)
                                        : kinematics.cylinders_from_joints(point, other);
    if (!result.ok())
      reader.fail(points[k], key, fmt::format("nodal point {}: {}", k, describe(result)));
    ptp2.points.push_back(point);
  }
  ptp2.start_current = false;
  if (root["start"]) {
    const std::string start = reader.string(root["start"], "start");
    if (start != "current") {
      reader.fail(root["start"], "start", fmt::format("expected 'current', got '{}'", start));
    }
    ptp2.start_current = true;
  }
  const std::size_t nodes = ptp2.points.size() + (ptp2.start_current ? 1 : 0);
  if (nodes < 2) {
    reader.fail(points, "points",
                "a path needs at least 2 nodal points (or 1 with start: current)");
  }
  const std::string interpolation =
      root["interpolation"] ? reader.string(root["interpolation"], "interpolation") : "linear";
  if (interpolation == "blend") {
    ptp2.interpolation = Interpolation::Blend;
  } else if (interpolation == "cubic") {
    ptp2.interpolation = Interpolation::Cubic;
  } else if (interpolation != "linear") {
    reader.fail(root["interpolation"], "interpolation",
                fmt::format("expected linear, blend or cubic, got '{}'", interpolation));
  }
  if (root["derivatives"]) {
    if (ptp2.interpolation != Interpolation::Cubic) {
      reader.fail(root["derivatives"], "derivatives",
                  "only interpolation: cubic takes derivatives");
    }
    const YAML::Node derivatives = root["derivatives"];
    if (!derivatives.IsSequence() || derivatives.size() != nodes) {
      reader.fail(
          derivatives, "derivatives",
          fmt::format("expected one derivative [boom, arm, bucket] per nodal point ({})", nodes));
    }
    for (std::size_t k = 0; k < nodes; ++k) {
      const auto values = reader.list(derivatives[k], fmt::format("derivatives[{}]", k), 3,
                                      Dimension::Dimensionless);
      const Vec3 derivative(values[0], values[1], values[2]);
      ptp2.derivatives.push_back(urdf_positions_given ? urdf_rates(kinematics.machine(), derivative)
                                                      : derivative);
    }
  }
  if (root["blend"]) {
    if (ptp2.interpolation != Interpolation::Blend) {
      reader.fail(root["blend"], "blend", "only interpolation: blend takes a blend width");
    }
    ptp2.blend = reader.quantity(root["blend"], "blend", Dimension::Dimensionless);
    if (!(ptp2.blend > 0.0 && ptp2.blend <= 0.5)) {
      reader.fail(root["blend"], "blend",
                  fmt::format("must be in (0, 0.5] of a segment, got {}", ptp2.blend));
    }
  }
  std::vector<double> segment_lengths;
  for (std::size_t k = 0; k + 1 < ptp2.points.size(); ++k) {
    segment_lengths.push_back(tool_nodes ? (*tip_of(kinematics, ptp2.space, ptp2.points[k + 1]) -
                                            *tip_of(kinematics, ptp2.space, ptp2.points[k]))
                                               .norm()
                                         : (ptp2.points[k + 1] - ptp2.points[k]).norm());
  }
  // With tool nodes the tolerance is metres of tip, as the nodes are given.
  ptp2.node_tolerance = read_node_tolerance(reader, root, segment_lengths,
                                            tool_nodes ? Dimension::Length : dimension);
  if (tool_nodes) {
    ptp2.node_tolerance = drive_tolerance_of_tool(ptp2.node_tolerance, ptp2.points,
                                                  ptp2.start_current, ptp2.space, kinematics);
  }
  if (!root["timing"]) reader.fail(root, "timing", "missing required key", ErrorKind::Key);
  ptp2.timing = read_timing(reader, root["timing"], nodes);
  if (ptp2.timing.mode == TimingMode::Pump && static_cast<int>(nodes) > OnlineStepper::max_nodes) {
    reader.fail(
        points, "points",
        fmt::format("{} nodal points: the online stepper (timing mode pump) holds at most {}",
                    nodes, OnlineStepper::max_nodes));
  }
  if (ptp2.timing.mode == TimingMode::Pump && kinematics.machine().coordinates == Space::Joints) {
    reader.fail(root["timing"]["mode"], "timing.mode",
                fmt::format("pump times the motion under the pump output, and machine '{}' is "
                            "driven in joint angles with no cylinders to draw it",
                            kinematics.machine().name));
  }
  if (ptp2.timing.mode == TimingMode::Pump &&
      !(ptp2.space == Space::Cylinders && ptp2.interpolation == Interpolation::Linear)) {
    reader.fail(root["timing"]["mode"], "timing.mode",
                "pump is the paper's online PTP2 law: it needs space: cylinders and "
                "interpolation: linear");
  }
  return ptp2;
}

ProgramFile load_program_file(const std::filesystem::path& file) {
  const YamlReader reader = YamlReader::open(file, throw_program_error);
  return parse(reader, file.parent_path());
}

ProgramFile parse_program_file(const std::string& text, const std::filesystem::path& base_directory,
                               const std::string& origin) {
  const YamlReader reader = YamlReader::parse(text, origin, throw_program_error);
  return parse(reader, base_directory);
}

Program load_program(const std::filesystem::path& file) { return load_program_file(file).program; }

Program parse_program(const std::string& text, const std::filesystem::path& base_directory,
                      const std::string& origin) {
  return parse_program_file(text, base_directory, origin).program;
}

Fault parse_fault(const std::string& text) {
  const YamlReader reader = YamlReader::parse(text, "--fault", throw_program_error);
  return read_fault(reader, reader.root(), "fault");
}

}  // namespace exmo
