#include "exmo/methods/cycle.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <string>

#include "methods/pass_cycle.hpp"
#include "methods/planning.hpp"

namespace exmo {
namespace {

//! The height of the surface the passes are measured from (the ground, or the slope's face
//! through (to_x, ground_y)) at x.
double surface_y(const CycleProgram& cycle, double ground_y, double x) {
  return ground_y + std::tan(cycle.grade) * (x - cycle.to_x);
}

}  // namespace

std::vector<double> cycle_pass_depths(const CycleProgram& cycle) {
  if (!(cycle.depth > 0.0) || !(cycle.depth_per_pass > 0.0)) {
    throw PlanError(fmt::format("cycle: depth {} m and depth_per_pass {} m must be positive",
                                cycle.depth, cycle.depth_per_pass));
  }
  const int passes =
      static_cast<int>(std::ceil(cycle.depth / cycle.depth_per_pass - cycle_depth_tolerance));
  std::vector<double> depths;
  for (int k = 1; k <= std::max(1, passes); ++k) {
    depths.push_back(k == passes ? cycle.depth : std::min(k * cycle.depth_per_pass, cycle.depth));
  }
  return depths;
}

ToolPath cycle_pass_path(const CycleProgram& cycle, double ground_y, double depth) {
  return ToolPath::line({cycle.from_x, surface_y(cycle, ground_y, cycle.from_x) - depth},
                        {cycle.to_x, surface_y(cycle, ground_y, cycle.to_x) - depth});
}

double cycle_travel_time(const CycleProgram& cycle, double sample_time) {
  if (!(cycle.travel_speed > 0.0)) return 0.0;
  const double samples = std::ceil(cycle.travel_distance / cycle.travel_speed / sample_time - 1e-9);
  return std::max(0.0, samples) * sample_time;
}

namespace {

//! The cycle's passes as the shared pass machinery takes them: the same at every station.
detail::PassCycleSpec pass_spec(const Program& program, const std::vector<double>& depths) {
  const CycleProgram& cycle = program.cycle();
  const double ground_y = program.machine.ground_y;
  detail::PassCycleSpec spec;
  spec.method = "cycle";
  spec.cut = cycle.cut;
  spec.depths = depths;
  for (std::size_t k = 0; k < depths.size(); ++k) {
    spec.paths.push_back(cycle_pass_path(cycle, ground_y, depths[k]));
    spec.names.push_back(fmt::format("pass {} of {}, {:.3f} m below the {}", k + 1, depths.size(),
                                     depths[k], name(cycle.kind)));
  }
  spec.bottom = [cycle, ground_y, depths](std::size_t done, double x) {
    return surface_y(cycle, ground_y, x) - (done == 0 ? 0.0 : depths[done - 1]);
  };
  spec.from_x = cycle.from_x;
  spec.to_x = cycle.to_x;
  spec.clearance = cycle.clearance;
  spec.stations = cycle.stations;
  spec.travel_time = cycle_travel_time(cycle, program.sample_time);
  spec.node_tolerance = cycle.node_tolerance;
  return spec;
}

//! The summary's first note: the stations, the passes and the first station's time.
std::string cycle_note(const CycleProgram& cycle, const std::vector<double>& depths,
                       const std::vector<CyclePart>& parts) {
  const std::size_t passes = depths.size();
  std::string listed;
  for (const double depth : depths)
    listed += fmt::format("{}{:.3f}", listed.empty() ? "" : ", ", depth);
  double station_time = 0.0;
  for (const CyclePart& part : parts) {
    if (part.kind == CyclePartKind::Move && part.pass == 0) {
      station_time = part.end_time;
      break;
    }
  }
  return fmt::format(
      "cycle: {} {} station{} of {} pass{} from x = {:.3f} to {:.3f} m, at {} m below the {}; "
      "the first station takes {:.2f} s",
      cycle.stations, cycle.kind == CycleKind::Trench ? "trench" : "slope",
      cycle.stations == 1 ? "" : "s", passes, passes == 1 ? "" : "es", cycle.from_x, cycle.to_x,
      listed, name(cycle.kind), station_time);
}

void note_travel(const CycleProgram& cycle, const std::vector<CyclePart>& parts,
                 PlanSummary& summary) {
  int travel = 0;
  for (const CyclePart& part : parts) {
    if (part.kind != CyclePartKind::Travel) continue;
    summary.notes.push_back(fmt::format(
        "travel {} of {}: the machine moves {:.3f} m back at {:.3f} m/s; the fixture rests at its "
        "set points for {:.2f} s, t = {:.2f} to {:.2f} s; station {} cuts the same passes in the "
        "machine frame",
        ++travel, cycle.stations - 1, cycle.travel_distance, cycle.travel_speed, part.duration(),
        part.start_time, part.end_time, part.station + 1));
  }
}

void describe_cycle(const CycleProgram& cycle, const std::vector<double>& depths,
                    const std::vector<Plan>& cuts, const std::vector<CyclePart>& parts,
                    const std::vector<std::string>& dips, PlanSummary& summary) {
  summary.path = fmt::format("{} passes at each of {} stations along the design line",
                             depths.size(), cycle.stations);
  summary.nodal_points = 0;
  summary.notes.push_back(cycle_note(cycle, depths, parts));
  detail::note_cuts(cuts, depths, parts, summary);
  note_travel(cycle, parts, summary);
  summary.warnings.insert(summary.warnings.end(), dips.begin(), dips.end());
  const double cut_length = cycle.from_x - cycle.to_x;
  if (cycle.kind == CycleKind::Trench && cycle.stations > 1 &&
      cycle.travel_distance > cut_length + 1e-9) {
    summary.warnings.push_back(fmt::format(
        "travel {:.3f} m is longer than the cut ({:.3f} m): {:.3f} m of trench is left between "
        "stations",
        cycle.travel_distance, cut_length, cycle.travel_distance - cut_length));
  }
}

PlanError limit_break(const ValidationError& error) {
  return PlanError(fmt::format("cycle breaks a limit: {}", error.what()), error);
}

}  // namespace

CyclePlan plan_cycle_parts(const Program& program) {
  const CycleProgram& cycle = program.cycle();
  const CylinderLimits limits = planning_limits_of(program);
  const std::vector<double> depths = cycle_pass_depths(cycle);
  detail::PassCycleRun run = detail::run_pass_cycle(program, pass_spec(program, depths));

  CyclePlan result;
  result.parts = std::move(run.parts);
  Plan& plan = result.plan;
  plan = detail::begin_plan(program, limits, "constant speed cuts, time_optimal moves");
  plan.table = std::move(run.table);
  plan.table.space = plan.table.drives = program.machine.coordinates;
  describe_cycle(cycle, depths, run.cuts, result.parts, run.dips, plan.summary);
  detail::finish_plan(plan, limits_of(program), limit_break);
  return result;
}

Plan plan_cycle(const Program& program) { return plan_cycle_parts(program).plan; }

}  // namespace exmo
