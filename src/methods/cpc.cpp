#include "exmo/methods/cpc.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "exmo/core/deadline.hpp"
#include "methods/planning.hpp"

namespace exmo {
namespace {

//! m; the grid along the path on which the cutting angle is planned.
constexpr double cpc_grid_step{0.002};
//! rad/m; how fast the held cutting angle may change along the path, so that one step Δδ of
//! eq. (7) is spread over Δδ / this metres rather than jumping.
constexpr double cpc_max_angle_rate{2.0};
//! m; the changes of the cutting angle are smoothed over this length, so that the bucket's
//! rate of turn has no jumps.
constexpr double cpc_smoothing_length{0.1};
//! m; the tool gathers speed from rest over at most this length, and stops over as much.
constexpr double cpc_ramp_length{0.05};

double heading_of(const Vec2& tangent) { return std::atan2(tangent.y(), tangent.x()); }

//! The bucket angle that holds cutting angle δ at a point moving along `tangent`.
double bucket_angle(const Vec2& tangent, double cutting_angle, const Machine& machine) {
  return heading_of(tangent) + cutting_angle - machine.teeth_angle;
}

//! How many candidates eq. (7) has at most: δ₀ and the steps down to the range's low end and up
//! to its high end.
double cutting_angle_candidate_count(const CpcProgram& cpc) {
  const double increment = cpc.cutting_angle_step;
  return 1.0 + std::ceil((cpc.cutting_angle - cpc.min_cutting_angle) / increment) +
         std::ceil((cpc.max_cutting_angle - cpc.cutting_angle) / increment);
}

[[noreturn]] void refuse(const CuttingAngleSearchExcess& excess) {
  ErrorContext context = ErrorContext::of_value(excess.value, excess.limit);
  context.key = excess.key;
  throw PlanError(fmt::format("{} {}", excess.key, excess.reason), ErrorKind::Limit,
                  std::move(context));
}

void require_bounded_search(const CpcProgram& cpc, double points) {
  if (const auto excess = cutting_angle_search_excess(cpc, points)) refuse(*excess);
}

//! Eq. (7)'s candidates in the order they are tried: δ = δ₀ − n·Δδ for n = 0, +1, −1, +2, −2,
//! …, each clamped into the allowed range, so that its limit itself is used rather than
//! overshot.
std::vector<double> cutting_angle_candidates(const CpcProgram& cpc) {
  require_bounded_search(cpc, 1.0);
  const double delta0 = cpc.cutting_angle, increment = cpc.cutting_angle_step;
  std::vector<double> candidates{delta0};
  const auto add = [&](double delta) {
    if (std::find(candidates.begin(), candidates.end(), delta) == candidates.end()) {
      candidates.push_back(delta);
    }
  };
  for (int n = 1;; ++n) {
    const double below = std::max(delta0 - n * increment, cpc.min_cutting_angle);
    const double above = std::min(delta0 + n * increment, cpc.max_cutting_angle);
    add(below);
    add(above);
    if (below == cpc.min_cutting_angle && above == cpc.max_cutting_angle) break;
  }
  return candidates;
}

}  // namespace

std::optional<CuttingAngleSearchExcess> cutting_angle_search_excess(const CpcProgram& cpc,
                                                                    double points) {
  const double candidates = cutting_angle_candidate_count(cpc);
  const double width = cpc.max_cutting_angle - cpc.min_cutting_angle;
  if (!(width <= 2.0 * std::numbers::pi)) {
    return CuttingAngleSearchExcess{
        "cutting_angle_range",
        fmt::format("[{}, {}] rad is wider than a full turn (2π rad), which eq. (7) never needs",
                    cpc.min_cutting_angle, cpc.max_cutting_angle),
        width, 2.0 * std::numbers::pi};
  }
  if (!(candidates <= max_cutting_angle_candidates)) {
    return CuttingAngleSearchExcess{
        "cutting_angle_step",
        fmt::format("{} rad: eq. (7) would try {:.0f} cutting angles at each point of the path "
                    "across [{}, {}] rad, more than {:.0f}; take a larger step",
                    cpc.cutting_angle_step, candidates, cpc.min_cutting_angle,
                    cpc.max_cutting_angle, max_cutting_angle_candidates),
        candidates, max_cutting_angle_candidates};
  }
  if (!(points <= max_cutting_angle_points)) {
    return CuttingAngleSearchExcess{
        "path",
        fmt::format("of {:.0f} m: its cutting angle would be planned at {:.0f} points, more than "
                    "{:.0f} ({:.0f} m); split it into several programs",
                    (points - 1.0) * cpc_grid_step, points, max_cutting_angle_points,
                    (max_cutting_angle_points - 1.0) * cpc_grid_step),
        points, max_cutting_angle_points};
  }
  if (!(points * candidates <= max_cutting_angle_solves)) {
    return CuttingAngleSearchExcess{
        "cutting_angle_step",
        fmt::format("{} rad: eq. (7) could try {:.0f} cutting angles at each of {:.0f} points of "
                    "the path, {:.3g} solves, more than {:.3g}; take a larger step or a narrower "
                    "cutting_angle_range",
                    cpc.cutting_angle_step, candidates, points, points * candidates,
                    max_cutting_angle_solves),
        points * candidates, max_cutting_angle_solves};
  }
  return std::nullopt;
}

std::optional<double> holdable_cutting_angle(const CpcProgram& cpc, const Kinematics& kinematics,
                                             const Vec2& position, const Vec2& tangent) {
  Vec3 joints;
  for (const double delta : cutting_angle_candidates(cpc)) {
    const ToolPose pose{position.x(), position.y(),
                        bucket_angle(tangent, delta, kinematics.machine())};
    if (kinematics.joints_from_tool(pose, joints).ok()) return delta;
  }
  return std::nullopt;
}

CuttingAnglePlan plan_cutting_angle(const CpcProgram& cpc, const Kinematics& kinematics) {
  const ToolPath& path = *cpc.path;
  const Machine& machine = kinematics.machine();
  const double grid_intervals = std::max(2.0, std::ceil(path.length() / cpc_grid_step));
  require_bounded_search(cpc, grid_intervals + 1.0);
  const int intervals = static_cast<int>(grid_intervals);
  const double step = path.length() / intervals;
  const double delta0 = cpc.cutting_angle, increment = cpc.cutting_angle_step;
  const auto holds = [&](double length, double delta) {
    const ToolPath::Point point = path.at(length);
    Vec3 joints;
    return kinematics
        .joints_from_tool(
            {point.position.x(), point.position.y(), bucket_angle(point.tangent, delta, machine)},
            joints)
        .ok();
  };
  CuttingAnglePlan plan;
  std::vector<double> up(intervals + 1, 0.0), down(intervals + 1, 0.0);
  for (int j = 0; j <= intervals; ++j) {
    check_deadline();
    const double length = j * step;
    plan.lengths.push_back(length);
    const ToolPath::Point at = path.at(length);
    const std::optional<double> found =
        holdable_cutting_angle(cpc, kinematics, at.position, at.tangent);
    if (!found) {
      const ToolPath::Point point = path.at(length);
      throw PlanError(fmt::format(
          "cpc: at {:.3f} m along the path, ({:.3f}, {:.3f}) m, no cutting angle in [{}, {}] rad "
          "can be held: the bucket cannot take any of them there",
          length, point.position.x(), point.position.y(), cpc.min_cutting_angle,
          cpc.max_cutting_angle));
    }
    const double deviation = delta0 - *found;  // n·Δδ, signed
    up[j] = std::max(0.0, deviation);
    down[j] = std::max(0.0, -deviation);
  }
  // The least deviation that meets every point's and changes at most cpc_max_angle_rate: the
  // upper envelope of cones around the required points, by one pass each way. Then smoothed,
  // so that the bucket's rate does not jump where a ramp starts or ends: the largest value
  // within half a window, averaged over the window, which stays at or above the envelope.
  const double slack = cpc_max_angle_rate * step;
  const int half_window =
      std::max(1, static_cast<int>(std::lround(0.5 * cpc_smoothing_length / step)));
  for (std::vector<double>* side : {&up, &down}) {
    std::vector<double>& d = *side;
    for (int j = 1; j <= intervals; ++j) d[j] = std::max(d[j], d[j - 1] - slack);
    for (int j = intervals - 1; j >= 0; --j) d[j] = std::max(d[j], d[j + 1] - slack);
    std::vector<double> widest(d.size());
    for (int j = 0; j <= intervals; ++j) {
      const auto first = d.begin() + std::max(0, j - half_window);
      const auto last = d.begin() + std::min(intervals, j + half_window) + 1;
      widest[j] = *std::max_element(first, last);
    }
    for (int j = 0; j <= intervals; ++j) {
      double sum = 0.0;
      for (int i = j - half_window; i <= j + half_window; ++i) {
        sum += widest[std::clamp(i, 0, intervals)];
      }
      d[j] = sum / (2 * half_window + 1);
    }
  }
  for (int j = 0; j <= intervals; ++j) {
    const double delta = delta0 - up[j] + down[j];
    if (!holds(plan.lengths[j], delta)) {
      const ToolPath::Point point = path.at(plan.lengths[j]);
      throw PlanError(fmt::format(
          "cpc: at {:.3f} m along the path, ({:.3f}, {:.3f}) m, the cutting angle would have to "
          "change faster than {} rad/m to stay in the workspace",
          plan.lengths[j], point.position.x(), point.position.y(), cpc_max_angle_rate));
    }
    plan.angles.push_back(delta);
  }
  // Report the stretches where δ left δ₀.
  for (int j = 0; j <= intervals; ++j) {
    const bool changed = std::abs(plan.angles[j] - delta0) > 1e-12;
    if (!changed) continue;
    if (plan.changes.empty() || plan.changes.back().to_length < plan.lengths[j] - 1.5 * step) {
      plan.changes.push_back({plan.lengths[j], plan.lengths[j], delta0, 0});
    }
    CuttingAngleChange& change = plan.changes.back();
    change.to_length = plan.lengths[j];
    if (std::abs(plan.angles[j] - delta0) > std::abs(change.held_angle - delta0)) {
      change.held_angle = plan.angles[j];
      change.steps = static_cast<int>(std::lround((delta0 - plan.angles[j]) / increment));
    }
  }
  return plan;
}

Plan plan_cpc(const Program& program) {
  const CpcProgram& cpc = program.cpc();
  const Kinematics kinematics(program.machine);
  const CylinderLimits limits = planning_limits_of(program);
  const ToolPath& path = *cpc.path;
  // Rest, a ramp at constant acceleration over cpc_ramp_length (twice the time at speed),
  // the speed held, a ramp back: (length + 2·ramp) / speed in all.
  const double ramp = std::min(cpc_ramp_length, 0.25 * path.length());
  detail::require_table_rows(
      detail::table_rows((path.length() + 2.0 * ramp) / cpc.speed, program.sample_time), program,
      "speed");
  const CuttingAnglePlan angles = plan_cutting_angle(cpc, kinematics);
  std::vector<double> offsets;
  for (const double delta : angles.angles) offsets.push_back(delta - program.machine.teeth_angle);
  const ToolDrivePath drive(kinematics, path, angles.lengths, offsets, true);

  Plan plan = detail::begin_plan(program, limits, "constant speed");
  PlanSummary& summary = plan.summary;
  summary.path = fmt::format("work-space path of {:.3f} m at {:.3f} m/s, cutting angle {:.3f} rad",
                             path.length(), cpc.speed, cpc.cutting_angle);
  summary.nodal_points = 0;
  for (const CuttingAngleChange& change : angles.changes) {
    summary.warnings.push_back(fmt::format(
        "cutting angle changed by eq. (7) from {:.3f} to {:.3f} rad (n = {}) between {:.3f} and "
        "{:.3f} m along the path",
        cpc.cutting_angle, change.held_angle, change.steps, change.from_length, change.to_length));
  }

  SetPointTable cut;  // the table without the closing run, for the path's deviation
  const double v2 = cpc.speed * cpc.speed;
  try {
    const TimeLaw law =
        TimeLaw::from_grid({0.0, ramp, path.length() - ramp, path.length()}, {0.0, v2, v2, 0.0});
    const double ratio = detail::limit_ratio(law, drive, limits);
    if (ratio > 1.0 + validation_tolerance) {
      const double highest = std::floor(cpc.speed / ratio * 1e4) / 1e4;
      ErrorContext context = ErrorContext::of_value(cpc.speed, highest);
      context.key = "speed";
      throw PlanError(
          fmt::format(
              "speed {:.4f} m/s is more than the cylinders allow along this path: at most {:.4f} "
              "m/s",
              cpc.speed, highest),
          ErrorKind::Limit, std::move(context));
    }
    plan.table = sample_table(kinematics, drive, law, program.sample_time);
    cut = plan.table;
    if (cpc.close_cycle) {
      // Each cylinder back along a cosine, L(t) = L_f + (L_0 − L_f)·(1 − cos(πt/T))/2, all in
      // the same T: the shortest T in which no speed, acceleration or pump limit is broken.
      const Vec3 from = plan.table.rows.back().cylinders, to = plan.table.rows.front().cylinders;
      const Vec3 rise = (to - from).cwiseAbs();
      double period = program.sample_time;
      const double flow_per_rate = limits.flow(to - from);  // m³ per m of amplitude rate
      for (int i = 0; i < 3; ++i) {
        period = std::max(period, std::numbers::pi * rise[i] / (2.0 * limits.max_speed[i]));
        period = std::max(
            period, std::numbers::pi * std::sqrt(rise[i] / (2.0 * limits.max_acceleration[i])));
      }
      if (limits.pump_flow_m3s > 0.0) {
        period = std::max(period, std::numbers::pi * flow_per_rate / (2.0 * limits.pump_flow_m3s));
      }
      period = std::ceil(period / program.sample_time * (1.0 + 1e-9)) * program.sample_time;
      const ConfigurationDrivePath back(kinematics, ConfigurationPath::linear({from, to}),
                                        Space::Cylinders);
      const double samples = std::round(period / program.sample_time);
      detail::require_table_rows(static_cast<double>(plan.table.rows.size()) + samples, program,
                                 "close_cycle");
      std::vector<TimeLaw::Sample> states;
      for (int k = 0; k <= samples; ++k) {
        const double phase = std::numbers::pi * k / samples;
        const double rate = std::numbers::pi / period;
        states.push_back({0.5 * (1.0 - std::cos(phase)), 0.5 * rate * std::sin(phase),
                          0.5 * rate * rate * std::cos(phase)});
      }
      const SetPointTable closing = sample_table(kinematics, back, states, program.sample_time);
      const double start = plan.table.duration();
      for (std::size_t k = 1; k < closing.rows.size(); ++k) {
        SetPoint row = closing.rows[k];
        row.t = start + k * program.sample_time;
        row.s += path.length();
        plan.table.rows.push_back(row);
      }
      summary.warnings.push_back(fmt::format(
          "the cycle is closed by a cosine run of every cylinder back to its initial length in "
          "{:.2f} s",
          period));
    }
  } catch (const std::invalid_argument& error) {
    throw PlanError(error.what(), error);
  }
  detail::finish_plan(plan, limits_of(program), [](const ValidationError& error) {
    return PlanError(fmt::format("cpc breaks a limit: {}", error.what()), error);
  });
  PlanSummary of_cut;
  detail::summarize_table(cut, {path.at(0.0).position, path.at(path.length()).position}, of_cut);
  summary.tool_deviation_from_chord = of_cut.tool_deviation_from_chord;
  summary.tool_deviation_from_nodes = of_cut.tool_deviation_from_nodes;

  constexpr int path_points = 200;
  for (int k = 0; k <= path_points; ++k) {
    plan.marks.planned_path.push_back(path.at(path.length() * k / path_points).position);
  }
  // The cut's rows run along the path (s is the length along it) from rest to rest.
  const auto time_at = [&cut](double length) {
    const auto row = std::find_if(cut.rows.begin(), cut.rows.end(),
                                  [length](const SetPoint& r) { return r.s >= length; });
    return row == cut.rows.end() ? cut.duration() : row->t;
  };
  for (const CuttingAngleChange& change : angles.changes) {
    plan.marks.stretches.push_back(
        {time_at(change.from_length), time_at(change.to_length),
         fmt::format("eq. (7): δ {:.3f} → {:.3f} rad", cpc.cutting_angle, change.held_angle)});
  }
  if (plan.table.duration() > cut.duration()) {
    plan.marks.stretches.push_back(
        {cut.duration(), plan.table.duration(), "close_cycle supplement, a cosine run back"});
  }
  return plan;
}

}  // namespace exmo
