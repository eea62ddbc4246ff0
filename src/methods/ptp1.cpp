#include "exmo/methods/ptp1.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

#include "methods/planning.hpp"

namespace exmo {
namespace {

//! Share of the first and last segments (at most ptp1_max_ramp) over which the tool gathers
//! speed from rest and comes back to rest: the fixture starts and stops at rest.
constexpr double ptp1_ramp_share{0.1};
constexpr double ptp1_max_ramp{0.1};  //!< m

constexpr double two_pi = 2.0 * std::numbers::pi;
constexpr double infinity = std::numeric_limits<double>::infinity();

//! Share of each acceleration limit a rounded corner's bend may take at the corner's speed; the
//! rest is for the speed changes on either side of it.
constexpr double corner_acceleration_share{0.9};

//! The paced law's speeds at its grid points: each node's conventional speed times one common
//! factor, but no faster than its corner allows.
struct SpeedProfile {
  std::vector<double> grid;        //!< m along the path
  std::vector<double> programmed;  //!< conventional speeds, 0 at the ends (rest)
  std::vector<double> caps;        //!< m/s, infinite where no corner limits the speed
  std::vector<int> nodes;          //!< the node of each grid point, −1 at the ends

  void add(double at, double speed, double cap, int node) {
    if (!grid.empty() && at <= grid.back()) {
      // Two blends that meet share their grid point, at the slower of their speeds.
      programmed.back() = std::min(programmed.back(), speed);
      caps.back() = std::min(caps.back(), cap);
      return;
    }
    grid.push_back(at);
    programmed.push_back(speed);
    caps.push_back(cap);
    nodes.push_back(node);
  }
  std::vector<double> speeds(double factor) const {
    std::vector<double> values;
    for (std::size_t k = 0; k < grid.size(); ++k)
      values.push_back(std::min(factor * programmed[k], caps[k]));
    return values;
  }
  //! s: the speed changes linearly in time, so each interval takes its length at the mean speed.
  double duration(double factor) const {
    double time = 0.0;
    for (std::size_t k = 0; k + 1 < grid.size(); ++k) {
      const double mean = 0.5 * (std::min(factor * programmed[k], caps[k]) +
                                 std::min(factor * programmed[k + 1], caps[k + 1]));
      time += (grid[k + 1] - grid[k]) / mean;
    }
    return time;
  }
  //! The common factor for which the motion takes total_time, or none when the corners alone
  //! take longer.
  std::optional<double> factor_for(double total_time) const {
    double high = duration(1.0) / total_time;  // exact when no cap binds
    for (int doubling = 0; duration(high) > total_time; ++doubling) {
      if (doubling == 64) return std::nullopt;
      high *= 2.0;
    }
    double low = 0.5 * high;
    for (int i = 0; i < 100 && high - low > 1e-12 * high; ++i) {
      const double middle = 0.5 * (low + high);
      (duration(middle) > total_time ? low : high) = middle;
    }
    return high;
  }
};

//! The fastest speed along the path (m/s) at which the tool may pass the blend [at − w, at + w]
//! at constant speed: L''·v² within the share of each acceleration limit, L'·v within each speed
//! limit and the pump's flow, sampled at 33 points of the blend.
double corner_speed(const ToolDrivePath& drive, double at, double w, const CylinderLimits& limits) {
  constexpr int samples = 32;
  double cap = infinity;
  for (int i = 0; i <= samples; ++i) {
    DrivePoint point;
    const Side side = i == samples ? Side::Before : Side::After;
    if (!drive.evaluate(at - w + 2.0 * w * i / samples, point, side).ok()) continue;
    const PathPoint& cylinders = point.cylinders;
    for (int j = 0; j < 3; ++j) {
      if (cylinders.ddq[j] != 0.0) {
        cap = std::min(cap, std::sqrt(corner_acceleration_share * limits.max_acceleration[j] /
                                      std::abs(cylinders.ddq[j])));
      }
      if (cylinders.dq[j] != 0.0)
        cap = std::min(cap, limits.max_speed[j] / std::abs(cylinders.dq[j]));
    }
    const double flow = limits.flow(cylinders.dq);
    if (limits.pump_flow_m3s > 0.0 && flow > 0.0) cap = std::min(cap, limits.pump_flow_m3s / flow);
  }
  return cap;
}

}  // namespace

double bucket_angle_of(const Ptp1Node& node, const Machine& machine) {
  return node.heading + node.cutting_angle - machine.teeth_angle;
}

Plan plan_ptp1(const Program& program) {
  const Ptp1Program& ptp1 = program.ptp1();
  const Kinematics kinematics(program.machine);
  const CylinderLimits limits = planning_limits_of(program);
  const std::size_t n = ptp1.points.size();

  std::vector<Vec2> positions;
  for (const Ptp1Node& node : ptp1.points) positions.emplace_back(node.x, node.y);
  ToolPath path = ToolPath::rounded_polyline(positions, ptp1.node_tolerance);
  // Node lengths along the path, and φ at each node unwrapped so that it turns the short way;
  // φ's corners are rounded over the same lengths as the path's.
  std::vector<double> knots{0.0}, offsets{bucket_angle_of(ptp1.points[0], program.machine)};
  std::vector<double> blends{0.0};
  for (std::size_t k = 1; k < n; ++k) {
    knots.push_back(knots.back() + (positions[k] - positions[k - 1]).norm());
    const double phi = bucket_angle_of(ptp1.points[k], program.machine);
    offsets.push_back(offsets.back() + std::remainder(phi - offsets.back(), two_pi));
    blends.push_back(path.corner_half_length(k));
  }
  const ToolDrivePath drive(kinematics, path, knots, offsets, false, blends);

  Plan plan = detail::begin_plan(program, limits, "conventional speeds");
  PlanSummary& summary = plan.summary;
  summary.path =
      fmt::format("work-space polyline through {} nodal points, {:.3f} m", n, path.length());
  if (n > 2) {
    summary.path += ptp1.node_tolerance > 0.0
                        ? fmt::format(", corners rounded within {:g} mm of each node",
                                      ptp1.node_tolerance * 1000.0)
                        : ", through every node exactly";
  }
  summary.nodal_points = static_cast<int>(n);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const Vec2 chord = positions[k + 1] - positions[k];
    const double direction = std::atan2(chord.y(), chord.x());
    const double off = std::remainder(ptp1.points[k].heading - direction, two_pi);
    if (std::abs(off) > 10.0 * std::numbers::pi / 180.0) {
      summary.warnings.push_back(fmt::format(
          "node {}: heading {:.3f} rad is {:.1f}° off the direction to node {} ({:.3f} rad); the "
          "cutting angle is held to the heading",
          k, ptp1.points[k].heading, off * 180.0 / std::numbers::pi, k + 1, direction));
    }
  }

