// Random programs of every method and timing mode on the `exact` preset, the same on every
// platform from a seed: what the quality programs in bench/quality/ plan (docs/performance.md).
#pragma once

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "exmo/exmo.hpp"

namespace random_programs {

using exmo::Vec2;
using exmo::Vec3;
inline constexpr double pi = std::numbers::pi;

// ---------------------------------------------------------------------------------------------
// Random numbers that are the same on every platform: mt19937_64 and seed_seq are specified by
// the standard, the distributions are not, so the few needed are written here.

class Rng {
 public:
  Rng(std::uint64_t seed, std::uint64_t stream, std::uint64_t index) {
    std::seed_seq sequence{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32),
                           static_cast<std::uint32_t>(stream),
                           static_cast<std::uint32_t>(stream >> 32),
                           static_cast<std::uint32_t>(index)};
    engine_.seed(sequence);
  }
  //! In [0, 1).
  double uniform() { return static_cast<double>(engine_() >> 11) * 0x1.0p-53; }
  double uniform(double low, double high) { return low + (high - low) * uniform(); }
  //! In [low, high].
  int integer(int low, int high) {
    return low + static_cast<int>(engine_() % static_cast<std::uint64_t>(high - low + 1));
  }
  //! Standard normal, by Box–Muller.
  double normal() {
    const double u1 = 1.0 - uniform();  // (0, 1]
    const double u2 = uniform();
    return std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * pi * u2);
  }
  unsigned seed32() { return static_cast<unsigned>(engine_() >> 33) + 1u; }

 private:
  std::mt19937_64 engine_;
};

//! FNV-1a of a case's key: each case draws from its own stream, so that adding a case or
//! changing --count leaves every other program as it was.
inline std::uint64_t stream_of(const std::string& key) {
  std::uint64_t hash = 14695981039346656037ull;
  for (const char c : key) {
    hash ^= static_cast<unsigned char>(c);
    hash *= 1099511628211ull;
  }
  return hash;
}

//! The program could not be generated (no reachable one in the tries allowed).
struct GenerationFailure {
  std::string why;
};

// ---------------------------------------------------------------------------------------------
// The programs.

struct Context {
  exmo::Machine machine;
  exmo::Kinematics kinematics;
  double sample_time{0.01};
};

inline std::string header(const Context& context, const std::string& method) {
  return fmt::format("machine: exact\nmethod: {}\nsample_time: {}\n", method, context.sample_time);
}

inline std::string triple(const Vec3& q) {
  return fmt::format("[{:.6f}, {:.6f}, {:.6f}]", q[0], q[1], q[2]);
}
inline std::string point(const Vec2& p) { return fmt::format("[{:.6f}, {:.6f}]", p[0], p[1]); }

//! Cylinder lengths drawn inside the strokes, `margin` of each stroke kept clear at both ends.
inline Vec3 random_lengths(Rng& rng, const exmo::Machine& machine, double margin) {
  Vec3 lengths;
  for (int i = 0; i < 3; ++i) {
    const exmo::Cylinder& c = machine.cylinders[i];
    lengths[i] = c.min_length + (c.max_length - c.min_length) * rng.uniform(margin, 1.0 - margin);
  }
  return lengths;
}

//! PTP2 nodes: `fewest` to 6 cylinder-length triples, consecutive ones at least 30 mm apart.
inline std::vector<Vec3> ptp2_nodes(Rng& rng, const Context& context, int fewest) {
  const int count = rng.integer(fewest, 6);
  std::vector<Vec3> nodes;
  for (int tries = 0; static_cast<int>(nodes.size()) < count; ++tries) {
    if (tries > 1000) throw GenerationFailure{"no PTP2 node 30 mm from the one before"};
    const Vec3 node = random_lengths(rng, context.machine, 0.03);
    Vec3 joints;
    if (!context.kinematics.joints_from_cylinders(node, joints).ok()) continue;
    if (!nodes.empty() && (node - nodes.back()).norm() < 0.03) continue;
    nodes.push_back(node);
  }
  return nodes;
}

enum class Interp { Linear, Cubic };

