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

//! A total time below which no table keeps within the limits, from the grid points alone: at
//! each, the tool's speed there times each cylinder's dL/ds (on either side) within its speed
//! limit and the pump's flow, and a sharp node's jump of velocity within the acceleration limit.
//! Each limit is eased by one period at the acceleration limit, since the table samples near a
//! grid point, not at it; a jump may share its period with the changes on either side of it.
double shortest_total_time(const SpeedProfile& profile, const ToolDrivePath& drive,
                           const CylinderLimits& limits, double sample_time) {
  const Vec3 drift = limits.max_acceleration * sample_time;
  double factor = infinity;
  for (std::size_t k = 0; k < profile.grid.size(); ++k) {
    if (profile.programmed[k] <= 0.0) continue;
    DrivePoint before, after;
    const bool has_before = drive.evaluate(profile.grid[k], before, Side::Before).ok();
    const bool has_after = drive.evaluate(profile.grid[k], after, Side::After).ok();
    double speed = infinity;  // the most the tool may pass the grid point at
    for (const DrivePoint* point : {has_before ? &before : nullptr, has_after ? &after : nullptr}) {
      if (!point) continue;
      const Vec3& rates = point->cylinders.dq;
      for (int j = 0; j < 3; ++j) {
        if (rates[j] != 0.0)
          speed = std::min(speed, (limits.max_speed[j] + drift[j]) / std::abs(rates[j]));
      }
      const double flow = limits.flow(rates);
      if (limits.pump_flow_m3s > 0.0 && flow > 0.0)
        speed = std::min(speed, (limits.pump_flow_m3s + limits.flow(drift)) / flow);
    }
    if (has_before && has_after) {
      const Vec3 jump = after.cylinders.dq - before.cylinders.dq;
      for (int j = 0; j < 3; ++j) {
        if (jump[j] != 0.0) speed = std::min(speed, 3.0 * drift[j] / std::abs(jump[j]));
      }
    }
    if (profile.caps[k] > speed) factor = std::min(factor, speed / profile.programmed[k]);
  }
  return std::isfinite(factor) ? profile.duration(factor) : 0.0;
}

//! Whether the rows around each grid point of `law`'s table (the same instants of the same law
//! as sample_table's, so the same rows to the bit) break a speed, acceleration, step or pump
//! limit as validate() tests them: where the nodes make the velocity jump, a total time too
//! short is mostly refused without the rest of its table.
bool breaks_near_grid(const Kinematics& kinematics, const DrivePath& drive, const TimeLaw& law,
                      double sample_time, const CylinderLimits& limits) {
  constexpr long reach = 2;  // rows on either side of a grid point
  const auto last_row = static_cast<long>(std::ceil(law.duration() / sample_time - 1e-9));
  const double slack = 1.0 + validation_tolerance;
  std::vector<TimeLaw::Sample> states;
  for (const double reached : law.times()) {
    const long centre = std::lround(reached / sample_time);
    states.clear();
    for (long k = std::max(0L, centre - reach); k <= std::min(last_row, centre + reach); ++k)
      states.push_back(law.evaluate(k * sample_time));
    SetPointTable window;
    try {
      window = sample_table(kinematics, drive, states, sample_time);
    } catch (const Error&) {
      continue;  // off the workspace: the whole table says where it first leaves it
    }
    for (std::size_t r = 1; r < window.rows.size(); ++r) {
      const SetPoint& row = window.rows[r];
      const SetPoint& before = window.rows[r - 1];
      for (int i = 0; i < 3; ++i) {
        const double speed = std::abs(row.cylinder_rates[i]);
        const double change =
            std::abs(row.cylinder_rates[i] - before.cylinder_rates[i]) / sample_time;
        const double step = std::abs(row.cylinders[i] - before.cylinders[i]);
        if (speed > limits.max_speed[i] * slack || change > limits.max_acceleration[i] * slack ||
            step > limits.max_speed[i] * sample_time * slack + 1e-12)
          return true;
      }
      if (limits.pump_flow_m3s > 0.0 &&
          limits.flow(row.cylinder_rates) > limits.pump_flow_m3s * slack)
        return true;
    }
  }
  return false;
}

