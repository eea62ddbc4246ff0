#include "exmo/methods/ptp1.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include "exmo/core/timing/timed_path.hpp"
#include "methods/planning.hpp"

namespace exmo {
namespace {

//! Share of the first and last segments (at most ptp1_max_ramp) over which the conventional law
//! gathers speed from rest and comes back to rest: the fixture starts and stops at rest.
constexpr double ptp1_ramp_share{0.1};
constexpr double ptp1_max_ramp{0.1};  //!< m
//! m; the bucket turns to the next segment's direction, and its cutting angle's rate changes,
//! over at least this far on either side of a node (at most a quarter of either segment), so
//! that the attitude has no kink where the tip's path has none, nor where it stops at a corner.
constexpr double ptp1_attitude_turn{0.1};
//! Grid points of the timing pipeline along the path.
constexpr int ptp1_grid_points{1000};

constexpr double two_pi = 2.0 * std::numbers::pi;

double direction_of(const Vec2& chord) { return std::atan2(chord.y(), chord.x()); }

}  // namespace

std::vector<double> ptp1_node_directions(const std::vector<Ptp1Node>& nodes) {
  std::vector<double> segments;
  for (std::size_t k = 0; k + 1 < nodes.size(); ++k) {
    segments.push_back(direction_of({nodes[k + 1].x - nodes[k].x, nodes[k + 1].y - nodes[k].y}));
  }
  std::vector<double> directions;
  for (std::size_t k = 0; k < nodes.size(); ++k) {
    if (k == 0) {
      directions.push_back(segments.front());
    } else if (k + 1 == nodes.size()) {
      directions.push_back(segments.back());
    } else {
      directions.push_back(segments[k - 1] +
                           0.5 * std::remainder(segments[k] - segments[k - 1], two_pi));
    }
  }
  return directions;
}

namespace {

//! PTP1's path: the polyline through the nodes with its corners rounded within node_tolerance,
//! the bucket held at the cutting angle f to the direction of motion.
struct Ptp1Path {
  std::vector<Vec2> positions;  //!< the nodes' tip positions
  std::vector<double> knots;    //!< each node's length along the polyline
  ToolDrivePath drive;
};

//! m, how far on either side of each interior node the bucket turns to the next direction.
std::vector<double> attitude_turns(const std::vector<double>& knots) {
  std::vector<double> turns(knots.size(), 0.0);
  for (std::size_t k = 1; k + 1 < knots.size(); ++k) {
    const double shorter = std::min(knots[k] - knots[k - 1], knots[k + 1] - knots[k]);
    turns[k] = std::min(ptp1_attitude_turn, 0.25 * shorter);
  }
  return turns;
}

//! The bucket-angle offset f − teeth angle at each node, unwrapped so that it turns the short way.
std::vector<double> cutting_offsets(const Ptp1Program& ptp1, double teeth_angle) {
  std::vector<double> offsets{ptp1.points[0].cutting_angle - teeth_angle};
  for (std::size_t k = 1; k < ptp1.points.size(); ++k) {
    const double f = ptp1.points[k].cutting_angle - teeth_angle;
    offsets.push_back(offsets.back() + std::remainder(f - offsets.back(), two_pi));
  }
  return offsets;
}

//! The bucket turns through each node over [l_k − w, l_k + w]; f, linear along each segment, has
//! its kink at the node blended over the same stretch, so that the bucket's rate has no jump
//! anywhere.
Ptp1Path ptp1_path(const Ptp1Program& ptp1, const Kinematics& kinematics) {
  std::vector<Vec2> positions;
  for (const Ptp1Node& node : ptp1.points) positions.emplace_back(node.x, node.y);
  std::vector<double> knots = detail::polyline_knots(positions);
  const ToolPath path = ToolPath::rounded_polyline(positions, ptp1.node_tolerance)
                            .with_heading_turns(attitude_turns(knots));
  std::vector<double> blends{0.0};
  for (std::size_t k = 1; k < positions.size(); ++k) {
    blends.push_back(path.heading_turn_half_length(k));
  }
  ToolDrivePath drive(kinematics, path, knots,
                      cutting_offsets(ptp1, kinematics.machine().teeth_angle), true, blends);
  return {std::move(positions), std::move(knots), std::move(drive)};
}

void describe_path(const Ptp1Program& ptp1, const Ptp1Path& path, PlanSummary& summary) {
  const std::size_t n = ptp1.points.size();
  summary.path =
      fmt::format("work-space polyline through {} nodal points, {:.3f} m", n, path.drive.length());
  if (n > 2) {
    summary.path += ptp1.node_tolerance > 0.0
                        ? fmt::format(", corners rounded within {:g} mm of each node",
                                      ptp1.node_tolerance * 1000.0)
                        : ", through every node exactly, stopping at each corner";
  }
  summary.nodal_points = static_cast<int>(n);
  const std::vector<double> directions = ptp1_node_directions(ptp1.points);
  for (std::size_t k = 0; k < n; ++k) {
    const double off = std::remainder(ptp1.points[k].heading - directions[k], two_pi);
    if (std::abs(off) > 10.0 * std::numbers::pi / 180.0) {
      summary.warnings.push_back(fmt::format(
          "node {}: heading {:.3f} rad is {:.1f}° off the direction of motion there ({:.3f} "
          "rad); the cutting angle is held to the direction of motion",
          k, ptp1.points[k].heading, off * 180.0 / std::numbers::pi, directions[k]));
    }
  }
}

//! Where the path first leaves the workspace, scanned along each segment (its nodes are in it,
//! the path between them need not be), named by the nearest node; none if the scan misses it or
//! `error` is no refusal of the kind Unreachable.
std::optional<PlanError> off_workspace(const Ptp1Path& path, const std::invalid_argument& error) {
  if (const auto* refused = dynamic_cast<const Error*>(&error);
      !refused || refused->kind() != ErrorKind::Unreachable) {
    return std::nullopt;
  }
  constexpr int samples = 256;  // per segment
  const std::vector<double>& knots = path.knots;
  for (std::size_t k = 1; k < knots.size(); ++k) {
    for (int i = 0; i <= samples; ++i) {
      const double along = knots[k - 1] + (knots[k] - knots[k - 1]) * i / samples;
      DrivePoint point;
      const KinematicsResult result = path.drive.evaluate(along, point);
      if (result.ok()) continue;
      const std::size_t nearest = along - knots[k - 1] < knots[k] - along ? k - 1 : k;
      ErrorContext context = ErrorContext::of_value(
          result.value, result.value < result.low ? result.low : result.high);
      context.key = fmt::format("points[{}]", nearest);
      return PlanError(fmt::format("points[{}]: ptp1's path leaves the workspace between node {} "
                                   "and node {}, {:.3f} m along it: {}",
                                   nearest, k - 1, k, along, describe(result)),
                       ErrorKind::Unreachable, std::move(context));
    }
  }
  return std::nullopt;
}

//! The conventional speeds, from rest over a ramp and back to rest over another.
SpeedProgram conventional_program(const Ptp1Program& ptp1, const std::vector<double>& knots) {
  const std::size_t n = knots.size();
  std::vector<double> node_speeds;
  for (const Ptp1Node& node : ptp1.points) node_speeds.push_back(node.speed);
  const double ramp_in = std::min(ptp1_ramp_share * knots[1], ptp1_max_ramp);
  const double ramp_out = std::min(ptp1_ramp_share * (knots[n - 1] - knots[n - 2]), ptp1_max_ramp);
  return SpeedProgram::conventional(knots, node_speeds, node_speeds, ramp_in, ramp_out);
}

//! The speed program: the conventional speeds, the trapezoid's speed and acceleration, or none.
SpeedProgram speed_program(const Ptp1Program& ptp1, const Ptp1Path& path) {
  switch (ptp1.timing) {
    case Ptp1Timing::TimeOptimal:
      return SpeedProgram::none(path.drive.length());
    case Ptp1Timing::Trapezoid:
      return SpeedProgram::constant(path.drive.length(), ptp1.speed, ptp1.acceleration);
    case Ptp1Timing::Conventional:
      break;
  }
  return conventional_program(ptp1, path.knots);
}

//! The law: the program itself, or the conventional speeds scaled to total_time (or to the
//! shortest time, total_time: min).
TimedPath::Fitted ptp1_law(const Ptp1Program& ptp1, const TimedPath& timed, const ToolPath& path,
                           PlanSummary& summary) {
  if (ptp1.timing != Ptp1Timing::Conventional) return {timed.law(), 1.0};
  if (ptp1.minimum_time) {
    TimedPath::Fitted fastest{timed.fastest(), TimedPath::infinity_factor};
    summary.notes.push_back(
        fmt::format("total_time: min planned the motion in {:.3f} s", fastest.law.duration()));
    return fastest;
  }
  return detail::fit_total_time(
      timed, ptp1.total_time, "total_time", "along this path",
      path.corners().empty()
          ? ""
          : " (the tool stops at each sharp corner: node_tolerance > 0 rounds them)");
}

void time_path(const Program& program, const Kinematics& kinematics, const CylinderLimits& limits,
               const Ptp1Path& path, const SpeedProgram& speeds, Plan& plan) {
  const Ptp1Program& ptp1 = program.ptp1();
  const TimedPath timed(path.drive, limits, speeds, ptp1_grid_points);
  const TimedPath::Fitted fitted = ptp1_law(ptp1, timed, path.drive.path(), plan.summary);
  detail::note_slowed(timed.slowed(fitted.law, fitted.factor), plan, path.knots);
  plan.table =
      detail::sample_law(kinematics, path.drive, fitted.law, program,
                         ptp1.timing == Ptp1Timing::Conventional ? "total_time" : "timing");
}

PlanError limit_break(const ValidationError& error, const SetPointTable& table,
                      const std::vector<double>& knots) {
  const std::size_t row = std::min<std::size_t>(error.sample, table.rows.size() - 1);
  const double along = table.rows[row].s;
  const std::size_t nearest = detail::nearest_knot(knots, along);
  ErrorContext context = error.context();
  context.key = fmt::format("points[{}]", nearest);
  return PlanError(
      fmt::format("ptp1 breaks a limit: {} at {:.3f} m along the path, nearest node {}",
                  error.what(), along, nearest),
      ErrorKind::Limit, std::move(context));
}

}  // namespace

Plan plan_ptp1(const Program& program) {
  const Ptp1Program& ptp1 = program.ptp1();
  const Kinematics kinematics(program.machine);
  const CylinderLimits limits = planning_limits_of(program);
  const Ptp1Path path = ptp1_path(ptp1, kinematics);
  Plan plan = detail::begin_plan(program, limits, std::string(name(ptp1.timing)));
  describe_path(ptp1, path, plan.summary);
  const SpeedProgram speeds = speed_program(ptp1, path);
  detail::as_plan_error(
      [&] { time_path(program, kinematics, limits, path, speeds, plan); }, {},
      [&path](const std::invalid_argument& error) { return off_workspace(path, error); });
  detail::finish_plan(
      plan, limits_of(program),
      [&](const ValidationError& error) { return limit_break(error, plan.table, path.knots); },
      path.positions);
  for (const Ptp1Node& node : ptp1.points) {
    plan.marks.node_velocities.emplace_back(node.speed * std::cos(node.heading),
                                            node.speed * std::sin(node.heading));
  }
  return plan;
}

}  // namespace exmo