inline std::string ptp2_yaml(const Context& context, const std::vector<Vec3>& nodes, Interp interp,
                             double node_tolerance, const std::string& timing) {
  std::string yaml = header(context, "ptp2") + "space: cylinders\n";
  if (interp == Interp::Linear) {
    yaml += fmt::format("interpolation: linear\nnode_tolerance: {:.4f}\n", node_tolerance);
  } else {
    yaml += "interpolation: cubic\n";
  }
  yaml += "points:\n";
  for (const Vec3& node : nodes) yaml += "  - " + triple(node) + "\n";
  return yaml + "timing: " + timing + "\n";
}

inline exmo::Plan plan_yaml(const std::string& yaml, const std::string& origin) {
  const exmo::Program program = exmo::parse_program(yaml, std::filesystem::current_path(), origin);
  return exmo::plan(program);
}

//! A PTP2 program in `mode`. The modes that take a total time (proportional, conventional) get
//! their minimum feasible one, which the planner names when refusing one far too short;
//! conventional has 3 nodes or more, at rest at the ends and at a random speed through the
//! others.
inline std::string ptp2_program(Rng& rng, const Context& context, const std::string& mode,
                                Interp interp) {
  const bool conventional = mode == "conventional";
  const std::vector<Vec3> nodes = ptp2_nodes(rng, context, conventional ? 3 : 2);
  const double tolerance = rng.uniform(0.001, 0.005);
  if (!conventional && mode != "proportional") {
    return ptp2_yaml(context, nodes, interp, tolerance, "{mode: " + mode + "}");
  }
  std::string speeds;
  if (conventional) {
    for (std::size_t k = 0; k < nodes.size(); ++k) {
      const double speed = k == 0 || k + 1 == nodes.size() ? 0.0 : rng.uniform(0.02, 0.2);
      speeds += (k == 0 ? "" : ", ") + fmt::format("{:.4f}", speed);
    }
    speeds = ", speeds: [" + speeds + "]";
  }
  const auto timed = [&](double total) {
    return ptp2_yaml(context, nodes, interp, tolerance,
                     fmt::format("{{mode: {}, total_time: {:.3f}{}}}", mode, total, speeds));
  };
  const std::string probe = timed(0.05);
  try {
    plan_yaml(probe, "total_time probe");
  } catch (const exmo::Error& error) {
    const exmo::ErrorContext& where = error.context();
    if (where.limit &&
        std::string(error.what()).find("minimum feasible time") != std::string::npos) {
      return timed(*where.limit);
    }
  }
  return probe;  // planned in 50 ms, or refused for another reason: planned (or refused) as is
}

inline bool plans(const std::string& yaml) {
  try {
    plan_yaml(yaml, "probe");
    return true;
  } catch (const exmo::Error&) {
    return false;
  }
}

//! The program of the highest value in [low, high] (to 0.5%, 4 decimals) for which `program`
//! plans, by bisection on its logarithm; the program at `low` when even that is refused.
inline std::string fastest(const std::function<std::string(double)>& program, double low,
                           double high) {
  if (!plans(program(low))) return program(low);
  if (plans(program(high))) return program(high);
  while (high / low > 1.005 && high - low > 2e-4) {
    const double middle = std::round(std::sqrt(low * high) * 1e4) / 1e4;
    if (middle <= low || middle >= high) break;
    (plans(program(middle)) ? low : high) = middle;
  }
  return program(low);
}

//! The bucket angle for a heading g and a cutting angle f: φ = g + f − teeth_angle.
inline double bucket_angle(const Context& context, double heading, double cutting_angle) {
  return heading + cutting_angle - context.machine.teeth_angle;
}

inline bool reachable(const Context& context, double x, double y, double phi) {
  Vec3 lengths;
  return context.kinematics.cylinders_from_tool({x, y, phi}, lengths).ok();
}