//! The motion planned in one total time: its table when it keeps within the limits.
struct Attempt {
  double total_time{0.0};
  std::optional<double> factor;  //!< the speeds' common factor; none: the corners take longer
  std::optional<SetPointTable> table;
};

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

  // A break that no total time mends (a stroke, a broken time) in the method's words: where
  // along the path, the nearest node as the key, the validator's value and limit.
  const auto describe_break = [&](const SetPointTable& table, const ValidationError& error) {
    std::string hint;
    if (error.quantity == "acceleration") {
      hint =
          " (the velocity jumps where the path turns or the bucket angle's rate changes at a "
          "node: give node_tolerance > 0 so that the corners are rounded, or slow the tool "
          "there with a lower speed at that node, as the paper's extra nodes do)";
    }
    const std::size_t row = std::min<std::size_t>(error.sample, table.rows.size() - 1);
    const double along = table.rows[row].s;
    std::size_t nearest = 0;
    for (std::size_t k = 1; k < n; ++k) {
      if (std::abs(knots[k] - along) < std::abs(knots[nearest] - along)) nearest = k;
    }
    ErrorContext context = error.context();
    context.key = fmt::format("points[{}]", nearest);
    return PlanError(
        fmt::format("ptp1 breaks a limit: {} at {:.3f} m along the path, nearest node {}{}",
                    error.what(), along, nearest, hint),
        ErrorKind::Limit, std::move(context));
  };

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

  // The motion planned in total_time: its table when it keeps within the planning limits.
  const auto attempt = [&](double total_time) {
    Attempt result;
    result.total_time = total_time;
    result.factor = profile.factor_for(total_time);
    if (!result.factor) return result;  // the corners alone take longer
    detail::require_table_rows(detail::table_rows(total_time, program.sample_time), program,
                               "total_time");
    const TimeLaw law = paced_law(profile.grid, profile.speeds(*result.factor), total_time);
    if (breaks_near_grid(kinematics, drive, law, program.sample_time, limits)) return result;
    SetPointTable table = sample_table(kinematics, drive, law, program.sample_time);
    try {
      validate(table, program.machine, limits);
    } catch (const ValidationError& error) {
      // A longer time mends a speed, acceleration or pump break, not a stroke or broken times.
      if (error.quantity == "length" || error.quantity == "time")
        throw describe_break(table, error);
      return result;
    }
    result.table = std::move(table);
    return result;
  };
  const double shortest = shortest_total_time(profile, drive, limits, program.sample_time);

  // The shortest total time (to the millisecond) whose table keeps within the limits, planned;
  // none up to the longest table a plan may have. The times below `shortest` are known to
  // break a limit and are not planned; the bisection is otherwise the one that planned every
  // time it tried, since a time's feasibility may come and go within a millisecond (the
  // example passes at 22.000 and 22.492 s, not at 22.491 s): the time it ends at depends on
  // each time it tries.
  const auto fastest = [&]() -> std::optional<Attempt> {
    const double longest = (program.max_table_rows - 1.0) * program.sample_time;
    std::optional<Attempt> latest;  // the latest feasible attempt: `high`'s, then `rounded`'s
    const auto feasible = [&](double time) {
      if (time < shortest) return false;
      Attempt tried;
      try {
        tried = attempt(time);
      } catch (const std::invalid_argument& error) {
        const auto* refused = dynamic_cast<const Error*>(&error);
        if (refused && refused->kind() == ErrorKind::Unreachable) throw;  // no time mends it
        return false;  // a sample time too coarse for so short a motion
      }
      if (!tried.table) return false;
      latest = std::move(tried);
      return true;
    };
    double low = 0.0, high = std::min(1.0, longest);
    while (!feasible(high)) {
      if (high >= longest) return std::nullopt;
      low = high;
      high = std::min(2.0 * high, longest);
    }
    while (high - low > 1e-3) {
      const double middle = 0.5 * (low + high);
      (feasible(middle) ? high : low) = middle;
    }
    if (const double rounded = std::ceil(high * 1e3) / 1e3; rounded != high) feasible(rounded);
    return latest;
  };

  double total_time = ptp1.total_time;
  std::optional<double> factor;  // the planned speeds' common factor
  try {
    std::optional<Attempt> planned;
    if (ptp1.minimum_time) {
      planned = fastest();
      if (!planned) {
        throw PlanError(
            "total_time: min: no total time up to the longest table a plan may have keeps this "
            "program within the limits (a corner at speed needs node_tolerance > 0)",
            ErrorKind::Limit, ErrorContext::at_key("total_time"));
      }
      total_time = planned->total_time;
    } else {
      // Below the closed-form bound the time is refused without planning it.
      std::optional<Attempt> tried;
      if (total_time >= shortest) tried = attempt(total_time);
      if (tried && tried->table) {
        planned = std::move(tried);
      } else if (const std::optional<Attempt> minimum = fastest(); minimum) {
        ErrorContext context = ErrorContext::of_value(total_time, minimum->total_time);
        context.key = "total_time";
        const bool sharp = !path.corners().empty();
        const std::string corners = n > 2 ? " and the corners" : "";
        const std::string rounding =
            sharp ? " (the velocity jumps at each sharp corner: node_tolerance > 0 rounds them)"
                  : "";
        // Feasibility is not monotonic in the total time (the samples fall elsewhere on the
        // path), so a refused time may lie above the minimum the search finds.
        throw PlanError(
            total_time < minimum->total_time
                ? fmt::format("total_time {:.3f} s is shorter than the limits allow for the "
                              "programmed conventional speeds{}: the minimum feasible time is "
                              "{:.3f} s{}",
                              total_time, corners, minimum->total_time, rounding)
                : fmt::format("total_time {:.3f} s breaks the limits for the programmed "
                              "conventional speeds{} where its samples fall, though the minimum "
                              "feasible time, {:.3f} s, is shorter{}",
                              total_time, corners, minimum->total_time, rounding),
            ErrorKind::Limit, std::move(context));
      }
    }
    if (planned) {
      factor = planned->factor;
      plan.table = std::move(*planned->table);
    } else {
      // No total time mends it: planned as programmed, so that the validator names the break.
      factor = profile.factor_for(total_time);
      detail::require_table_rows(detail::table_rows(total_time, program.sample_time), program,
                                 "total_time");
      plan.table =
          sample_table(kinematics, drive,
                       paced_law(profile.grid, profile.speeds(factor.value_or(1.0)), total_time),
                       program.sample_time);
    }
  } catch (const std::invalid_argument& error) {
    if (const auto* refused = dynamic_cast<const Error*>(&error);
        refused && refused->kind() == ErrorKind::Unreachable) {
      if (std::optional<PlanError> where = off_workspace(); where) throw *where;
    }
    throw PlanError(error.what(), error);
  }
  if (ptp1.minimum_time) {
    summary.warnings.push_back(
        fmt::format("total_time: min planned the motion in {:.3f} s", total_time));
  }
  if (factor) {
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
      [&](const ValidationError& error) { return describe_break(plan.table, error); }, positions);
  for (const Ptp1Node& node : ptp1.points) {
    plan.marks.node_velocities.emplace_back(node.speed * std::cos(node.heading),
                                            node.speed * std::sin(node.heading));
  }
  return plan;
}

}  // namespace exmo
