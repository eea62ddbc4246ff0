#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "exmo/methods/ptp1.hpp"
#include "io/method_readers.hpp"

namespace exmo {
namespace {

constexpr double two_pi = 2.0 * std::numbers::pi;

//! The nearest angle to `angle` inside the intervals, or NaN when there are none.
double nearest_in(const std::vector<AngleInterval>& intervals, double angle) {
  double best = std::numeric_limits<double>::quiet_NaN(), distance = two_pi;
  for (const AngleInterval& interval : intervals) {
    // Bring the angle into the interval's turn before comparing.
    const double shifted =
        interval.low +
        std::remainder(angle - interval.low - 0.5 * (interval.high - interval.low), two_pi) +
        0.5 * (interval.high - interval.low);
    const double candidate = std::clamp(shifted, interval.low, interval.high);
    if (std::abs(candidate - shifted) < distance) {
      distance = std::abs(candidate - shifted);
      best = angle + (candidate - shifted);
    }
  }
  return best;
}

//! `total_time` (a time or `min`) for the conventional law, or `timing: {mode: trapezoid, speed,
//! acceleration}` or `timing: {mode: time_optimal}`; `timing: {mode: conventional}` is the default.
void read_ptp1_timing(const YamlReader& reader, const YAML::Node& root, Ptp1Program& ptp1) {
  if (const YAML::Node timing = root["timing"]; timing) {
    if (!timing.IsMap() || !timing["mode"]) {
      reader.fail(timing, "timing",
                  "expected {mode: conventional}, {mode: trapezoid, speed, acceleration} or "
                  "{mode: time_optimal}");
    }
    const std::string mode = reader.string(timing["mode"], "timing.mode");
    if (mode == "conventional") {
      reader.expect_keys(timing, "timing", {"mode"}, {});
    } else if (mode == "time_optimal") {
      reader.expect_keys(timing, "timing", {"mode"}, {});
      ptp1.timing = Ptp1Timing::TimeOptimal;
    } else if (mode == "trapezoid") {
      ptp1.timing = Ptp1Timing::Trapezoid;
      read_trapezoid(reader, timing, ptp1.speed, ptp1.acceleration);
    } else {
      reader.fail(timing["mode"], "timing.mode",
                  fmt::format("expected conventional, trapezoid or time_optimal for a ptp1 "
                              "polyline, got '{}'",
                              mode));
    }
  }
  const YAML::Node total_time = root["total_time"];
  if (ptp1.timing != Ptp1Timing::Conventional) {
    if (total_time) {
      reader.fail(total_time, "total_time",
                  fmt::format("timing mode {} takes no total_time: it goes as fast as its "
                              "program and the limits allow",
                              name(ptp1.timing)));
    }
    return;
  }
  if (!total_time) reader.fail(root, "total_time", "missing required key", ErrorKind::Key);
  if (total_time.IsScalar() && total_time.Scalar() == "min") {
    ptp1.minimum_time = true;
  } else {
    ptp1.total_time = reader.positive(total_time, "total_time", Dimension::Time);
  }
}

}  // namespace

Ptp1Program read_ptp1(const YamlReader& reader, const YAML::Node& root,
                      const Kinematics& kinematics) {
  reader.expect_keys(root, "", {"machine", "method", "points"},
                     {"sample_time", "limits", "utilization", "faults", "simulation", "control",
                      "fences", "fence_margin", "guard",
                      "node_tolerance", "total_time", "timing"});
  Ptp1Program ptp1;
  read_ptp1_timing(reader, root, ptp1);
  const YAML::Node points = root["points"];
  if (!points.IsSequence() || points.size() < 2) {
    reader.fail(points, "points",
                "expected a list of at least 2 nodal points {x, y, speed, heading, cutting_angle}");
  }
  for (std::size_t k = 0; k < points.size(); ++k) {
    const std::string key = fmt::format("points[{}]", k);
    const YAML::Node point = points[k];
    reader.expect_keys(point, key, {"x", "y", "speed", "heading", "cutting_angle"}, {});
    Ptp1Node node;
    node.x = reader.quantity(point["x"], key + ".x", Dimension::Length);
    node.y = reader.quantity(point["y"], key + ".y", Dimension::Length);
    node.speed = reader.quantity(point["speed"], key + ".speed", Dimension::Speed);
    node.heading = reader.quantity(point["heading"], key + ".heading", Dimension::Angle);
    node.cutting_angle =
        reader.quantity(point["cutting_angle"], key + ".cutting_angle", Dimension::Angle);
    if (!(node.speed > 0.0)) {
      reader.fail(point["speed"], key + ".speed",
                  fmt::format("node {}: the conventional speed must be positive, got {} m/s (the "
                              "tool starts and ends at rest by itself)",
                              k, node.speed));
    }
    if (k > 0 && node.x == ptp1.points.back().x && node.y == ptp1.points.back().y) {
      reader.fail(point, key, fmt::format("node {} is at the same place as node {}", k, k - 1));
    }
    ptp1.points.push_back(node);
  }
  // Each node must be reachable, with the bucket at the cutting angle to the direction of motion
  // there: first every node's place (a node out of reach is named before a cutting angle that
  // the next node's direction makes infeasible), then its cutting angle.
  const std::vector<double> directions = ptp1_node_directions(ptp1.points);
  for (const bool angles : {false, true}) {
    for (std::size_t k = 0; k < points.size(); ++k) {
      const std::string key = fmt::format("points[{}]", k);
      const YAML::Node point = points[k];
      const Ptp1Node& node = ptp1.points[k];
      Vec3 joints;
      const double phi = directions[k] + node.cutting_angle - kinematics.machine().teeth_angle;
      const KinematicsResult result = kinematics.joints_from_tool({node.x, node.y, phi}, joints);
      if (result.ok()) continue;
      const auto intervals = kinematics.bucket_angle_intervals(node.x, node.y);
      if (result.status == KinematicsStatus::OutOfReach || intervals.empty()) {
        reader.fail(point, key,
                    fmt::format("node {} at ({}, {}) m: {}", k, node.x, node.y, describe(result)));
      }
      if (!angles) continue;
      const double nearest = nearest_in(intervals, phi);
      reader.fail(
          point["cutting_angle"], key + ".cutting_angle",
          fmt::format("node {}: the bucket cannot take cutting angle {:.4f} rad at ({}, {}) "
                      "m ({}) to the direction of motion there ({:.4f} rad); the nearest "
                      "feasible cutting angle there is {:.4f} rad",
                      k, node.cutting_angle, node.x, node.y, describe(result), directions[k],
                      node.cutting_angle + (nearest - phi)));
    }
  }
  std::vector<double> segment_lengths;
  for (std::size_t k = 0; k + 1 < ptp1.points.size(); ++k) {
    segment_lengths.push_back(std::hypot(ptp1.points[k + 1].x - ptp1.points[k].x,
                                         ptp1.points[k + 1].y - ptp1.points[k].y));
  }
  ptp1.node_tolerance = read_node_tolerance(reader, root, segment_lengths, Dimension::Length);
  return ptp1;
}

}  // namespace exmo