  // Speeds: rest, a ramp to the first node's speed, the node speeds (held over each rounded
  // corner, at most what the corner allows), a ramp back to rest.
  const double first = knots[1], last = knots.back() - knots[n - 2];
  const double ramp_in = std::min(ptp1_ramp_share * first, ptp1_max_ramp);
  const double ramp_out = std::min(ptp1_ramp_share * last, ptp1_max_ramp);
  SpeedProfile profile;
  profile.add(0.0, 0.0, infinity, -1);
  for (std::size_t k = 0; k < n; ++k) {
    const int node = static_cast<int>(k);
    const double speed = ptp1.points[k].speed;
    if (k == 0) {
      profile.add(ramp_in, speed, infinity, node);
    } else if (k == n - 1) {
      profile.add(knots.back() - ramp_out, speed, infinity, node);
    } else if (const double w = blends[k]; w > 0.0) {
      const double cap = corner_speed(drive, knots[k], w, limits);
      profile.add(knots[k] - w, speed, cap, node);
      profile.add(knots[k] + w, speed, cap, node);
    } else {
      profile.add(knots[k], speed, infinity, node);
    }
  }
  profile.add(knots.back(), 0.0, infinity, -1);

  // The table at total time T, or none where the corners alone take longer or it breaks a
  // speed, acceleration or pump limit (those a longer time can mend).
  const auto table_at = [&](double total_time) -> std::optional<SetPointTable> {
    const std::optional<double> factor = profile.factor_for(total_time);
    if (!factor) return std::nullopt;
    detail::require_table_rows(detail::table_rows(total_time, program.sample_time), program,
                               "total_time");
    SetPointTable table = sample_table(kinematics, drive,
                                       paced_law(profile.grid, profile.speeds(*factor), total_time),
                                       program.sample_time);
    try {
      validate(table, program.machine, limits);
    } catch (const ValidationError& error) {
      if (error.quantity == "length" || error.quantity == "time") throw;
      return std::nullopt;
    }
    return table;
  };
  // The shortest total time (to the millisecond) at which table_at gives a table, if any up to
  // the longest table a plan may have.
  const auto minimum_time = [&]() -> std::optional<double> {
    const double longest = (program.max_table_rows - 1.0) * program.sample_time;
    double low = 0.0, high = std::min(1.0, longest);
    const auto feasible = [&](double time) {
      try {
        return table_at(time).has_value();
      } catch (const std::invalid_argument&) {
        return false;  // a sample time too coarse for so short a motion
      }
    };
    while (!feasible(high)) {
      if (high >= longest) return std::nullopt;
      low = high;
      high = std::min(2.0 * high, longest);
    }
    while (high - low > 1e-3) {
      const double middle = 0.5 * (low + high);
      (feasible(middle) ? high : low) = middle;
    }
    const double rounded = std::ceil(high * 1e3) / 1e3;
    return feasible(rounded) ? rounded : high;
  };

