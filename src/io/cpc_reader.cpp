#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "exmo/methods/cpc.hpp"
#include "io/method_readers.hpp"

namespace exmo {
namespace {

//! The path; a polyline's corners rounded within the root's `node_tolerance` (m of tip).
ToolPath read_path(const YamlReader& reader, const YAML::Node& root) {
  const YAML::Node node = root["path"];
  if (!node.IsMap() || !node["type"]) reader.fail(node, "path", "expected a map with a type");
  const std::string type = reader.string(node["type"], "path.type");
  if (type != "polyline" && root["node_tolerance"]) {
    reader.fail(root["node_tolerance"], "node_tolerance",
                fmt::format("only a polyline has corners to round; a {} has none", type));
  }
  try {
    if (type == "line") {
      reader.expect_keys(node, "path", {"type", "from", "to"}, {});
      return ToolPath::line(reader.point(node["from"], "path.from"),
                            reader.point(node["to"], "path.to"));
    }
    if (type == "arc") {
      reader.expect_keys(node, "path", {"type", "center", "radius", "from_angle", "to_angle"}, {});
      return ToolPath::arc(reader.point(node["center"], "path.center"),
                           reader.positive(node["radius"], "path.radius", Dimension::Length),
                           reader.quantity(node["from_angle"], "path.from_angle", Dimension::Angle),
                           reader.quantity(node["to_angle"], "path.to_angle", Dimension::Angle));
    }
    if (type == "polyline") {
      reader.expect_keys(node, "path", {"type", "points"}, {});
      const YAML::Node points = node["points"];
      if (!points.IsSequence()) reader.fail(points, "path.points", "expected a list of [x, y]");
      std::vector<Vec2> vertices;
      std::vector<double> segment_lengths;
      for (std::size_t k = 0; k < points.size(); ++k) {
        vertices.push_back(reader.point(points[k], fmt::format("path.points[{}]", k)));
        if (k > 0) segment_lengths.push_back((vertices[k] - vertices[k - 1]).norm());
      }
      const double tolerance =
          read_node_tolerance(reader, root, segment_lengths, Dimension::Length);
      ToolPath path = ToolPath::rounded_polyline(vertices, tolerance);
      const std::vector<double> corners = path.corners();
      if (!corners.empty()) {
        // The corner's vertex: the one whose length along the path is the first corner's.
        double length = 0.0;
        std::size_t k = 1;
        for (; k + 1 < vertices.size(); ++k) {
          length += (vertices[k] - vertices[k - 1]).norm();
          if (std::abs(length - corners.front()) < 1e-12) break;
        }
        reader.fail(points[k], fmt::format("path.points[{}]", k),
                    "the path turns here: a cutting angle to the direction of motion cannot be "
                    "held through a sharp corner; give node_tolerance > 0 to round it, use an "
                    "arc, or one program per straight part");
      }
      return path;
    }
  } catch (const ProgramError&) {
    throw;  // the reader's own, already at its key
  } catch (const std::invalid_argument& error) {
    reader.fail(node, "path", error.what());
  }
  reader.fail(node["type"], "path.type",
              fmt::format("expected line, polyline or arc, got '{}'", type));
}

//! `speed` alone or `timing: {mode: conventional, speed}` (the set speed, constant), or
//! `timing: {mode: trapezoid, speed, acceleration}` or `timing: {mode: time_optimal}`.
void read_cpc_timing(const YamlReader& reader, const YAML::Node& root, CpcProgram& cpc) {
  const YAML::Node timing = root["timing"];
  if (!timing) {
    if (!root["speed"]) reader.fail(root, "speed", "missing required key", ErrorKind::Key);
    cpc.speed = reader.positive(root["speed"], "speed", Dimension::Speed);
    return;
  }
  if (root["speed"]) {
    reader.fail(root["speed"], "speed",
                "give the speed in timing (timing: {mode: trapezoid, speed, acceleration}), or "
                "speed without timing");
  }
  if (!timing.IsMap() || !timing["mode"]) {
    reader.fail(timing, "timing",
                "expected {mode: conventional, speed}, {mode: trapezoid, speed, acceleration} "
                "or {mode: time_optimal}");
  }
  const std::string mode = reader.string(timing["mode"], "timing.mode");
  if (mode == "conventional") {
    reader.expect_keys(timing, "timing", {"mode", "speed"}, {});
    cpc.speed = reader.positive(timing["speed"], "timing.speed", Dimension::Speed);
  } else if (mode == "time_optimal") {
    reader.expect_keys(timing, "timing", {"mode"}, {});
    cpc.timing = CpcTiming::TimeOptimal;
  } else if (mode == "trapezoid") {
    cpc.timing = CpcTiming::Trapezoid;
    read_trapezoid(reader, timing, cpc.speed, cpc.acceleration);
  } else {
    reader.fail(timing["mode"], "timing.mode",
                fmt::format("expected conventional, trapezoid or time_optimal for a cpc path, got "
                            "'{}'",
                            mode));
  }
}

}  // namespace

CpcProgram read_cpc(const YamlReader& reader, const YAML::Node& root,
                    const Kinematics& kinematics) {
  reader.expect_keys(
      root, "", {"machine", "method", "path", "cutting_angle"},
      {"sample_time", "limits", "utilization", "faults", "simulation", "control",
                      "fences", "fence_margin", "guard", "speed", "timing",
       "cutting_angle_step", "cutting_angle_range", "close_cycle", "node_tolerance"});
  CpcProgram cpc;
  cpc.path = read_path(reader, root);
  read_cpc_timing(reader, root, cpc);
  cpc.cutting_angle = reader.quantity(root["cutting_angle"], "cutting_angle", Dimension::Angle);
  if (root["cutting_angle_step"]) {
    cpc.cutting_angle_step =
        reader.positive(root["cutting_angle_step"], "cutting_angle_step", Dimension::Angle);
  }
  cpc.min_cutting_angle = cpc.max_cutting_angle = cpc.cutting_angle;
  if (root["cutting_angle_range"]) {
    const auto range =
        reader.list(root["cutting_angle_range"], "cutting_angle_range", 2, Dimension::Angle);
    if (!(range[0] <= cpc.cutting_angle && cpc.cutting_angle <= range[1])) {
      reader.fail(root["cutting_angle_range"], "cutting_angle_range",
                  fmt::format("[{:.6g}, {:.6g}] rad must contain the cutting angle {:.6g} rad",
                              range[0], range[1], cpc.cutting_angle));
    }
    cpc.min_cutting_angle = range[0];
    cpc.max_cutting_angle = range[1];
  }
  if (root["close_cycle"]) {
    const std::string close = reader.string(root["close_cycle"], "close_cycle");
    if (close != "true" && close != "false") {
      reader.fail(root["close_cycle"], "close_cycle", "expected true or false");
    }
    cpc.close_cycle = close == "true";
  }
  // Eq. (7)'s search bounded before it is tried (the whole path's is checked when planned).
  if (const auto excess = cutting_angle_search_excess(cpc, 1.0)) {
    reader.fail(root[excess->key], excess->key, excess->reason, ErrorKind::Limit);
  }
  // The path's start must be reachable at some allowed cutting angle; the rest is planned.
  const ToolPath::Point start = cpc.path->at(0.0);
  const bool reachable =
      holdable_cutting_angle(cpc, kinematics, start.position, start.tangent).has_value();
  if (!reachable) {
    reader.fail(root["path"], "path",
                fmt::format("its start ({}, {}) m is out of reach at every cutting angle in "
                            "[{:.6g}, {:.6g}] rad",
                            start.position.x(), start.position.y(), cpc.min_cutting_angle,
                            cpc.max_cutting_angle));
  }
  return cpc;
}

}  // namespace exmo
