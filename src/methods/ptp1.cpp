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

Plan plan_ptp1(const Program& program) {
  const Ptp1Program& ptp1 = program.ptp1();
  const Kinematics kinematics(program.machine);
  const CylinderLimits limits = planning_limits_of(program);
  const std::size_t n = ptp1.points.size();

  // The path: the polyline with its corners rounded within node_tolerance, the bucket held at
  // the cutting angle f to the direction of motion and turning through each node over
  // [l_k − w, l_k + w]; f, linear along each segment, has its kink at the node blended over the
  // same stretch, so that the bucket's rate has no jump anywhere.
  std::vector<Vec2> positions;
  for (const Ptp1Node& node : ptp1.points) positions.emplace_back(node.x, node.y);
  const ToolPath rounded = ToolPath::rounded_polyline(positions, ptp1.node_tolerance);
  std::vector<double> knots{0.0};
  for (std::size_t k = 1; k < n; ++k) {
    knots.push_back(knots.back() + (positions[k] - positions[k - 1]).norm());
  }
  std::vector<double> turns(n, 0.0);
  for (std::size_t k = 1; k + 1 < n; ++k) {
    const double shorter = std::min(knots[k] - knots[k - 1], knots[k + 1] - knots[k]);
    turns[k] = std::min(ptp1_attitude_turn, 0.25 * shorter);
  }
  const ToolPath path = rounded.with_heading_turns(turns);
  std::vector<double> offsets{ptp1.points[0].cutting_angle - program.machine.teeth_angle};
  std::vector<double> blends{0.0};
  for (std::size_t k = 1; k < n; ++k) {
    const double f = ptp1.points[k].cutting_angle - program.machine.teeth_angle;
    offsets.push_back(offsets.back() + std::remainder(f - offsets.back(), two_pi));
    blends.push_back(path.heading_turn_half_length(k));
  }
  const ToolDrivePath drive(kinematics, path, knots, offsets, true, blends);

  Plan plan = detail::begin_plan(program, limits, std::string(name(ptp1.timing)));
  PlanSummary& summary = plan.summary;
  summary.path =
      fmt::format("work-space polyline through {} nodal points, {:.3f} m", n, path.length());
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

  const auto nearest_node = [&](double along) { return detail::nearest_knot(knots, along); };
  // Where the path first leaves the workspace, scanned along each segment (its nodes are in it,
  // the path between them need not be), named by the nearest node; none if the scan misses it.
  const auto off_workspace = [&]() -> std::optional<PlanError> {
    constexpr int samples = 256;  // per segment
    for (std::size_t k = 1; k < n; ++k) {
      for (int i = 0; i <= samples; ++i) {
        const double along = knots[k - 1] + (knots[k] - knots[k - 1]) * i / samples;
        DrivePoint point;
        const KinematicsResult result = drive.evaluate(along, point);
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
  };

  // The speed program: the conventional speeds (from rest over a ramp, back to rest over
  // another), the trapezoid's speed and acceleration, or none.
  const SpeedProgram speeds = [&] {
    if (ptp1.timing == Ptp1Timing::TimeOptimal) return SpeedProgram::none(path.length());
    if (ptp1.timing == Ptp1Timing::Trapezoid) {
      return SpeedProgram::constant(path.length(), ptp1.speed, ptp1.acceleration);
    }
    std::vector<double> node_speeds;
    for (const Ptp1Node& node : ptp1.points) node_speeds.push_back(node.speed);
    const double ramp_in = std::min(ptp1_ramp_share * knots[1], ptp1_max_ramp);
    const double ramp_out =
        std::min(ptp1_ramp_share * (knots[n - 1] - knots[n - 2]), ptp1_max_ramp);
    return SpeedProgram::conventional(knots, node_speeds, node_speeds, ramp_in, ramp_out);
  }();

  try {
    const TimedPath timed(drive, limits, speeds, ptp1_grid_points);
    TimedPath::Fitted fitted{};
    if (ptp1.timing != Ptp1Timing::Conventional) {
      fitted = {timed.law(), 1.0};
    } else if (ptp1.minimum_time) {
      fitted = {timed.fastest(), TimedPath::infinity_factor};
      summary.warnings.push_back(
          fmt::format("total_time: min planned the motion in {:.3f} s", fitted.law.duration()));
    } else {
      fitted = detail::fit_total_time(
          timed, ptp1.total_time, "total_time", "along this path",
          path.corners().empty()
              ? ""
              : " (the tool stops at each sharp corner: node_tolerance > 0 rounds them)");
    }
    detail::require_table_rows(detail::table_rows(fitted.law.duration(), program.sample_time),
                               program,
                               ptp1.timing == Ptp1Timing::Conventional ? "total_time" : "timing");
    detail::note_slowed(timed.slowed(fitted.law, fitted.factor), plan,
                        [&](double along) { return fmt::format("node {}", nearest_node(along)); });
    plan.table = sample_table(kinematics, drive, fitted.law, program.sample_time);
  } catch (const PlanError&) {
    throw;
  } catch (const std::invalid_argument& error) {
    if (const auto* refused = dynamic_cast<const Error*>(&error);
        refused && refused->kind() == ErrorKind::Unreachable) {
      if (std::optional<PlanError> where = off_workspace(); where) throw *where;
    }
    throw PlanError(error.what(), error);
  }
  detail::finish_plan(
      plan, limits_of(program),
      [&](const ValidationError& error) {
        const std::size_t row = std::min<std::size_t>(error.sample, plan.table.rows.size() - 1);
        const double along = plan.table.rows[row].s;
        const std::size_t nearest = nearest_node(along);
        ErrorContext context = error.context();
        context.key = fmt::format("points[{}]", nearest);
        return PlanError(
            fmt::format("ptp1 breaks a limit: {} at {:.3f} m along the path, nearest node {}",
                        error.what(), along, nearest),
            ErrorKind::Limit, std::move(context));
      },
      positions);
  for (const Ptp1Node& node : ptp1.points) {
    plan.marks.node_velocities.emplace_back(node.speed * std::cos(node.heading),
                                            node.speed * std::sin(node.heading));
  }
  return plan;
}

}  // namespace exmo
