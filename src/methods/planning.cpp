#include "methods/planning.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace exmo::detail {
namespace {

double distance_to_segment(const Vec2& point, const Vec2& start, const Vec2& end) {
  const Vec2 chord = end - start;
  const double squared = chord.squaredNorm();
  const double along =
      squared > 0.0 ? std::clamp((point - start).dot(chord) / squared, 0.0, 1.0) : 0.0;
  return (point - (start + along * chord)).norm();
}

}  // namespace

double limit_ratio(const TimeLaw& law, const DrivePath& path, const CylinderLimits& limits) {
  constexpr int samples = 2000;
  double ratio = 0.0;
  for (int k = 0; k <= samples; ++k) {
    const TimeLaw::Sample state = law.evaluate(law.duration() * k / samples);
    DrivePoint point;
    if (!path.evaluate(state.s, point).ok()) continue;
    const Vec3 rates = point.cylinders.dq * state.sdot;
    const Vec3 accelerations =
        point.cylinders.dq * state.sddot + point.cylinders.ddq * state.sdot * state.sdot;
    for (int i = 0; i < 3; ++i) {
      ratio = std::max(ratio, std::abs(rates[i]) / limits.max_speed[i]);
      ratio = std::max(ratio, std::sqrt(std::abs(accelerations[i]) / limits.max_acceleration[i]));
    }
    if (limits.pump_flow_m3s > 0.0) {
      ratio = std::max(ratio, limits.flow(rates) / limits.pump_flow_m3s);
    }
  }
  return ratio;
}

void require_feasible_total_time(const TimeLaw& law, const DrivePath& path,
                                 const CylinderLimits& limits, double total_time,
                                 std::string_view key, std::string_view what) {
  const double ratio = limit_ratio(law, path, limits);
  if (ratio > 1.0 + validation_tolerance) {
    // Rounded up to the next millisecond, so that the time named is itself feasible.
    const double minimum = std::ceil(total_time * ratio * 1e3) / 1e3;
    ErrorContext context = ErrorContext::of_value(total_time, minimum);
    context.key = std::string(key);
    throw PlanError(
        fmt::format("{} {:.3f} s is shorter than the limits allow for {}: the minimum feasible "
                    "time is {:.3f} s",
                    key, total_time, what, minimum),
        ErrorKind::Limit, std::move(context));
  }
}

void summarize_table(const SetPointTable& table, const std::vector<Vec2>& node_tips,
                     PlanSummary& summary) {
  summary.duration = table.duration();
  summary.samples = static_cast<int>(table.rows.size());
  summary.peak_speeds.setZero();
  summary.peak_accelerations.setZero();
  summary.peak_pump_flow = 0.0;
  summary.tool_deviation_from_chord.reset();
  summary.tool_deviation_from_nodes.reset();
  // A chord from a point back to itself measures nothing, nor do no nodes at all.
  double from_chord = 0.0, from_nodes = 0.0;
  const bool nodes = node_tips.size() >= 2;
  const bool closed =
      nodes && (node_tips.back() - node_tips.front()).norm() <= closed_path_tolerance;
  Vec3 previous = Vec3::Zero();
  for (const SetPoint& row : table.rows) {
    summary.peak_speeds = summary.peak_speeds.cwiseMax(row.cylinder_rates.cwiseAbs());
    summary.peak_accelerations = summary.peak_accelerations.cwiseMax(
        (row.cylinder_rates - previous).cwiseAbs() / table.sample_time);
    previous = row.cylinder_rates;
    summary.peak_pump_flow = std::max(summary.peak_pump_flow, row.pump_flow);
    if (nodes) {
      const Vec2 tip(row.tool.x, row.tool.y);
      from_chord =
          std::max(from_chord, distance_to_segment(tip, node_tips.front(), node_tips.back()));
      double nearest = std::numeric_limits<double>::infinity();
      for (std::size_t k = 0; k + 1 < node_tips.size(); ++k) {
        nearest = std::min(nearest, distance_to_segment(tip, node_tips[k], node_tips[k + 1]));
      }
      from_nodes = std::max(from_nodes, nearest);
    }
  }
  if (nodes) summary.tool_deviation_from_nodes = from_nodes;
  if (nodes && !closed) summary.tool_deviation_from_chord = from_chord;
}

TimedPath::Fitted fit_total_time(const TimedPath& timed, double total_time, std::string_view key,
                                 std::string_view what, std::string_view hint) {
  if (std::optional<TimedPath::Fitted> fitted = timed.fit(total_time)) return std::move(*fitted);
  const double minimum = std::ceil(timed.fastest().duration() * 1e3) / 1e3;
  ErrorContext context = ErrorContext::of_value(total_time, minimum);
  context.key = std::string(key);
  throw PlanError(fmt::format("{} {:.3f} s is shorter than the limits allow {}: the minimum "
                              "feasible time is {:.3f} s{}",
                              key, total_time, what, minimum, hint),
                  ErrorKind::Limit, std::move(context));
}

