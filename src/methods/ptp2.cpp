#include "exmo/methods/ptp2.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "exmo/core/timing/online_stepper.hpp"
#include "exmo/core/timing/timed_path.hpp"
#include "methods/planning.hpp"

namespace exmo {
namespace {

std::string validation_hint(const Ptp2Program& program, const ValidationError& error) {
  if (error.quantity != "acceleration") return "";
  if (program.timing.mode == TimingMode::Proportional) {
    return " (proportional timing moves at one pace from start to end, so the path itself must "
           "start and end at rest and be smooth: use interpolation: cubic without derivatives, "
           "or another timing mode)";
  }
  return "";
}

PlanError limit_break(const Ptp2Program& ptp2, const ValidationError& error) {
  return PlanError(fmt::format("the {} timing breaks a limit: {}{}", name(ptp2.timing.mode),
                               error.what(), validation_hint(ptp2, error)),
                   error);
}

//! The nodes in cylinder lengths (a joint-space program's converted).
std::vector<Vec3> cylinder_nodes(const std::vector<Vec3>& nodes, Space space,
                                 const Kinematics& kinematics) {
  if (space == Space::Cylinders) return nodes;
  std::vector<Vec3> lengths;
  for (const Vec3& node : nodes) {
    Vec3 cylinders = node;
    if (const KinematicsResult result = kinematics.cylinders_from_joints(node, cylinders);
        !result.ok()) {
      throw PlanError(fmt::format("nodal point {}: {}", lengths.size(), describe(result)),
                      ErrorKind::Unreachable);
    }
    lengths.push_back(cylinders);
  }
  return lengths;
}

//! The trapezoid as a speed program: on each segment the cruise and the ramp its chord in
//! cylinder lengths allows (straight_caps), or, with total_time, the ramp that takes
//! `ramp_fraction` of the segment's time at that cruise. Where the path bends (a rounded node, a
//! cubic) the solver slows the stretch the limits need.
SpeedProgram trapezoid_program(const ConfigurationPath& path, const std::vector<Vec3>& lengths,
                               const CylinderLimits& limits, const TimingSpec& timing) {
  SpeedProgram program;
  const double f = timing.ramp_fraction;
  for (int k = 0; k < path.segments(); ++k) {
    const StraightCaps caps = straight_caps(lengths[k + 1] - lengths[k], limits);
    const double span = path.knot(k + 1) - path.knot(k);
    const double cruise = caps.max_sdot;
    const double ramp =
        timing.total_time ? cruise * cruise * (1.0 - f) / (f * span) : caps.max_sddot;
    program.knots.insert(program.knots.end(), {path.knot(k), path.knot(k + 1)});
    program.sdot.insert(program.sdot.end(), {cruise, cruise});
    program.sddot.insert(program.sddot.end(), {ramp, ramp});
  }
  program.sddot.pop_back();  // one per stretch between knots, the zero-length steps included
  return program;
}

//! The conventional law as a speed program: at each node ṡ makes |dq/dt| its conventional
//! speed (a linear path's rate on either side is its chord's, a smooth one's |dq/ds| there),
//! ramping from rest over the first tenth of the first segment and back over the last's.
SpeedProgram conventional_program(const ConfigurationPath& path, const TimingSpec& timing) {
  const std::vector<Vec3>& nodes = path.nodes();
  const int last = path.segments();
  if (timing.node_speeds.size() != nodes.size()) {
    throw PlanError(fmt::format("timing.speeds: {} given for {} nodal points",
                                timing.node_speeds.size(), nodes.size()),
                    ErrorKind::Value, ErrorContext::at_key("timing.speeds"));
  }
  for (int k = 0; k < last; ++k) {
    if (!(timing.node_speeds[k] + timing.node_speeds[k + 1] > 0.0)) {
      throw PlanError(
          fmt::format(
              "timing.speeds: segment {} has zero conventional speed at both its nodes ({} and {})",
              k, k, k + 1),
          ErrorKind::Value, ErrorContext::at_key("timing.speeds"));
    }
  }
  const auto sdot_of = [&](int k, int segment) {
    const double chord = (nodes[segment + 1] - nodes[segment]).norm();
    const double rate = path.stops_at_nodes() ? chord : path.at(path.knot(k)).dq.norm();
    return timing.node_speeds[k] / (rate > 1e-9 * chord ? rate : chord);
  };
  std::vector<double> knots, before(nodes.size()), after(nodes.size());
  for (int k = 0; k <= last; ++k) {
    knots.push_back(path.knot(k));
    if (k > 0) before[k] = sdot_of(k, k - 1);
    if (k < last) after[k] = sdot_of(k, k);
  }
  constexpr double ramp_share = 0.1;
  return SpeedProgram::conventional(knots, before, after,
                                    ramp_share * (path.knot(1) - path.knot(0)),
                                    ramp_share * (path.knot(last) - path.knot(last - 1)));
}

//! The speed program of a pipeline mode: the conventional speeds, the trapezoid, or none.
SpeedProgram speed_program(const Ptp2Program& ptp2, const ConfigurationPath& path,
                           const DrivePath& drive, const Kinematics& kinematics,
                           const CylinderLimits& limits) {
  const TimingSpec& timing = ptp2.timing;
  if (timing.mode == TimingMode::Conventional) return conventional_program(path, timing);
  if (timing.mode == TimingMode::Trapezoid) {
    return trapezoid_program(path, cylinder_nodes(path.nodes(), ptp2.space, kinematics), limits,
                             timing);
  }
  return SpeedProgram::none(drive.length());
}

std::vector<double> node_knots(const ConfigurationPath& path) {
  std::vector<double> knots;
  for (int k = 0; k <= path.segments(); ++k) knots.push_back(path.knot(k));
  return knots;
}

//! The time law of every offline mode but proportional: the method's speed program timed under
//! the limits by the shared pipeline; the stretches the limits slowed go into the summary.
TimeLaw ptp2_law(const Ptp2Program& ptp2, const ConfigurationPath& path, const DrivePath& drive,
                 const Kinematics& kinematics, const CylinderLimits& limits, Plan& plan) {
  const TimingSpec& timing = ptp2.timing;
  if (timing.mode == TimingMode::Proportional) {
    const TimeLaw law = proportional_law(drive, *timing.total_time);
    detail::require_feasible_total_time(law, drive, limits, *timing.total_time, "timing.total_time",
                                        "timing mode proportional");
    return law;
  }
  if (timing.mode == TimingMode::TimeOptimal) {
    return time_optimal_law(drive, limits, timing.grid_points);
  }
  // cylinder_speed leaves the pump out (the validator still holds it).
  CylinderLimits timed_limits = limits;
  if (timing.mode == TimingMode::CylinderSpeed) timed_limits.pump_flow_m3s = 0.0;
  const TimedPath timed(drive, timed_limits, speed_program(ptp2, path, drive, kinematics, limits),
                        timing.grid_points);
  const TimedPath::Fitted fitted =
      timing.total_time
          ? detail::fit_total_time(timed, *timing.total_time, "timing.total_time",
                                   fmt::format("for timing mode {}", name(timing.mode)))
          : TimedPath::Fitted{timed.law(), 1.0};
  detail::note_slowed(timed.slowed(fitted.law, fitted.factor), plan, node_knots(path));
  return fitted.law;
}

//! The nodes, the fixture's present position first with start: current.
std::vector<Vec3> ptp2_nodes(const Ptp2Program& ptp2, const std::optional<Vec3>& current,
                             const Kinematics& kinematics) {
  std::vector<Vec3> nodes = ptp2.points;
  if (!ptp2.start_current) return nodes;
  if (!current) {
    throw PlanError(
        "start: current needs the fixture's present position (exmo plan --current b,a,k)");
  }
  Vec3 other;
  const KinematicsResult result = ptp2.space == Space::Cylinders
                                      ? kinematics.joints_from_cylinders(*current, other)
                                      : kinematics.cylinders_from_joints(*current, other);
  if (!result.ok()) throw PlanError("current position: " + describe(result));
  nodes.insert(nodes.begin(), *current);
  return nodes;
}

void describe_path(const Ptp2Program& ptp2, const std::vector<Vec3>& nodes, PlanSummary& summary) {
  summary.space = ptp2.space;
  summary.interpolation = ptp2.interpolation;
  summary.nodal_points = static_cast<int>(nodes.size());
  summary.path = fmt::format("{} space, {} interpolation, {} nodal points",
                             ptp2.space == Space::Cylinders ? "cylinder" : "joint",
                             name(ptp2.interpolation), nodes.size());
  if (ptp2.interpolation != Interpolation::Cubic && nodes.size() > 2) {
    summary.path +=
        ptp2.node_tolerance > 0.0
            ? fmt::format(", passed within {:g} {} of each node", ptp2.node_tolerance * 1000.0,
                          ptp2.space == Space::Cylinders ? "mm" : "mrad")
            : ", through every node exactly";
  }
  if (ptp2.start_current)
    summary.notes.push_back("the first nodal point is the fixture's present position");
}

ConfigurationPath ptp2_path(const Ptp2Program& ptp2, const std::vector<Vec3>& nodes) {
  switch (ptp2.interpolation) {
    case Interpolation::Blend:
      if (ptp2.node_tolerance == 0.0) break;
      return ConfigurationPath::blend(nodes, ptp2.blend, ptp2.node_tolerance);
    case Interpolation::Cubic:
      return ConfigurationPath::cubic(nodes, ptp2.derivatives);
    case Interpolation::Linear:
      break;
  }
  return ConfigurationPath::rounded(nodes, ptp2.node_tolerance);
}

//! The pump mode's table: the states of the online stepper, period by period.
SetPointTable pump_table(const Program& program, const Kinematics& kinematics,
                         const CylinderLimits& limits, const DrivePath& drive,
                         const std::vector<Vec3>& nodes) {
  OnlineStepper stepper(limits, program.sample_time);
  std::vector<TimeLaw::Sample> states{TimeLaw::Sample{}};
  const StepperResult started =
      stepper.start(nodes.front(), std::span(nodes).subspan(1), program.ptp2().node_tolerance);
  if (started == StepperResult::TooManyNodes) {
    throw PlanError(fmt::format("the online stepper holds at most {} nodal points, got {}",
                                OnlineStepper::max_nodes, nodes.size()));
  }
  if (failed(started)) {
    throw PlanError(fmt::format("the online stepper cannot start this motion ({}): {}",
                                name(started), describe(started)),
                    ErrorKind::Value);
  }
  StepperOutput output;
  while (stepper.step(output) == StepperResult::Working) {
    states.push_back(output.state);
    // The stepper's motion has no duration known beforehand: counted as it runs.
    detail::require_table_rows(static_cast<double>(states.size() + 1), program, "points");
  }
  states.push_back(output.state);
  return sample_table(kinematics, drive, states, program.sample_time);
}

//! The path through the nodes, timed by the program's mode and sampled.
SetPointTable ptp2_table(const Program& program, const Kinematics& kinematics,
                         const CylinderLimits& limits, const std::vector<Vec3>& nodes, Plan& plan) {
  const Ptp2Program& ptp2 = program.ptp2();
  const ConfigurationPath path = ptp2_path(ptp2, nodes);
  const ConfigurationDrivePath drive(kinematics, path, ptp2.space);
  if (ptp2.timing.mode == TimingMode::Pump) {
    return pump_table(program, kinematics, limits, drive, nodes);
  }
  const TimeLaw law = ptp2_law(ptp2, path, drive, kinematics, limits, plan);
  return detail::sample_law(kinematics, drive, law, program,
                            ptp2.timing.total_time ? "timing.total_time" : "points");
}

std::vector<Vec2> node_tips(const Ptp2Program& ptp2, const std::vector<Vec3>& nodes,
                            const Kinematics& kinematics) {
  std::vector<Vec2> tips;
  for (const Vec3& node : nodes) {
    Vec3 joints = node;
    if (ptp2.space == Space::Cylinders) kinematics.joints_from_cylinders(node, joints);
    const ToolPose tip = kinematics.tool_from_joints(joints);
    tips.emplace_back(tip.x, tip.y);
  }
  return tips;
}

}  // namespace

Plan plan_ptp2(const Program& program, const std::optional<Vec3>& current) {
  const Ptp2Program& ptp2 = program.ptp2();
  const Kinematics kinematics(program.machine);
  const CylinderLimits limits = planning_limits_of(program);
  const std::vector<Vec3> nodes = ptp2_nodes(ptp2, current, kinematics);
  Plan plan = detail::begin_plan(program, limits, std::string(name(ptp2.timing.mode)));
  describe_path(ptp2, nodes, plan.summary);
  plan.table =
      detail::as_plan_error([&] { return ptp2_table(program, kinematics, limits, nodes, plan); });
  detail::finish_plan(
      plan, limits_of(program),
      [&ptp2](const ValidationError& error) { return limit_break(ptp2, error); },
      node_tips(ptp2, nodes, kinematics));
  return plan;
}

bool runs_online(const Program& program) {
  const auto* ptp2 = std::get_if<Ptp2Program>(&program.method);
  return ptp2 && ptp2->timing.mode == TimingMode::Pump && ptp2->space == Space::Cylinders &&
         ptp2->interpolation == Interpolation::Linear;
}

}  // namespace exmo