  double total_time = ptp1.total_time;
  try {
    std::optional<SetPointTable> table;
    if (ptp1.minimum_time) {
      const std::optional<double> minimum = minimum_time();
      if (!minimum) {
        throw PlanError(
            "total_time: min: no total time up to the longest table a plan may have keeps this "
            "program within the limits (a corner at speed needs node_tolerance > 0)",
            ErrorKind::Limit, [] {
              ErrorContext context;
              context.key = "total_time";
              return context;
            }());
      }
      total_time = *minimum;
      table = table_at(total_time);
    } else {
      table = table_at(total_time);
      if (!table) {
        if (const std::optional<double> minimum = minimum_time(); minimum) {
          ErrorContext context = ErrorContext::of_value(total_time, *minimum);
          context.key = "total_time";
          const bool sharp = !path.corners().empty();
          throw PlanError(
              fmt::format("total_time {:.3f} s is shorter than the limits allow for the programmed "
                          "conventional speeds{}: the minimum feasible time is {:.3f} s{}",
                          total_time, n > 2 ? " and the corners" : "", *minimum,
                          sharp ? " (the velocity jumps at each sharp corner: node_tolerance > 0 "
                                  "rounds them)"
                                : ""),
              ErrorKind::Limit, std::move(context));
        }
      }
    }
    if (table) {
      plan.table = std::move(*table);
    } else {
      // No total time mends it: planned as programmed, so that the validator names the break.
      const std::optional<double> factor = profile.factor_for(total_time);
      plan.table =
          sample_table(kinematics, drive,
                       paced_law(profile.grid, profile.speeds(factor.value_or(1.0)), total_time),
                       program.sample_time);
    }
  } catch (const std::invalid_argument& error) {
    throw PlanError(error.what(), error);
  }
  if (ptp1.minimum_time) {
    summary.warnings.push_back(
        fmt::format("total_time: min planned the motion in {:.3f} s", total_time));
  }
  if (const std::optional<double> factor = profile.factor_for(total_time); factor) {
    for (std::size_t g = 0; g < profile.grid.size(); ++g) {
      const double scaled = *factor * profile.programmed[g];
      const bool repeated = g > 0 && profile.nodes[g - 1] == profile.nodes[g];
      if (profile.caps[g] < scaled && !repeated) {
        summary.lowered_nodes.push_back({profile.nodes[g], scaled, profile.caps[g]});
        summary.warnings.push_back(fmt::format(
            "node {}: speed lowered from {:.3f} to {:.3f} m/s so that its corner, rounded within "
            "{:g} mm, stays within the limits",
            profile.nodes[g], scaled, profile.caps[g], ptp1.node_tolerance * 1000.0));
      }
    }
  }
  detail::finish_plan(
      plan, limits_of(program),
      [&](const ValidationError& error) {
        std::string hint;
        if (error.quantity == "acceleration") {
          hint =
              " (the velocity jumps where the path turns or the bucket angle's rate changes at a "
              "node: give node_tolerance > 0 so that the corners are rounded, or slow the tool "
              "there with a lower speed at that node, as the paper's extra nodes do)";
        }
        // Say where along the path, and which node is nearest.
        const std::size_t row = std::min<std::size_t>(error.sample, plan.table.rows.size() - 1);
        const double along = plan.table.rows[row].s;
        std::size_t nearest = 0;
        for (std::size_t k = 1; k < n; ++k) {
          if (std::abs(knots[k] - along) < std::abs(knots[nearest] - along)) nearest = k;
        }
        // Placed at the nearest node, with the validator's value and limit.
        ErrorContext context = error.context();
        context.key = fmt::format("points[{}]", nearest);
        return PlanError(
            fmt::format("ptp1 breaks a limit: {} at {:.3f} m along the path, nearest node {}{}",
                        error.what(), along, nearest, hint),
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
