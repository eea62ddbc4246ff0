#include "exmo/io/joint_trajectory.hpp"

#include <fmt/format.h>
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <set>

namespace exmo {
namespace {

RosDuration duration_of(double seconds) {
  const long long nanoseconds = std::llround(seconds * 1e9);
  return {static_cast<int>(nanoseconds / 1'000'000'000),
          static_cast<unsigned>(nanoseconds % 1'000'000'000)};
}

//! `+ 0.0` turns a negative zero (a resting drive) into 0.
std::string flow_list(const std::vector<double>& values) {
  std::string text = "[";
  for (std::size_t i = 0; i < values.size(); ++i) {
    text += fmt::format("{}{}", i == 0 ? "" : ", ", values[i] + 0.0);
  }
  return text + "]";
}

std::string yaml_scalar(const std::string& text) {
  YAML::Emitter emitter;
  emitter << YAML::SingleQuoted << text;
  return emitter.c_str();
}

[[noreturn]] void refuse(const std::string& key, const std::string& message) {
  throw Error(ErrorKind::Value, key + ": " + message, ErrorContext::at_key(key));
}

//! Each trajectory joint's source: the drive it is (0, 1, 2) or −1 for a held joint.
std::vector<int> joint_sources(const std::vector<std::string>& names,
                               const std::vector<std::string>& drives_named,
                               const TrajectoryOptions& options) {
  std::vector<int> sources;
  std::set<std::string> seen;
  for (const auto& joint : names) {
    if (joint.empty()) refuse("--joint-names", "an empty joint name");
    if (!seen.insert(joint).second)
      refuse("--joint-names", fmt::format("'{}' is named twice", joint));
    const auto drive = std::find(drives_named.begin(), drives_named.end(), joint);
    sources.push_back(drive == drives_named.end() ? -1
                                                  : static_cast<int>(drive - drives_named.begin()));
  }
  for (const auto& drive : drives_named) {
    if (!seen.count(drive)) {
      refuse("--joint-names",
             fmt::format("lacks '{}', which the plan drives (the plan's joints are {}, {}, {})",
                         drive, drives_named[0], drives_named[1], drives_named[2]));
    }
  }
  for (const auto& [joint, value] : options.hold) {
    if (!seen.count(joint)) {
      refuse("--hold", fmt::format("'{}' is not among the trajectory's joints", joint));
    }
    if (std::find(drives_named.begin(), drives_named.end(), joint) != drives_named.end()) {
      refuse("--hold", fmt::format("'{}' is planned by exmo, so it cannot be held", joint));
    }
    if (!std::isfinite(value)) refuse("--hold", fmt::format("'{}' at {}", joint, value));
  }
  return sources;
}

//! The controller's cubic between points a and b (positions and velocities, ROS's Hermite
//! segment), at time t in [t_a, t_b]: writes position and velocity.
void hermite(double p_a, double v_a, double p_b, double v_b, double h, double s, double& p,
             double& v) {
  const double s2 = s * s, s3 = s2 * s;
  p = (2 * s3 - 3 * s2 + 1) * p_a + (s3 - 2 * s2 + s) * h * v_a + (-2 * s3 + 3 * s2) * p_b +
      (s3 - s2) * h * v_b;
  v = ((6 * s2 - 6 * s) * p_a + (3 * s2 - 4 * s + 1) * h * v_a + (-6 * s2 + 6 * s) * p_b +
       (3 * s2 - 2 * s) * h * v_b) /
      h;
}

//! The largest deviation of the cubic from points a to b from the points between them.
double segment_deviation(const std::vector<JointTrajectoryPoint>& points,
                         const std::vector<double>& times, std::size_t a, std::size_t b) {
  const double h = times[b] - times[a];
  double worst = 0.0;
  for (std::size_t k = a + 1; k < b; ++k) {
    const double s = (times[k] - times[a]) / h;
    for (std::size_t j = 0; j < points[k].positions.size(); ++j) {
      double p = 0.0, v = 0.0;
      hermite(points[a].positions[j], points[a].velocities[j], points[b].positions[j],
              points[b].velocities[j], h, s, p, v);
      worst = std::max(
          {worst, std::abs(p - points[k].positions[j]), std::abs(v - points[k].velocities[j])});
    }
  }
  return worst;
}

//! Keeps the first and the last point and, greedily, each point after which the next cubic
//! segment would leave the tolerance; the accelerations go, so the controller takes the cubic.
void thin(JointTrajectory& trajectory, double tolerance) {
  std::vector<JointTrajectoryPoint>& points = trajectory.points;
  if (points.size() < 3) return;
  std::vector<double> times;
  for (const auto& point : points) {
    times.push_back(point.time_from_start.sec + point.time_from_start.nanosec * 1e-9);
  }
  std::vector<std::size_t> kept{0};
  double achieved = 0.0;
  std::size_t from = 0;
  while (from + 1 < points.size()) {
    std::size_t to = from + 1;
    double deviation = 0.0;
    while (to + 1 < points.size()) {
      const double longer = segment_deviation(points, times, from, to + 1);
      if (longer > tolerance) break;
      ++to;
      deviation = longer;
    }
    achieved = std::max(achieved, deviation);
    kept.push_back(to);
    from = to;
  }
  std::vector<JointTrajectoryPoint> thinned;
  thinned.reserve(kept.size());
  for (const std::size_t k : kept) {
    thinned.push_back(std::move(points[k]));
    thinned.back().accelerations.clear();
  }
  points = std::move(thinned);
  trajectory.max_deviation = achieved;
}

//! The node of controller `name` with `ros__parameters: {joints: […]}`, searched at every depth
//! (ros2_control files nest the controllers under namespaces such as `/**`).
void find_controllers(const YAML::Node& node, const std::string& name, int depth,
                      std::vector<std::pair<std::string, YAML::Node>>& found) {
  if (!node.IsMap() || depth > 4) return;
  for (const auto& entry : node) {
    const std::string key = entry.first.as<std::string>();
    const YAML::Node value = entry.second;
    // A missing key of a const node is invalid, and asking an invalid node its type throws.
    const YAML::Node parameters = value.IsMap() ? value["ros__parameters"] : YAML::Node();
    if (parameters && parameters.IsMap() && parameters["joints"] && (name.empty() || key == name)) {
      found.emplace_back(key, parameters["joints"]);
    }
    find_controllers(value, name, depth + 1, found);
  }
}

}  // namespace

std::vector<std::string> drive_joint_names(const Machine& machine) {
  std::vector<std::string> names;
  for (const Drive drive : drives) {
    const JointLimits& joint = machine.joints[index(drive)];
    if (machine.coordinates != Space::Joints) {
      names.push_back(std::string(name(drive)) + "_cylinder");
    } else if (joint.urdf_joint.empty()) {
      names.push_back(std::string(name(drive)) + "_joint");
    } else {
      names.push_back(joint.urdf_joint);
    }
  }
  return names;
}

JointTrajectory joint_trajectory(const SetPointTable& table, const Machine& machine,
                                 const TrajectoryOptions& options) {
  if (!(options.waypoint_tolerance >= 0.0) || !std::isfinite(options.waypoint_tolerance)) {
    refuse("--waypoint-tolerance",
           fmt::format("must be a finite tolerance >= 0, got {}", options.waypoint_tolerance));
  }
  JointTrajectory trajectory;
  const std::vector<std::string> drives_named = drive_joint_names(machine);
  trajectory.joint_names = options.joint_names.empty() ? drives_named : options.joint_names;
  const std::vector<int> sources = joint_sources(trajectory.joint_names, drives_named, options);
  Vec3 sign = Vec3::Ones(), offset = Vec3::Zero();
  if (machine.coordinates == Space::Joints) {
    for (int i = 0; i < 3; ++i) {
      if (machine.joints[i].urdf_joint.empty()) continue;
      sign[i] = machine.joints[i].urdf_sign;
      offset[i] = machine.joints[i].urdf_offset;
    }
  }
  const std::size_t count = sources.size();
  trajectory.points.reserve(table.rows.size());
  for (const SetPoint& row : table.rows) {
    JointTrajectoryPoint point;
    point.positions.resize(count);
    point.velocities.resize(count, 0.0);
    point.accelerations.resize(count, 0.0);
    for (std::size_t j = 0; j < count; ++j) {
      const int i = sources[j];
      if (i < 0) {
        const auto held = options.hold.find(trajectory.joint_names[j]);
        point.positions[j] = held == options.hold.end() ? 0.0 : held->second;
        continue;
      }
      // On a joint machine the cylinder columns hold the joint angles (Kinematics' identity).
      point.positions[j] = (row.cylinders[i] - offset[i]) / sign[i];
      point.velocities[j] = row.cylinder_rates[i] / sign[i];
      point.accelerations[j] = row.cylinder_accelerations[i] / sign[i];
    }
    point.time_from_start = duration_of(row.t);
    trajectory.points.push_back(std::move(point));
  }
  trajectory.table_points = trajectory.points.size();
  if (options.waypoint_tolerance > 0.0) thin(trajectory, options.waypoint_tolerance);
  return trajectory;
}

std::string ros_yaml(const JointTrajectory& trajectory) {
  std::string out =
      "# trajectory_msgs/msg/JointTrajectory, written by exmo plan --format ros\n"
      "header:\n  stamp:\n    sec: 0\n    nanosec: 0\n  frame_id: ''\njoint_names:\n";
  for (const auto& joint : trajectory.joint_names) out += "- " + yaml_scalar(joint) + "\n";
  out += "points:\n";
  for (const JointTrajectoryPoint& point : trajectory.points) {
    out += fmt::format(
        "- positions: {}\n  velocities: {}\n  accelerations: {}\n  effort: []\n"
        "  time_from_start:\n    sec: {}\n    nanosec: {}\n",
        flow_list(point.positions), flow_list(point.velocities), flow_list(point.accelerations),
        point.time_from_start.sec, point.time_from_start.nanosec);
  }
  return out;
}

std::string ros_json(const JointTrajectory& trajectory) {
  const auto list = [](const std::vector<double>& values) {
    nlohmann::json array = nlohmann::json::array();
    for (const double value : values) array.push_back(value + 0.0);
    return array;
  };
  nlohmann::json points = nlohmann::json::array();
  for (const JointTrajectoryPoint& point : trajectory.points) {
    points.push_back(
        {{"positions", list(point.positions)},
         {"velocities", list(point.velocities)},
         {"accelerations", list(point.accelerations)},
         {"effort", nlohmann::json::array()},
         {"time_from_start",
          {{"sec", point.time_from_start.sec}, {"nanosec", point.time_from_start.nanosec}}}});
  }
  const nlohmann::json message = {
      {"header", {{"stamp", {{"sec", 0}, {"nanosec", 0}}}, {"frame_id", ""}}},
      {"joint_names", trajectory.joint_names},
      {"points", points}};
  return message.dump();
}

std::vector<std::string> controller_joints(const std::filesystem::path& file,
                                           const std::string& name) {
  const std::string where = "--controller " + file.string();
  YAML::Node root;
  try {
    root = YAML::LoadFile(file.string());
  } catch (const YAML::BadFile&) {
    throw Error(ErrorKind::Value, where + ": cannot read the file",
                ErrorContext::in_file(file.string(), 0, "--controller"));
  } catch (const YAML::Exception& error) {
    throw Error(ErrorKind::Syntax,
                fmt::format("{}: line {}: {}", where, error.mark.line + 1, error.msg),
                ErrorContext::in_file(file.string(), error.mark.line + 1, "--controller"));
  }
  std::vector<std::pair<std::string, YAML::Node>> found;
  find_controllers(root, name, 0, found);
  if (found.empty()) {
    throw Error(
        ErrorKind::Value,
        name.empty()
            ? where + ": no controller lists joints (ros__parameters: joints:)"
            : fmt::format("{}: no controller '{}' with ros__parameters: joints:", where, name),
        ErrorContext::in_file(file.string(), 0, "--controller"));
  }
  if (found.size() > 1) {
    std::string names;
    for (const auto& [key, joints] : found) names += (names.empty() ? "" : ", ") + key;
    throw Error(ErrorKind::Value,
                fmt::format("{}: {} controllers list joints ({}); name one as FILE:NAME", where,
                            found.size(), names),
                ErrorContext::in_file(file.string(), 0, "--controller"));
  }
  const YAML::Node joints = found.front().second;
  std::vector<std::string> names;
  if (joints.IsSequence()) {
    for (const auto& joint : joints) {
      if (joint.IsScalar()) names.push_back(joint.as<std::string>());
    }
  }
  if (names.empty() || names.size() != joints.size()) {
    throw Error(ErrorKind::Value,
                fmt::format("{}: controller '{}': joints is not a list of joint names", where,
                            found.front().first),
                ErrorContext::in_file(file.string(), joints.Mark().line + 1, "--controller"));
  }
  return names;
}

namespace {

const char* trajectory_file_name(TrajectoryFormat format) {
  return format == TrajectoryFormat::Ros ? "trajectory.yaml" : "trajectory.json";
}

std::string trajectory_text(const JointTrajectory& trajectory, TrajectoryFormat format) {
  return format == TrajectoryFormat::Ros ? ros_yaml(trajectory) : ros_json(trajectory) + "\n";
}

}  // namespace

std::filesystem::path trajectory_file(const std::filesystem::path& directory,
                                      TrajectoryFormat format) {
  return directory / trajectory_file_name(format);
}

JointTrajectory write_joint_trajectory(const Plan& plan, const std::filesystem::path& directory,
                                       TrajectoryFormat format, const TrajectoryOptions& options) {
  JointTrajectory trajectory = joint_trajectory(plan.table, plan.machine, options);
  write_file_atomically(trajectory_file(directory, format),
                        [&](std::ostream& out) { out << trajectory_text(trajectory, format); });
  return trajectory;
}

JointTrajectory write_joint_trajectory(const Plan& plan, OutputFolder& folder,
                                       TrajectoryFormat format, const TrajectoryOptions& options) {
  JointTrajectory trajectory = joint_trajectory(plan.table, plan.machine, options);
  folder.write(trajectory_file_name(format),
               [&](std::ostream& out) { out << trajectory_text(trajectory, format); });
  return trajectory;
}

}  // namespace exmo
