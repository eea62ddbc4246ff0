#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <numbers>
#include <string>

#include "exmo/methods/cpc.hpp"
#include "exmo/methods/cycle.hpp"
#include "io/method_readers.hpp"

namespace exmo {
namespace {

//! Passes per station and stations per cycle a program may ask for.
constexpr int max_passes{1000};
constexpr int max_stations{1000};
//! rad; the steepest face a slope may have.
constexpr double max_grade{80.0 * std::numbers::pi / 180.0};

//! `grade` as an angle ("26.57 deg", a bare number in rad) or a ratio of rise to run "1:2".
double read_grade(const YamlReader& reader, const YAML::Node& node) {
  double grade = 0.0;
  const std::string text = node.IsScalar() ? node.Scalar() : std::string();
  if (const auto colon = text.find(':'); colon != std::string::npos) {
    const auto number = [&](std::string_view part, double& value) {
      while (!part.empty() && part.front() == ' ') part.remove_prefix(1);
      while (!part.empty() && part.back() == ' ') part.remove_suffix(1);
      const auto [end, error] = std::from_chars(part.data(), part.data() + part.size(), value);
      return error == std::errc() && end == part.data() + part.size() && std::isfinite(value);
    };
    double rise = 0.0, run = 0.0;
    const std::string_view view(text);
    if (!number(view.substr(0, colon), rise) || !number(view.substr(colon + 1), run) ||
        !(run > 0.0)) {
      reader.fail(node, "grade",
                  fmt::format("expected an angle (\"20 deg\") or a ratio rise:run (\"1:2\", the "
                              "run positive), got '{}'",
                              text));
    }
    grade = std::atan2(rise, run);
  } else {
    grade = reader.quantity(node, "grade", Dimension::Angle);
  }
  if (!(std::abs(grade) <= max_grade)) {
    reader.fail(
        node, "grade",
        fmt::format("{:.2f} deg is steeper than {:.0f} deg", grade * 180.0 / std::numbers::pi,
                    max_grade * 180.0 / std::numbers::pi));
  }
  return grade;
}

}  // namespace

CpcProgram read_pass_cut(const YamlReader& reader, const YAML::Node& root) {
  CpcProgram cut;
  cut.speed = reader.positive(root["speed"], "speed", Dimension::Speed);
  cut.cutting_angle = reader.quantity(root["cutting_angle"], "cutting_angle", Dimension::Angle);
  if (root["cutting_angle_step"]) {
    cut.cutting_angle_step =
        reader.positive(root["cutting_angle_step"], "cutting_angle_step", Dimension::Angle);
  }
  cut.min_cutting_angle = cut.max_cutting_angle = cut.cutting_angle;
  if (root["cutting_angle_range"]) {
    const auto range =
        reader.list(root["cutting_angle_range"], "cutting_angle_range", 2, Dimension::Angle);
    if (!(range[0] <= cut.cutting_angle && cut.cutting_angle <= range[1])) {
      reader.fail(root["cutting_angle_range"], "cutting_angle_range",
                  fmt::format("[{:.6g}, {:.6g}] rad must contain the cutting angle {:.6g} rad",
                              range[0], range[1], cut.cutting_angle));
    }
    cut.min_cutting_angle = range[0];
    cut.max_cutting_angle = range[1];
  }
  return cut;
}

CycleProgram read_cycle(const YamlReader& reader, const YAML::Node& root,
                        const Kinematics& kinematics) {
  if (!root["kind"]) reader.fail(root, "kind", "missing required key (trench or slope)");
  const std::string kind = reader.string(root["kind"], "kind");
  if (kind != "trench" && kind != "slope") {
    reader.fail(root["kind"], "kind", fmt::format("expected trench or slope, got '{}'", kind));
  }
  CycleProgram cycle;
  cycle.kind = kind == "trench" ? CycleKind::Trench : CycleKind::Slope;
  if (cycle.kind == CycleKind::Trench) {
    if (root["grade"]) {
      reader.fail(root["grade"], "grade",
                  "a trench's passes are level; give grade with kind: slope");
    }
  } else if (!root["grade"]) {
    reader.fail(root, "grade", "missing required key: kind slope needs the face's grade");
  }
  reader.expect_keys(root, "",
                     {"machine", "method", "kind", "depth", "depth_per_pass", "from_x", "to_x",
                      "speed", "cutting_angle"},
                     {"sample_time", "limits", "utilization", "faults", "simulation", "control",
                      "fences", "fence_margin", "guard",
                      "grade", "cutting_angle_step", "cutting_angle_range", "clearance", "travel",
                      "stations", "node_tolerance"});
  if (root["grade"]) cycle.grade = read_grade(reader, root["grade"]);
  cycle.depth = reader.positive(root["depth"], "depth", Dimension::Length);
  cycle.depth_per_pass =
      reader.positive(root["depth_per_pass"], "depth_per_pass", Dimension::Length);
  if (std::ceil(cycle.depth / cycle.depth_per_pass - cycle_depth_tolerance) > max_passes) {
    reader.fail(root["depth_per_pass"], "depth_per_pass",
                fmt::format("{} m would cut {} m in more than {} passes", cycle.depth_per_pass,
                            cycle.depth, max_passes));
  }
  cycle.from_x = reader.quantity(root["from_x"], "from_x", Dimension::Length);
  cycle.to_x = reader.quantity(root["to_x"], "to_x", Dimension::Length);
  if (!(cycle.to_x < cycle.from_x)) {
    reader.fail(root["to_x"], "to_x",
                fmt::format("{} m must be nearer the machine than from_x {} m: a pass is dragged "
                            "towards the machine",
                            cycle.to_x, cycle.from_x));
  }
  if (root["clearance"]) {
    cycle.clearance = reader.positive(root["clearance"], "clearance", Dimension::Length);
  }

  cycle.cut = read_pass_cut(reader, root);
  const CpcProgram& cut = cycle.cut;

  if (root["stations"]) {
    cycle.stations = reader.positive_integer(root["stations"], "stations");
    if (cycle.stations > max_stations) {
      reader.fail(root["stations"], "stations",
                  fmt::format("{} is more than {}", cycle.stations, max_stations));
    }
  }
  if (const YAML::Node travel = root["travel"]) {
    if (cycle.stations == 1) {
      reader.fail(travel, "travel",
                  "with one station the machine never travels; give stations, or remove travel");
    }
    reader.expect_keys(travel, "travel", {"distance", "speed"}, {});
    cycle.travel_distance =
        reader.positive(travel["distance"], "travel.distance", Dimension::Length);
    cycle.travel_speed = reader.positive(travel["speed"], "travel.speed", Dimension::Speed);
  } else if (cycle.stations > 1) {
    reader.fail(root, "travel",
                fmt::format("missing required key: {} stations need {{distance, speed}} of the "
                            "machine's travel between them",
                            cycle.stations));
  }

  // Each pass's ends must be reachable at some allowed cutting angle; the rest is planned.
  const std::vector<double> depths = cycle_pass_depths(cycle);
  for (std::size_t k = 0; k < depths.size(); ++k) {
    const ToolPath path = cycle_pass_path(cycle, kinematics.machine().ground_y, depths[k]);
    for (const double length : {0.0, path.length()}) {
      const ToolPath::Point point = path.at(length);
      if (!holdable_cutting_angle(cut, kinematics, point.position, point.tangent)) {
        reader.fail(root["depth"], "depth",
                    fmt::format("pass {} of {}, {:.3f} m below the {}: its {} ({:.3f}, {:.3f}) m "
                                "is out of reach at every cutting angle in [{:.6g}, {:.6g}] rad",
                                k + 1, depths.size(), depths[k], name(cycle.kind),
                                length == 0.0 ? "start" : "end", point.position.x(),
                                point.position.y(), cut.min_cutting_angle, cut.max_cutting_angle));
      }
    }
  }
  // The moves' nodes are found when the cycle is planned: each move holds the tolerance to half
  // its shortest segment itself.
  cycle.node_tolerance = read_node_tolerance(reader, root, {}, Dimension::Length);
  return cycle;
}

}  // namespace exmo