//! PTP1: 2 to 5 nodes at reachable tool poses (drawn from cylinder lengths), consecutive tips at
//! least 0.15 m apart, every node and 20 points of each segment (φ linear between the poses)
//! checked by the inverse kinematics; each node's cutting angle, referred to the direction of
//! motion there, keeps its drawn pose; total_time: min.
inline std::string ptp1_program(Rng& rng, const Context& context) {
  struct Node {
    double x, y, phi, speed, heading, cutting_angle;
  };
  const int count = rng.integer(2, 5);
  std::vector<Node> nodes;
  for (int tries = 0; static_cast<int>(nodes.size()) < count; ++tries) {
    if (tries > 2000) throw GenerationFailure{"no reachable PTP1 node"};
    Vec3 joints;
    exmo::ToolPose pose;
    if (!context.kinematics
             .tool_from_cylinders(random_lengths(rng, context.machine, 0.08), joints, pose)
             .ok()) {
      continue;
    }
    const double heading = rng.uniform(-pi, pi);
    const double cutting =
        std::remainder(pose.phi - heading + context.machine.teeth_angle, 2.0 * pi);
    const double phi = bucket_angle(context, heading, cutting);
    if (!reachable(context, pose.x, pose.y, phi)) continue;
    if (!nodes.empty()) {
      const Node& last = nodes.back();
      if (std::hypot(pose.x - last.x, pose.y - last.y) < 0.15) continue;
      const double turn = std::remainder(phi - last.phi, 2.0 * pi);
      bool ok = true;
      for (int j = 1; j < 20 && ok; ++j) {
        const double u = j / 20.0;
        ok = reachable(context, last.x + u * (pose.x - last.x), last.y + u * (pose.y - last.y),
                       last.phi + u * turn);
      }
      if (!ok) continue;
    }
    nodes.push_back({pose.x, pose.y, phi, rng.uniform(0.05, 0.5), heading, cutting});
  }
  // The cutting angle is referred to the direction of motion at each node (halfway round an
  // interior node's turn): it keeps each node's drawn pose.
  std::vector<exmo::Ptp1Node> programmed;
  for (const Node& n : nodes) programmed.push_back({n.x, n.y, n.speed, n.heading, n.cutting_angle});
  const std::vector<double> directions = exmo::ptp1_node_directions(programmed);
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    nodes[k].heading = directions[k];
    nodes[k].cutting_angle =
        std::remainder(nodes[k].phi - directions[k] + context.machine.teeth_angle, 2.0 * pi);
  }
  std::string yaml = header(context, "ptp1") + "total_time: min\n" +
                     fmt::format("node_tolerance: {:.4f}\npoints:\n", rng.uniform(0.002, 0.005));
  for (const Node& n : nodes) {
    yaml += fmt::format(
        "  - {{x: {:.6f}, y: {:.6f}, speed: {:.4f}, heading: {:.6f}, "
        "cutting_angle: {:.6f}}}\n",
        n.x, n.y, n.speed, n.heading, n.cutting_angle);
  }
  return yaml;
}

//! A CPC tool path of `type` from a reachable start, with the cutting angle there; every 1 cm of
//! it reachable holding that angle to the held heading (checked by the inverse kinematics).
inline std::string cpc_program(Rng& rng, const Context& context, const std::string& type,
                               bool time_optimal) {
  for (int tries = 0; tries < 2000; ++tries) {
    Vec3 joints;
    exmo::ToolPose start;
    if (!context.kinematics
             .tool_from_cylinders(random_lengths(rng, context.machine, 0.1), joints, start)
             .ok()) {
      continue;
    }
    const Vec2 p0{start.x, start.y};
    std::optional<exmo::ToolPath> path;
    std::string path_yaml, extra;
    if (type == "line") {
      const double heading = rng.uniform(-pi, pi);
      const Vec2 to = p0 + rng.uniform(0.3, 1.0) * Vec2{std::cos(heading), std::sin(heading)};
      path = exmo::ToolPath::line(p0, to);
      path_yaml = fmt::format("{{type: line, from: {}, to: {}}}", point(p0), point(to));
    } else if (type == "polyline") {
      std::vector<Vec2> points{p0};
      double heading = rng.uniform(-pi, pi);
      const int segments = rng.integer(2, 3);
      for (int k = 0; k < segments; ++k) {
        if (k > 0) heading += rng.uniform(-25.0, 25.0) * pi / 180.0;
        points.push_back(points.back() +
                         rng.uniform(0.15, 0.4) * Vec2{std::cos(heading), std::sin(heading)});
      }
      const double tolerance = rng.uniform(0.01, 0.03);
      path = exmo::ToolPath::rounded_polyline(points, tolerance);
      std::string list;
      for (const Vec2& p : points) list += (list.empty() ? "" : ", ") + point(p);
      path_yaml = fmt::format("{{type: polyline, points: [{}]}}", list);
      extra = fmt::format("node_tolerance: {:.4f}\n", tolerance);
    } else {
      const double radius = rng.uniform(0.3, 1.0);
      const double from = rng.uniform(-pi, pi);
      const double span = rng.uniform(0.3, 1.0) * (rng.uniform() < 0.5 ? -1.0 : 1.0);
      const Vec2 center = p0 - radius * Vec2{std::cos(from), std::sin(from)};
      path = exmo::ToolPath::arc(center, radius, from, from + span);
      path_yaml = fmt::format(
          "{{type: arc, center: {}, radius: {:.6f}, from_angle: {:.6f}, "
          "to_angle: {:.6f}}}",
          point(center), radius, from, from + span);
    }
    const double heading0 = path->held_heading(0.0)[0];
    const double delta =
        std::remainder(start.phi - heading0 + context.machine.teeth_angle, 2.0 * pi);
    bool ok = true;
    const int samples = static_cast<int>(std::ceil(path->length() / 0.01));
    for (int j = 0; j <= samples && ok; ++j) {
      const double l = path->length() * j / samples;
      const exmo::ToolPath::Point p = path->at(l);
      ok = reachable(context, p.position[0], p.position[1],
                     bucket_angle(context, path->held_heading(l)[0], delta));
    }
    if (!ok) continue;
    const auto program = [&](const std::string& timing) {
      return header(context, "cpc") + "path: " + path_yaml + "\n" + extra + timing +
             fmt::format(
                 "cutting_angle: {:.6f}\ncutting_angle_step: 0.05\n"
                 "cutting_angle_range: [{:.6f}, {:.6f}]\n",
                 delta, delta - 0.2, delta + 0.2);
    };
    if (time_optimal) return program("timing: {mode: time_optimal}\n");
    return fastest([&](double speed) { return program(fmt::format("speed: {:.4f}\n", speed)); },
                   0.02, 1.0);
  }
  throw GenerationFailure{"no reachable CPC " + type};
}

