// exmo plan and exmo simulate.
#include <fmt/format.h>

#include <algorithm>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "errors.hpp"

namespace exmo::cli {
namespace {

struct PlanArguments {
  std::string program_file, out_directory, current, trajectory_format, control;
  std::vector<std::string> faults;
  bool no_time_scaling{false};
  bool as_json{false};
  bool stopped{false};  //!< the simulation ended in a stop or short of its end (exit code 3)
  // The ROS export (--format ros|json).
  std::vector<std::string> joint_names, holds;
  std::string ros_controller;
  double waypoint_tolerance{0.0};
};

//! --joint-names, --controller FILE[:NAME], --hold NAME=VALUE and --waypoint-tolerance.
TrajectoryOptions trajectory_options(const PlanArguments& a) {
  TrajectoryOptions options;
  const bool given = !a.joint_names.empty() || !a.ros_controller.empty() || !a.holds.empty() ||
                     a.waypoint_tolerance != 0.0;
  if (given && a.trajectory_format.empty()) {
    throw app::UsageError(
        "--joint-names, --controller, --hold and --waypoint-tolerance shape the ROS trajectory: "
        "give --format ros or --format json",
        ErrorContext::at_key("--format"));
  }
  options.joint_names = a.joint_names;
  if (!a.ros_controller.empty()) {
    const std::size_t colon = a.ros_controller.rfind(':');
    options.joint_names = colon == std::string::npos
                              ? controller_joints(a.ros_controller, "")
                              : controller_joints(a.ros_controller.substr(0, colon),
                                                  a.ros_controller.substr(colon + 1));
  }
  for (const auto& hold : a.holds) {
    const std::size_t equals = hold.find('=');
    if (equals == std::string::npos || equals == 0) {
      throw app::UsageError(fmt::format("--hold: expected NAME=VALUE, got '{}'", hold),
                            ErrorContext::at_key("--hold"));
    }
    options.hold[hold.substr(0, equals)] =
        parse_list("--hold", hold.substr(equals + 1), 1, Dimension::Angle)[0];
  }
  options.waypoint_tolerance = a.waypoint_tolerance;
  return options;
}

//! Writes the plan's files into --out, whole; a failure names --out. Returns the trajectory
//! written.
std::optional<JointTrajectory> write_plan_files(const Plan& plan, const PlanArguments& a) {
  const TrajectoryOptions options = trajectory_options(a);
  const TrajectoryFormat format =
      a.trajectory_format == "ros" ? TrajectoryFormat::Ros : TrajectoryFormat::Json;
  // Checked before anything is written, so that a bad joint list names its option, not --out.
  if (!a.trajectory_format.empty()) joint_trajectory({}, plan.machine, options);
  std::optional<JointTrajectory> written;
  write_out_folder(a.out_directory, [&](OutputFolder& folder) {
    write_plan(plan, folder);
    if (!a.trajectory_format.empty()) {
      written = write_joint_trajectory(plan, folder, format, options);
    }
  });
  return written;
}

void print_plan(const Plan& plan, const PlanArguments& a,
                const std::optional<JointTrajectory>& trajectory) {
  const PlanSummary& s = plan.summary;
  fmt::print("{} on {}: {}timing {}\n", s.method, s.machine,
             s.nodal_points > 0 ? fmt::format("{} nodal points, ", s.nodal_points) : "", s.timing);
  fmt::print("  {:.3f} s, {} set points every {:.0f} ms -> {}/setpoints.csv\n", s.duration,
             s.samples, s.sample_time * 1e3, a.out_directory);
  if (plan.machine.coordinates == Space::Joints) {
    fmt::print("  peak joint speeds boom {:.3f}, arm {:.3f}, bucket {:.3f} rad/s\n",
               s.peak_speeds[0], s.peak_speeds[1], s.peak_speeds[2]);
  } else {
    fmt::print(
        "  peak speeds boom {:.3f}, arm {:.3f}, bucket {:.3f} m/s; peak pump flow {:.1f} "
        "of {:.1f} l/min\n",
        s.peak_speeds[0], s.peak_speeds[1], s.peak_speeds[2], s.peak_pump_flow * 60e3,
        s.limits.pump_flow_m3s * 60e3);
  }
  fmt::print("  path: {}\n", s.path);
  // The deviation from the start-end line is the paper's PTP2 measure (Fig. 3-4).
  if (s.method == "ptp2" && s.tool_deviation_from_chord && s.tool_deviation_from_nodes) {
    fmt::print(
        "  tool path: {:.1f} mm from the start-end line at most, {:.1f} mm from the "
        "polyline through the nodes\n",
        *s.tool_deviation_from_chord * 1e3, *s.tool_deviation_from_nodes * 1e3);
  }
  // Each fence's closest approach, so that how near the plan comes is seen without the report.
  for (const FenceApproach& approach : s.fences) {
    fmt::print("  fences[{}]: cleared by {:.1f} mm at the least ({}, at {:.2f} s)\n",
               approach.fence, approach.clearance * 1e3, name(approach.part), approach.t);
  }
  fmt::print("  report: {}/report.html\n", a.out_directory);
  if (trajectory) {
    fmt::print("  trajectory: {}/trajectory.{}, {} joints, {} of {} set points", a.out_directory,
               a.trajectory_format == "ros" ? "yaml" : "json", trajectory->joint_names.size(),
               trajectory->points.size(), trajectory->table_points);
    if (a.waypoint_tolerance > 0.0) {
      fmt::print(", the controller's cubic within {:.3g} of the full table (tolerance {:.3g})",
                 trajectory->max_deviation, a.waypoint_tolerance);
    }
    fmt::print("\n");
  }
  for (const auto& warning : s.warnings) fmt::print("  warning: {}\n", warning);
  for (const auto& note : s.notes) fmt::print("  note: {}\n", note);
}

void run_plan(const PlanArguments& a) {
  const Program program = load_program(a.program_file);
  const Plan result = plan(program, current_position(program, a.current));
  const auto trajectory = write_plan_files(result, a);
  if (a.as_json) {
    std::cout << summary_json(result.summary).dump(2) << "\n";
  } else {
    print_plan(result, a, trajectory);
  }
}

std::string per_drive_mm(const Vec3& values) {
  return fmt::format("boom {:.2f}, arm {:.2f}, bucket {:.2f} mm", values[0] * 1e3, values[1] * 1e3,
                     values[2] * 1e3);
}

//! Events of a kind that comes more often than this are summarized in one line (metrics.json
//! keeps each).
constexpr int listed_events_per_kind{3};

//! The events, each on its line, but a kind that repeats (flow sharing, time scaling) in one.
void print_events(const std::vector<SimulationEvent>& events) {
  const auto count = [&](const std::string& kind) {
    return std::count_if(events.begin(), events.end(),
                         [&](const SimulationEvent& e) { return e.kind == kind; });
  };
  std::vector<std::string> summarized;
  for (const SimulationEvent& event : events) {
    const auto times = count(event.kind);
    if (times <= listed_events_per_kind) {
      fmt::print("  {:8.3f} s  {}: {}\n", event.time, event.kind, event.detail);
    } else if (std::find(summarized.begin(), summarized.end(), event.kind) == summarized.end()) {
      summarized.push_back(event.kind);
      const auto last = std::find_if(events.rbegin(), events.rend(), [&](const SimulationEvent& e) {
        return e.kind == event.kind;
      });
      fmt::print(
          "  {:8.3f} s  {}: {} times, the last at {:.3f} s (metrics.json lists each); the "
          "first {}\n",
          event.time, event.kind, times, last->time, event.detail);
    }
  }
}

//! The stop's cause, as its event names it: "controlled stop (stale_sensor)".
std::string stop_cause(const std::vector<SimulationEvent>& events) {
  for (const SimulationEvent& event : events) {
    if (event.kind == "stop" || event.kind == "estop") {
      return event.detail.substr(0, event.detail.find(':'));
    }
  }
  return "a stop";
}

void print_simulation(const Program& program, const Plan& plan, const SimulationResult& result,
                      double settle_tolerance, const std::string& out_directory) {
  const auto& m = result.metrics;
  // A stopped run says so first, so that it cannot be taken for a run that completed.
  const std::string run =
      m.stop_time ? fmt::format("STOPPED at {:.3f} s of the {:.2f} s planned, {};", *m.stop_time,
                                m.plan_duration, stop_cause(result.events))
                  : fmt::format("{:.2f} s closed loop,", result.samples.back().t);
  fmt::print("{} on {}: {} set points {} every {:.0f} ms\n", plan.summary.method,
             plan.summary.machine, run,
             runs_online(program) ? "from the online stepper" : "from the table",
             result.sample_time * 1e3);
  fmt::print("  tracking error rms {}; max {}\n", per_drive_mm(m.rms_error),
             per_drive_mm(m.max_error));
  fmt::print(
      "  tool off the planned path by {:.2f} mm at most; peak pump flow {:.1f} of {:.1f} "
      "l/min; flow sharing in {} periods\n",
      m.path_deviation_max * 1e3, m.peak_pump_flow * 60e3, result.plant.pump_flow * 60e3,
      m.flow_sharing_periods);
  if (m.scaled_periods > 0) {
    fmt::print(
        "  time scaling: the set points took {:.2f} s for the plan's {:.2f} s, at {:.0f}% of its "
        "pace at the least\n",
        m.motion_time, m.plan_duration, m.min_rate * 100.0);
  }
  print_events(result.events);
  if (m.stop_time) {
    fmt::print("  STOPPED at {:.3f} s: the run did not complete (exit code 3)\n", *m.stop_time);
  } else if (m.missed_end) {
    fmt::print(
        "  NOT REACHED: the {} cylinder ended {:.1f} mm from its last set point, more than "
        "{:.1f} mm: the run did not complete (exit code 3)\n",
        name(m.missed_end->drive), m.missed_end->distance * 1e3, m.missed_end->limit * 1e3);
  } else if (!m.settling_time) {
    fmt::print("  not settled within {:.1f} mm: final error {}\n", settle_tolerance * 1e3,
               per_drive_mm(m.final_error));
  }
  fmt::print("  -> {0}/tracking.csv, {0}/metrics.json, {0}/report.html\n", out_directory);
}

//! exmo simulate: plan, then the closed loop; writes the plan's files, tracking and metrics.
void run_simulate(PlanArguments& a) {
  ProgramFile file = load_program_file(a.program_file);
  const Program& program = file.program;
  for (const auto& text : a.faults) file.simulation.faults.push_back(parse_fault(text));
  if (!a.control.empty()) file.simulation.velocity_feedforward = a.control == "feedforward";
  if (a.no_time_scaling) file.simulation.time_scaling.enabled = false;
  const Plan planned = plan(program, current_position(program, a.current));
  SimulationResult result;
  try {
    result = simulate_program(program, planned, file.simulation);
  } catch (const MachineError&) {
    throw;  // it names the machine and what it lacks
  } catch (const std::invalid_argument& error) {
    throw app::UsageError(fmt::format("{}: {}", a.program_file, error.what()),
                          ErrorContext::in_file(a.program_file));
  }
  write_out_folder(a.out_directory,
                   [&](OutputFolder& folder) { write_simulation(planned, result, folder); });
  if (a.as_json) {
    std::cout << metrics_json(result).dump(2) << "\n";
  } else {
    print_simulation(program, planned, result, file.simulation.settle_tolerance, a.out_directory);
  }
  a.stopped = !reached_end(result.metrics);
}

}  // namespace

Command add_plan(CLI::App& app) {
  auto a = std::make_shared<PlanArguments>();
  auto* plan = app.add_subcommand("plan", "plan a program into a validated set-point table");
  plan->add_option("program", a->program_file, "program YAML file")->required();
  plan->add_option("--out", a->out_directory, "directory for setpoints.csv and summary.json")
      ->required();
  plan->add_option("--current", a->current,
                   "the fixture's present position b,a,k, for start: current");
  plan->add_flag("--json", a->as_json, "print the summary as JSON");
  plan->add_option("--format", a->trajectory_format,
                   "also write the trajectory for ROS: ros (trajectory.yaml, a "
                   "trajectory_msgs/JointTrajectory) or json (trajectory.json)")
      ->check(CLI::IsMember({"ros", "json"}));
  auto* joint_names =
      plan->add_option("--joint-names", a->joint_names,
                       "a,b,c,...: every joint the controller drives, in its order (default: the "
                       "machine's three); those exmo does not plan are held")
          ->delimiter(',');
  plan->add_option("--controller", a->ros_controller,
                   "ros2_controllers.yaml[:NAME]: the joints: of that JointTrajectoryController "
                   "(of the only one listing joints when no NAME), as --joint-names")
      ->excludes(joint_names);
  plan->add_option("--hold", a->holds,
                   "NAME=VALUE: hold a joint that exmo does not plan at VALUE (rad, or with "
                   "units); default 0");
  plan->add_option("--waypoint-tolerance", a->waypoint_tolerance,
                   "keep only the points the controller's cubic interpolation of positions and "
                   "velocities needs to stay within TOL (rad and rad/s, or m and m/s) of the "
                   "full table, without accelerations; default 0: every set point");
  return {plan, [a] { run_plan(*a); }};
}

Command add_simulate(CLI::App& app) {
  auto a = std::make_shared<PlanArguments>();
  auto* simulate = app.add_subcommand(
      "simulate", "plan a program, then run it through the simulated drives under PI control");
  simulate->add_option("program", a->program_file, "program YAML file")->required();
  simulate->add_option("--out", a->out_directory, "directory for tracking.csv and metrics.json")
      ->required();
  simulate->add_option("--current", a->current,
                       "the fixture's present position b,a,k, for start: current");
  simulate->add_option("--fault", a->faults,
                       "inject a fault, e.g. \"{kind: valve_stuck, drive: bucket, at: 3 s}\"");
  simulate
      ->add_option("--controller", a->control,
                   "feedforward (the default: PI plus the set points' speed through the valve's "
                   "inverse law) or pi (the paper's PI alone, Fig. 6)")
      ->check(CLI::IsMember({"feedforward", "pi"}));
  simulate->add_flag("--no-time-scaling", a->no_time_scaling,
                     "run the set points on the plan's own clock, even when the drives lag");
  simulate->add_flag("--json", a->as_json, "print metrics.json");
  return {simulate, [a] { run_simulate(*a); }, [a] { return a->stopped ? 3 : 0; }};
}

}  // namespace exmo::cli
