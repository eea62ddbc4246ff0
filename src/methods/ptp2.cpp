#include "exmo/methods/ptp2.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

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
  if (program.timing.mode == TimingMode::Conventional) {
    return " (with conventional timing the velocity jumps where the chord speed or direction "
           "changes abruptly: give speed 0 at the ends and at the corners of a linear path)";
  }
  return "";
}

}  // namespace

Plan plan_ptp2(const Program& program, const std::optional<Vec3>& current) {
  const Ptp2Program& ptp2 = program.ptp2();
  const Kinematics kinematics(program.machine);
  const CylinderLimits limits = planning_limits_of(program);
  std::vector<Vec3> nodes = ptp2.points;
  if (ptp2.start_current) {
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
  }

  Plan plan = detail::begin_plan(program, limits, std::string(name(ptp2.timing.mode)));
  PlanSummary& summary = plan.summary;
  summary.space = ptp2.space;
  summary.interpolation = ptp2.interpolation;
  summary.nodal_points = static_cast<int>(nodes.size());
  const double tolerance = ptp2.node_tolerance;
  summary.path = fmt::format("{} space, {} interpolation, {} nodal points",
                             ptp2.space == Space::Cylinders ? "cylinder" : "joint",
                             name(ptp2.interpolation), nodes.size());
  if (ptp2.interpolation != Interpolation::Cubic && nodes.size() > 2) {
    summary.path += tolerance > 0.0
                        ? fmt::format(", passed within {:g} {} of each node", tolerance * 1000.0,
                                      ptp2.space == Space::Cylinders ? "mm" : "mrad")
                        : ", through every node exactly";
  }
  if (ptp2.start_current)
    summary.warnings.push_back("the first nodal point is the fixture's present position");

  try {
    const ConfigurationPath path = [&] {
      switch (ptp2.interpolation) {
        case Interpolation::Blend:
          if (tolerance == 0.0) break;
          return ConfigurationPath::blend(nodes, ptp2.blend, tolerance);
        case Interpolation::Cubic:
          return ConfigurationPath::cubic(nodes, ptp2.derivatives);
        case Interpolation::Linear:
          break;
      }
      return ConfigurationPath::rounded(nodes, tolerance);
    }();
    const ConfigurationDrivePath drive(kinematics, path, ptp2.space);
    const TimingSpec& timing = ptp2.timing;
    if (timing.mode == TimingMode::Pump) {
      OnlineStepper stepper(limits, program.sample_time);
      std::vector<TimeLaw::Sample> states{TimeLaw::Sample{}};
      const StepperResult started =
          stepper.start(nodes.front(), std::span(nodes).subspan(1), tolerance);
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
      plan.table = sample_table(kinematics, drive, states, program.sample_time);
    } else {
      const TimeLaw law = [&] {
        switch (timing.mode) {
          case TimingMode::Proportional:
            return proportional_law(drive, *timing.total_time);
          case TimingMode::Conventional:
            return conventional_law(path, *timing.total_time, timing.node_speeds);
          case TimingMode::Trapezoid:
            return trapezoid_law(drive, limits, timing.total_time, timing.ramp_fraction);
          case TimingMode::CylinderSpeed:
            return cylinder_speed_law(drive, limits);
          default:
            break;
        }
        return time_optimal_law(drive, limits, timing.grid_points);
      }();
      if (timing.total_time) {
        detail::require_feasible_total_time(law, drive, limits, *timing.total_time,
                                            "timing.total_time",
                                            fmt::format("timing mode {}", name(timing.mode)));
      }
      detail::require_table_rows(detail::table_rows(law.duration(), program.sample_time), program,
                                 timing.total_time ? "timing.total_time" : "points");
      plan.table = sample_table(kinematics, drive, law, program.sample_time);
    }
  } catch (const std::invalid_argument& error) {
    throw PlanError(error.what(), error);
  }

  std::vector<Vec2> node_tips;
  for (const Vec3& node : nodes) {
    Vec3 joints = node;
    if (ptp2.space == Space::Cylinders) kinematics.joints_from_cylinders(node, joints);
    const ToolPose tip = kinematics.tool_from_joints(joints);
    node_tips.emplace_back(tip.x, tip.y);
  }
  detail::finish_plan(
      plan, limits_of(program),
      [&](const ValidationError& error) {
        return PlanError(fmt::format("the {} timing breaks a limit: {}{}", name(ptp2.timing.mode),
                                     error.what(), validation_hint(ptp2, error)),
                         error);
      },
      node_tips);
  return plan;
}

bool runs_online(const Program& program) {
  const auto* ptp2 = std::get_if<Ptp2Program>(&program.method);
  return ptp2 && ptp2->timing.mode == TimingMode::Pump && ptp2->space == Space::Cylinders &&
         ptp2->interpolation == Interpolation::Linear;
}

}  // namespace exmo
