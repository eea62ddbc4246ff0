// exmo plan and exmo simulate.
#include <fmt/format.h>

#include <iostream>
#include <memory>

#include "cli/commands.hpp"
#include "errors.hpp"

namespace exmo::cli {
namespace {

struct PlanArguments {
  std::string program_file, out_directory, current, trajectory_format;
  std::vector<std::string> faults;
  bool feedforward{false};
  bool as_json{false};
};

//! Writes the plan's files into --out, whole; a failure names --out.
void write_plan_files(const Plan& plan, const PlanArguments& a) {
  write_out_folder(a.out_directory, [&](OutputFolder& folder) {
    write_plan(plan, folder);
    if (!a.trajectory_format.empty()) {
      write_joint_trajectory(
          plan, folder,
          a.trajectory_format == "ros" ? TrajectoryFormat::Ros : TrajectoryFormat::Json);
    }
  });
}

void print_plan(const Plan& plan, const PlanArguments& a) {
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
  if (s.method == "ptp2") {
    fmt::print(
        "  tool path: {:.1f} mm from the start-end line at most, {:.1f} mm from the "
        "polyline through the nodes\n",
        s.tool_deviation_from_chord * 1e3, s.tool_deviation_from_nodes * 1e3);
  }
  fmt::print("  report: {}/report.html\n", a.out_directory);
  if (!a.trajectory_format.empty()) {
    fmt::print("  trajectory: {}/trajectory.{}\n", a.out_directory,
               a.trajectory_format == "ros" ? "yaml" : "json");
  }
  for (const auto& warning : s.warnings) fmt::print("  warning: {}\n", warning);
}

void run_plan(const PlanArguments& a) {
  const Program program = load_program(a.program_file);
  const Plan result = plan(program, current_position(program, a.current));
  write_plan_files(result, a);
  if (a.as_json) {
    std::cout << summary_json(result.summary).dump(2) << "\n";
  } else {
    print_plan(result, a);
  }
}

std::string per_drive_mm(const Vec3& values) {
  return fmt::format("boom {:.2f}, arm {:.2f}, bucket {:.2f} mm", values[0] * 1e3, values[1] * 1e3,
                     values[2] * 1e3);
}

void print_simulation(const Program& program, const Plan& plan, const SimulationResult& result,
                      const std::string& out_directory) {
  const auto& m = result.metrics;
  fmt::print("{} on {}: {:.2f} s closed loop, set points {} every {:.0f} ms\n", plan.summary.method,
             plan.summary.machine, result.samples.back().t,
             runs_online(program) ? "from the online stepper" : "from the table",
             result.sample_time * 1e3);
  fmt::print("  tracking error rms {}; max {}\n", per_drive_mm(m.rms_error),
             per_drive_mm(m.max_error));
  fmt::print(
      "  tool off the planned path by {:.2f} mm at most; peak pump flow {:.1f} of {:.1f} "
      "l/min; flow sharing in {} periods\n",
      m.path_deviation_max * 1e3, m.peak_pump_flow * 60e3, result.plant.pump_flow * 60e3,
      m.flow_sharing_periods);
  for (const auto& event : result.events) {
    fmt::print("  {:8.3f} s  {}: {}\n", event.time, event.kind, event.detail);
  }
  if (!m.stop_time && !m.settling_time) {
    fmt::print("  not settled within {:.1f} mm: final error {}\n", 1.0,
               per_drive_mm(m.final_error));
  }
  fmt::print("  -> {0}/tracking.csv, {0}/metrics.json, {0}/report.html\n", out_directory);
}

//! exmo simulate: plan, then the closed loop; writes the plan's files, tracking and metrics.
void run_simulate(const PlanArguments& a) {
  ProgramFile file = load_program_file(a.program_file);
  const Program& program = file.program;
  for (const auto& text : a.faults) file.simulation.faults.push_back(parse_fault(text));
  if (a.feedforward) file.simulation.velocity_feedforward = true;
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
    print_simulation(program, planned, result, a.out_directory);
  }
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
  simulate->add_flag(
      "--feedforward", a->feedforward,
      "the controllers add the set points' speed to the PI (the paper's is PI alone)");
  simulate->add_flag("--json", a->as_json, "print metrics.json");
  return {simulate, [a] { run_simulate(*a); }};
}

}  // namespace exmo::cli
