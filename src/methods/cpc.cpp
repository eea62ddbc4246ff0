#include "exmo/methods/cpc.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <string_view>

#include "exmo/core/deadline.hpp"
#include "exmo/core/timing/timed_path.hpp"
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

//! Grid points of the timing pipeline along the path.
constexpr int cpc_grid_points{1000};

//! m; how far over the cut's highest point the tip returns, so that the teeth clear the floor.
constexpr double cpc_return_clearance{0.1};
//! m; a leg of the return shorter than this is left out (the tip is already there).
constexpr double cpc_return_min_leg{1e-4};

//! close_cycle's return out of the cut, and the height it is carried back at.
struct ReturnRun {
  SetPointTable table;
  double height{0.0};
};

//! The return from the cut's end to its start that stays out of the soil: the tip straight up
//! to cpc_return_clearance over the cut's highest point, holding the bucket angle it ended
//! with; straight across to above the start, turning the bucket to the angle it started with;
//! straight down to the start. Every point of the return is at or above the cut where it is
//! over it. Each leg runs rest to rest, as fast as the limits allow. Throws PlanError
//! with the reason when the tool cannot take the return (out of reach, a stroke end).
ReturnRun return_out_of_the_cut(const Kinematics& kinematics, const CylinderLimits& limits,
                                const ToolPath& path, const SetPointTable& cut) {
  double top = path.at(0.0).position.y();
  const int points = std::max(2, static_cast<int>(std::ceil(path.length() / cpc_grid_step)));
  for (int j = 0; j <= points; ++j) {
    top = std::max(top, path.at(path.length() * j / points).position.y());
  }
  ReturnRun run;
  run.height = top + cpc_return_clearance;
  const ToolPose end = cut.rows.back().tool, start = cut.rows.front().tool;
  std::vector<Vec2> corners{{end.x, end.y}};
  std::vector<double> angles{end.phi};
  const auto add = [&](const Vec2& point, double phi) {
    if ((point - corners.back()).norm() < cpc_return_min_leg) {
      angles.back() = phi;
      return;
    }
    corners.push_back(point);
    angles.push_back(phi);
  };
  add({end.x, run.height}, end.phi);
  add({start.x, run.height}, start.phi);
  add({start.x, start.y}, start.phi);
  const std::vector<double> knots = detail::polyline_knots(corners);
  const std::string route = fmt::format(
      "close_cycle: the return out of the cut (up from ({:.3f}, {:.3f}) m to y = {:.3f} m, "
      "across to x = {:.3f} m and down to ({:.3f}, {:.3f}) m)",
      end.x, end.y, run.height, start.x, start.x, start.y);
  try {
    const ToolDrivePath drive(kinematics, ToolPath::polyline(corners), knots, angles, false);
    const TimeLaw law = time_optimal_law(drive, limits, cpc_grid_points);
    run.table = sample_table(kinematics, drive, law, cut.sample_time);
  } catch (const std::invalid_argument& error) {
    throw PlanError(fmt::format("cpc: {} cannot be taken: {}", route, error.what()));
  }
  return run;
}

//! The speed program of CPC's timing: the set speed, gathered from rest over `ramp` and lost over
//! as much; the trapezoid's speed and acceleration; or none (time_optimal). The pipeline slows
//! the stretches where the cylinders cannot follow it.
SpeedProgram cpc_speed_program(const CpcProgram& cpc, double length, double ramp) {
  switch (cpc.timing) {
    case CpcTiming::TimeOptimal:
      return SpeedProgram::none(length);
    case CpcTiming::Trapezoid:
      return SpeedProgram::constant(length, cpc.speed, cpc.acceleration);
    case CpcTiming::ConstantSpeed:
      break;
  }
  return SpeedProgram{{0.0, ramp, length - ramp, length}, {0.0, cpc.speed, cpc.speed, 0.0}, {}};
}