inline std::string inline_recording(const exmo::Recording& recording) {
  std::string t, columns[3];
  for (std::size_t k = 0; k < recording.times.size(); ++k) {
    const char* comma = k == 0 ? "" : ", ";
    t += fmt::format("{}{:.6f}", comma, recording.times[k]);
    for (int i = 0; i < 3; ++i)
      columns[i] += fmt::format("{}{:.7f}", comma, recording.positions[k][i]);
  }
  return fmt::format("recording:\n  t: [{}]\n  boom: [{}]\n  arm: [{}]\n  bucket: [{}]\n", t,
                     columns[0], columns[1], columns[2]);
}

//! Teach-in of a recording made from a random PTP2 plan: its table's cylinder columns at its
//! times, 0.2 s at rest added before and after, each length with N(0, 0.02 mm) noise added
//! (kept inside the stroke); decimate 2, 4 or 8.
inline std::string teach_in_from_ptp2(Rng& rng, const Context& context,
                                      const std::string& reproduce) {
  static const char* modes[] = {"time_optimal", "pump", "trapezoid", "cylinder_speed"};
  for (int tries = 0; tries < 20; ++tries) {
    const std::string mode = modes[rng.integer(0, 3)];
    const Interp interp = mode == "pump" || rng.uniform() < 0.5 ? Interp::Linear : Interp::Cubic;
    const std::string source = ptp2_program(rng, context, mode, interp);
    exmo::Plan planned;
    try {
      planned = plan_yaml(source, "teach-in source");
    } catch (const exmo::Error&) {
      continue;
    }
    // The operator holds still for 0.2 s before and after the motion, as a recording does.
    const std::vector<exmo::SetPoint>& rows = planned.table.rows;
    const int rest = static_cast<int>(std::lround(0.2 / context.sample_time));
    std::vector<Vec3> positions(rest, rows.front().cylinders);
    for (const exmo::SetPoint& row : rows) positions.push_back(row.cylinders);
    positions.insert(positions.end(), rest, rows.back().cylinders);
    exmo::Recording recording;
    for (std::size_t k = 0; k < positions.size(); ++k) {
      Vec3 q = positions[k];
      for (int i = 0; i < 3; ++i) {
        const exmo::Cylinder& c = context.machine.cylinders[i];
        q[i] = std::clamp(q[i] + 2e-5 * rng.normal(), c.min_length, c.max_length);
      }
      recording.times.push_back(static_cast<double>(k) * context.sample_time);
      recording.positions.push_back(q);
    }
    const int decimate = 1 << rng.integer(1, 3);
    return header(context, "teach_in") + "space: cylinders\n" +
           fmt::format("decimate: {}\nreproduce: {}\n", decimate, reproduce) +
           (reproduce == "linear" ? "node_tolerance: 0.001\n" : "") + inline_recording(recording);
  }
  throw GenerationFailure{"no PTP2 source plan for a recording"};
}