std::size_t nearest_knot(const std::vector<double>& knots, double s) {
  std::size_t nearest = 0;
  for (std::size_t k = 1; k < knots.size(); ++k) {
    if (std::abs(knots[k] - s) < std::abs(knots[nearest] - s)) nearest = k;
  }
  return nearest;
}

std::vector<double> polyline_knots(const std::vector<Vec2>& points) {
  std::vector<double> knots{0.0};
  for (std::size_t k = 1; k < points.size(); ++k) {
    knots.push_back(knots.back() + (points[k] - points[k - 1]).norm());
  }
  return knots;
}

void note_slowed(const std::vector<SlowedStretch>& stretches, Plan& plan,
                 const std::function<std::string(double)>& where) {
  for (const SlowedStretch& stretch : stretches) {
    SlowedSummary slowed{stretch.from_time, stretch.to_time, where(stretch.worst_s), stretch.limit,
                         stretch.added_time};
    plan.summary.warnings.push_back(fmt::format(
        "slowed from {:.3f} to {:.3f} s around {} by the {} limit: {:.3f} s longer than "
        "programmed",
        slowed.from, slowed.to, slowed.at, slowed.limit, slowed.added));
    plan.marks.stretches.push_back(
        {slowed.from, slowed.to, fmt::format("slowed at {}: {}", slowed.at, slowed.limit)});
    plan.summary.slowed.push_back(std::move(slowed));
  }
}

void note_slowed(const std::vector<SlowedStretch>& stretches, Plan& plan,
                 const std::vector<double>& node_knots) {
  note_slowed(stretches, plan,
              [&](double s) { return fmt::format("node {}", nearest_knot(node_knots, s)); });
}

SetPointTable sample_law(const Kinematics& kinematics, const DrivePath& path, const TimeLaw& law,
                         const Program& program, std::string_view key) {
  require_table_rows(table_rows(law.duration(), program.sample_time), program, key);
  return sample_table(kinematics, path, law, program.sample_time);
}

void throw_plan_error(const std::invalid_argument& error, std::string_view prefix,
                      const Locate& locate) {
  if (locate) {
    if (std::optional<PlanError> located = locate(error)) throw *located;
  }
  throw PlanError(fmt::format("{}{}", prefix, error.what()), error);
}

double table_rows(double duration, double sample_time) {
  return std::ceil(duration / sample_time) + 1.0;
}

void require_table_rows(double rows, const Program& program, std::string_view key) {
  const double sample_time = program.sample_time, max_table_rows = program.max_table_rows;
  if (rows <= max_table_rows) return;  // also refuses NaN
  constexpr double default_sample_time{0.01};
  const bool sample_time_at_fault = rows * sample_time / default_sample_time <= max_table_rows;
  ErrorContext context = ErrorContext::of_value(rows, max_table_rows);
  context.key = sample_time_at_fault ? "sample_time" : std::string(key);
  const std::string message = fmt::format(
      "{}: the table would have {:.0f} rows ({:.1f} s at sample_time {} s), more than "
      "the {:.0f} a plan may have ({:.0f} s at this sample time); {}",
      context.key, rows, (rows - 1.0) * sample_time, sample_time, max_table_rows,
      (max_table_rows - 1.0) * sample_time,
      sample_time_at_fault ? "lengthen sample_time"
                           : "shorten the motion or split it into several programs");
  throw PlanError(message, ErrorKind::Limit, std::move(context));
}

Plan begin_plan(const Program& program, const CylinderLimits& planning_limits, std::string timing) {
  Plan plan;
  plan.machine = program.machine;
  PlanSummary& summary = plan.summary;
  summary.method = std::string(program.method_name());
  summary.machine = program.machine.name;
  summary.timing = std::move(timing);
  summary.sample_time = program.sample_time;
  summary.limits = limits_of(program);
  summary.planning_limits = planning_limits;
  return plan;
}

void finish_plan(Plan& plan, const CylinderLimits& limits, const BreakDescription& describe,
                 const std::vector<Vec2>& node_tips) {
  try {
    validate(plan.table, plan.machine, limits);
  } catch (const ValidationError& error) {
    throw describe(error);
  }
  summarize_table(plan.table, node_tips, plan.summary);
  plan.marks.node_tips = node_tips;
}

}  // namespace exmo::detail