//! The held cutting angle as the bucket-angle offsets of a ToolDrivePath: the knots where its
//! slope changes, each blended over half a grid step on either side, so that δ(l) is smooth
//! (C¹) and the bucket's rate never jumps.
struct SmoothOffsets {
  std::vector<double> knots, offsets, blends;
};
SmoothOffsets smooth_offsets(const CuttingAnglePlan& angles, double teeth_angle) {
  SmoothOffsets out;
  const std::vector<double>& l = angles.lengths;
  const std::vector<double>& delta = angles.angles;
  const std::size_t last = l.size() - 1;
  const auto slope = [&](std::size_t j) { return (delta[j + 1] - delta[j]) / (l[j + 1] - l[j]); };
  for (std::size_t j = 0; j <= last; ++j) {
    const bool end = j == 0 || j == last;
    if (!end && std::abs(slope(j) - slope(j - 1)) <= 1e-12) continue;
    out.knots.push_back(l[j]);
    out.offsets.push_back(delta[j] - teeth_angle);
    out.blends.push_back(end ? 0.0 : 0.5 * std::min(l[j] - l[j - 1], l[j + 1] - l[j]));
  }
  return out;
}

}  // namespace

std::optional<CuttingAngleSearchExcess> cutting_angle_search_excess(const CpcProgram& cpc,
                                                                    double points) {
  const double candidates = cutting_angle_candidate_count(cpc);
  const double width = cpc.max_cutting_angle - cpc.min_cutting_angle;
  if (!(width <= 2.0 * std::numbers::pi)) {
    return CuttingAngleSearchExcess{
        "cutting_angle_range",
        fmt::format(
            "[{:.6g}, {:.6g}] rad is wider than a full turn (2π rad), which eq. (7) never needs",
            cpc.min_cutting_angle, cpc.max_cutting_angle),
        width, 2.0 * std::numbers::pi};
  }
  if (!(candidates <= max_cutting_angle_candidates)) {
    return CuttingAngleSearchExcess{
        "cutting_angle_step",
        fmt::format("{:.6g} rad: eq. (7) would try {:.0f} cutting angles at each point of the path "
                    "across [{:.6g}, {:.6g}] rad, more than {:.0f}; take a larger step",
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
  // The direction the cutting angle is held to: the tangent's, smoothed through rounded corners.
  const auto direction = [&](double length) {
    const double heading = path.held_heading(length)[0];
    return Vec2(std::cos(heading), std::sin(heading));
  };
  const auto holds = [&](double length, double delta) {
    const ToolPath::Point point = path.at(length);
    Vec3 joints;
    return kinematics
        .joints_from_tool({point.position.x(), point.position.y(),
                           bucket_angle(direction(length), delta, machine)},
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
        holdable_cutting_angle(cpc, kinematics, at.position, direction(length));
    if (!found) {
      const ToolPath::Point point = path.at(length);
      throw PlanError(
          fmt::format("cpc: at {:.3f} m along the path, ({:.3f}, {:.3f}) m, no cutting angle in "
                      "[{:.6g}, {:.6g}] rad "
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

namespace {

//! m; constant speed: rest, a ramp at constant acceleration over cpc_ramp_length (twice the time
//! at speed), the speed held, a ramp back: (length + 2·ramp) / speed in all. The trapezoid's
//! ramps are speed² / 2·acceleration long (a triangle when they would meet).
double ramp_length(const CpcProgram& cpc) {
  const double length = cpc.path->length();
  return cpc.timing == CpcTiming::Trapezoid
             ? std::min(cpc.speed * cpc.speed / (2.0 * cpc.acceleration), 0.5 * length)
             : std::min(cpc_ramp_length, 0.25 * length);
}

//! What makes a cut's table long, named when it is too long.
std::string_view rows_key(CpcTiming timing) {
  switch (timing) {
    case CpcTiming::TimeOptimal:
      return "timing";
    case CpcTiming::Trapezoid:
      return "timing.speed";
    case CpcTiming::ConstantSpeed:
      break;
  }
  return "speed";
}

//! A cut at a set speed is refused before its cutting angle is planned when its programmed time
//! alone makes the table too long.
void require_programmed_rows(const Program& program, double ramp) {
  const CpcProgram& cpc = program.cpc();
  const double length = cpc.path->length();
  const double duration = 2.0 * ramp < length ? (length + 2.0 * ramp) / cpc.speed
                                              : 2.0 * std::sqrt(length / cpc.acceleration);
  detail::require_table_rows(detail::table_rows(duration, program.sample_time), program,
                             rows_key(cpc.timing));
}

ToolDrivePath cpc_drive(const CpcProgram& cpc, const Kinematics& kinematics,
                        const CuttingAnglePlan& angles) {
  const SmoothOffsets offsets = smooth_offsets(angles, kinematics.machine().teeth_angle);
  return ToolDrivePath(kinematics, *cpc.path, offsets.knots, offsets.offsets, true, offsets.blends);
}

//! rad; how far the held direction departs from the tip's own, on a 0.5 mm grid of the path:
//! only in a rounded corner that turns.
double held_heading_departure(const ToolPath& path) {
  double departure = 0.0;
  if (path.blend_ends().empty()) return departure;
  const int samples = std::max(200, static_cast<int>(std::ceil(path.length() / 5e-4)));
  for (int j = 0; j <= samples; ++j) {
    const double length = path.length() * j / samples;
    const Vec2 tangent = path.at(length).tangent;
    departure = std::max(departure,
                         std::abs(std::remainder(path.held_heading(length)[0] - heading_of(tangent),
                                                 2.0 * std::numbers::pi)));
  }
  return departure;
}

void describe_cut(const CpcProgram& cpc, const CuttingAnglePlan& angles, double departure,
                  PlanSummary& summary) {
  const ToolPath& path = *cpc.path;
  summary.path =
      cpc.timing == CpcTiming::TimeOptimal
          ? fmt::format("work-space path of {:.3f} m, time-optimal, cutting angle {:.3f} rad",
                        path.length(), cpc.cutting_angle)
          : fmt::format("work-space path of {:.3f} m at {:.3f} m/s, cutting angle {:.3f} rad",
                        path.length(), cpc.speed, cpc.cutting_angle);
  summary.nodal_points = 0;
  if (departure > 1e-9) {
    summary.warnings.push_back(fmt::format(
        "cpc: the polyline's corners are rounded within node_tolerance; through each the bucket "
        "turns from one direction to the next by a smoothstep, so that its rate stays "
        "continuous, and the cutting angle departs from the held one by up to {:.3f} rad there",
        departure));
  }
  for (const CuttingAngleChange& change : angles.changes) {
    summary.warnings.push_back(fmt::format(
        "cutting angle changed by eq. (7) from {:.3f} to {:.3f} rad (n = {}) between {:.3f} and "
        "{:.3f} m along the path",
        cpc.cutting_angle, change.held_angle, change.steps, change.from_length, change.to_length));
  }
}

std::string along_the_path(double along) { return fmt::format("{:.3f} m along the path", along); }

//! The cut's table: its speed program timed by the pipeline, slowed where the limits bind.
SetPointTable cut_table(const Program& program, const Kinematics& kinematics,
                        const CylinderLimits& limits, const ToolDrivePath& drive, double ramp,
                        Plan& plan) {
  const CpcProgram& cpc = program.cpc();
  const TimedPath timed(drive, limits, cpc_speed_program(cpc, drive.length(), ramp),
                        cpc_grid_points);
  const TimeLaw law = timed.law();
  detail::note_slowed(timed.slowed(law, 1.0), plan, along_the_path);
  return detail::sample_law(kinematics, drive, law, program, rows_key(cpc.timing));
}

//! close_cycle: the return out of the cut appended to the cut's table.
void append_return(const Program& program, const Kinematics& kinematics,
                   const CylinderLimits& limits, Plan& plan) {
  const ToolPath& path = *program.cpc().path;
  const ReturnRun back = return_out_of_the_cut(kinematics, limits, path, plan.table);
  detail::require_table_rows(static_cast<double>(plan.table.rows.size() + back.table.rows.size()),
                             program, "close_cycle");
  const double start = plan.table.duration();
  for (std::size_t k = 1; k < back.table.rows.size(); ++k) {
    SetPoint row = back.table.rows[k];
    row.t = start + k * program.sample_time;
    row.s += path.length();
    plan.table.rows.push_back(row);
  }
  plan.summary.notes.push_back(fmt::format(
      "the cycle is closed in {:.2f} s out of the cut: the tip lifted straight up to y = "
      "{:.3f} m ({:.2f} m over the cut's highest point), across to above the start and down "
      "to it, each rest to rest as fast as the limits allow",
      back.table.duration(), back.height, cpc_return_clearance));
}

PlanError limit_break(const ValidationError& error, bool rounded) {
  return PlanError(
      fmt::format("cpc breaks a limit: {}{}", error.what(),
                  rounded ? " (the bucket turns with the path through each rounded corner: a "
                            "larger node_tolerance turns it over a longer stretch)"
                          : ""),
      error);
}

//! The tool path's deviation, of the cut alone: the return leaves the path on purpose.
void note_cut_deviation(const SetPointTable& cut, const ToolPath& path, PlanSummary& summary) {
  PlanSummary of_cut;
  detail::summarize_table(cut, {path.at(0.0).position, path.at(path.length()).position}, of_cut);
  summary.tool_deviation_from_chord = of_cut.tool_deviation_from_chord;
  summary.tool_deviation_from_nodes = of_cut.tool_deviation_from_nodes;
}

//! When the cut reaches `length`: its rows run along the path (s is the length along it) from
//! rest to rest.
double time_at(const SetPointTable& cut, double length) {
  for (const SetPoint& row : cut.rows) {
    if (row.s >= length) return row.t;
  }
  return cut.duration();
}

//! The report's planned path, eq. (7)'s changes and the close_cycle supplement.
void mark_cut(const CpcProgram& cpc, const CuttingAnglePlan& angles, const SetPointTable& cut,
              Plan& plan) {
  const ToolPath& path = *cpc.path;
  constexpr int path_points = 200;
  for (int k = 0; k <= path_points; ++k) {
    plan.marks.planned_path.push_back(path.at(path.length() * k / path_points).position);
  }
  for (const CuttingAngleChange& change : angles.changes) {
    plan.marks.stretches.push_back(
        {time_at(cut, change.from_length), time_at(cut, change.to_length),
         fmt::format("eq. (7): δ {:.3f} → {:.3f} rad", cpc.cutting_angle, change.held_angle)});
  }
  if (plan.table.duration() > cut.duration()) {
    plan.marks.stretches.push_back(
        {cut.duration(), plan.table.duration(), "close_cycle supplement, a cosine run back"});
  }
}

}  // namespace

Plan plan_cpc(const Program& program) {
  const CpcProgram& cpc = program.cpc();
  const Kinematics kinematics(program.machine);
  const CylinderLimits limits = planning_limits_of(program);
  const double ramp = ramp_length(cpc);
  if (cpc.timing != CpcTiming::TimeOptimal) require_programmed_rows(program, ramp);
  const CuttingAnglePlan angles = plan_cutting_angle(cpc, kinematics);
  const ToolDrivePath drive = cpc_drive(cpc, kinematics, angles);
  Plan plan = detail::begin_plan(program, limits, std::string(name(cpc.timing)));
  const double departure = held_heading_departure(*cpc.path);
  describe_cut(cpc, angles, departure, plan.summary);
  const SetPointTable cut = detail::as_plan_error(
      [&] { return cut_table(program, kinematics, limits, drive, ramp, plan); });
  plan.table = cut;
  if (cpc.close_cycle) {
    detail::as_plan_error([&] { append_return(program, kinematics, limits, plan); });
  }
  const bool rounded = departure > 1e-9;
  detail::finish_plan(plan, limits_of(program), [rounded](const ValidationError& error) {
    return limit_break(error, rounded);
  });
  note_cut_deviation(cut, *cpc.path, plan.summary);
  mark_cut(cpc, angles, cut, plan);
  return plan;
}

}  // namespace exmo