//! Teach-in as `exmo teach --dig-cycle` records it: the scripted operator's dig cycle on the
//! machine's recording plant (sensor noise and resolution), from a random start near
//! mid-stroke; decimate 2, 4 or 8 and the cycle closed, as `exmo teach` writes its program.
inline std::string teach_in_recorded(Rng& rng, const Context& context) {
  const exmo::PlantParameters plant = exmo::recording_plant(context.machine);
  Vec3 start = exmo::mid_stroke(context.machine);
  for (int i = 0; i < 3; ++i) {
    const exmo::Cylinder& c = context.machine.cylinders[i];
    start[i] += rng.uniform(-0.15, 0.15) * (c.max_length - c.min_length);
  }
  const exmo::LeverScript script =
      exmo::dig_cycle_levers(plant, exmo::CylinderLimits::from(context.machine), start);
  const exmo::Recording recording =
      exmo::record_manual(plant, script, start, context.sample_time, rng.seed32());
  const int decimate = 1 << rng.integer(1, 3);
  return header(context, "teach_in") + "space: cylinders\n" +
         fmt::format("decimate: {}\nclose_cycle: true\n", decimate) + inline_recording(recording);
}

// ---------------------------------------------------------------------------------------------
// The cases and the run.

struct Case {
  std::string key;    //!< for --case and the file names of --dump
  std::string label;  //!< the table's first column
  //! Whether the method times itself to the planning limits, so that B holds it; CPC at a
  //! constant speed and teach-in are timed by the program (its speed, its recording) and held
  //! only to the full limits, B_full.
  bool self_timed{true};
  std::function<std::string(Rng&, const Context&)> generate;
};

inline std::vector<Case> cases() {
  std::vector<Case> all;
  all.push_back({"ptp1", "PTP1, total_time: min, node_tolerance 2–5 mm", true,
                 [](Rng& rng, const Context& c) { return ptp1_program(rng, c); }});
  for (const std::string mode :
       {"time_optimal", "trapezoid", "cylinder_speed", "conventional", "proportional", "pump"}) {
    for (const Interp interp : {Interp::Linear, Interp::Cubic}) {
      // pump needs a linear path; proportional does not start at rest on one.
      if (mode == "pump" && interp == Interp::Cubic) continue;
      if (mode == "proportional" && interp == Interp::Linear) continue;
      const bool linear = interp == Interp::Linear;
      std::string label = "PTP2 " + mode;
      if (mode == "conventional" || mode == "proportional") {
        label += " (minimum feasible total_time)";
      }
      if (mode == "trapezoid") label += " (no total_time)";
      label += linear ? ", linear + node_tolerance 1–5 mm" : ", cubic";
      all.push_back({"ptp2-" + mode + (linear ? "-linear" : "-cubic"), label, true,
                     [mode, interp](Rng& rng, const Context& c) {
                       return ptp2_program(rng, c, mode, interp);
                     }});
    }
  }
  for (const bool optimal : {false, true}) {
    for (const std::string type : {"line", "polyline", "arc"}) {
      all.push_back(
          {std::string("cpc-") + (optimal ? "time_optimal-" : "speed-") + type,
           std::string("CPC ") +
               (optimal ? "time_optimal, " : "constant speed (the fastest that plans), ") + type,
           optimal, [type, optimal](Rng& rng, const Context& c) {
             return cpc_program(rng, c, type, optimal);
           }});
    }
  }
  all.push_back({"teach_in-ptp2-cubic", "teach-in of a PTP2 table + 0.02 mm noise, cubic", false,
                 [](Rng& rng, const Context& c) { return teach_in_from_ptp2(rng, c, "cubic"); }});
  all.push_back({"teach_in-ptp2-linear", "teach-in of a PTP2 table + 0.02 mm noise, linear", false,
                 [](Rng& rng, const Context& c) { return teach_in_from_ptp2(rng, c, "linear"); }});
  all.push_back({"teach_in-dig_cycle", "teach-in of `exmo teach --dig-cycle`, cycle closed", false,
                 [](Rng& rng, const Context& c) { return teach_in_recorded(rng, c); }});
  return all;
}

}  // namespace random_programs
