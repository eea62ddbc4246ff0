#include "exmo/methods/cycle.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "exmo/methods/cpc.hpp"
#include "methods/planning.hpp"

namespace exmo {
namespace {

//! Grid points of the time-optimal law of a move between cuts.
constexpr int move_grid_points{1000};

//! The height of the surface the passes are measured from (the ground, or the slope's face
//! through (to_x, ground_y)) at x.
double surface_y(const CycleProgram& cycle, double ground_y, double x) {
  return ground_y + std::tan(cycle.grade) * (x - cycle.to_x);
}

//! Cylinder lengths that put the tip at `position` with a bucket angle as near `phi` as the
//! bucket can take there.
Vec3 lifted_pose(const Kinematics& kinematics, const Vec2& position, double phi,
                 const std::string& what) {
  Vec3 lengths;
  if (kinematics.cylinders_from_tool({position.x(), position.y(), phi}, lengths).ok()) {
    return lengths;
  }
  double best = phi, distance = std::numeric_limits<double>::infinity();
  for (const AngleInterval& interval :
       kinematics.bucket_angle_intervals(position.x(), position.y())) {
    for (const double turn : {-2.0 * std::numbers::pi, 0.0, 2.0 * std::numbers::pi}) {
      const double wanted = phi + turn;
      const double nearest = std::clamp(wanted, interval.low, interval.high);
      if (std::abs(nearest - wanted) < distance) {
        distance = std::abs(nearest - wanted);
        best = nearest;
      }
    }
  }
  if (std::isfinite(distance) &&
      kinematics.cylinders_from_tool({position.x(), position.y(), best}, lengths).ok()) {
    return lengths;
  }
  throw PlanError(fmt::format(
      "cycle: the tip cannot be lifted to ({:.3f}, {:.3f}) m {}: it is out of reach at every "
      "bucket angle; lower the clearance",
      position.x(), position.y(), what));
}

//! The fastest rest-to-rest run of the cylinders along straight lines through `nodes`, its
//! corners rounded within `node_tolerance`.
SetPointTable fastest_run(const Kinematics& kinematics, const CylinderLimits& limits,
                          std::vector<Vec3> nodes, double node_tolerance, double sample_time) {
  const ConfigurationDrivePath path(
      kinematics, ConfigurationPath::rounded(std::move(nodes), node_tolerance), Space::Cylinders);
  const TimeLaw law = time_optimal_law(path, limits, move_grid_points);
  return sample_table(kinematics, path, law, sample_time);
}

//! A rest-to-rest move of the cylinders along straight lines through `nodes`, its corners
//! rounded within `node_tolerance` (m of cylinder, at most half the move's shortest segment) so
//! that it stops only at its ends, in the shortest time the limits allow.
SetPointTable move_table(const Kinematics& kinematics, const CylinderLimits& limits,
                         std::vector<Vec3> nodes, double node_tolerance, double sample_time,
                         const std::string& what) {
  for (std::size_t k = 0; k + 1 < nodes.size(); ++k)
    node_tolerance = std::min(node_tolerance, 0.5 * (nodes[k + 1] - nodes[k]).norm());
  return detail::as_plan_error(
      [&] {
        return fastest_run(kinematics, limits, std::move(nodes), node_tolerance, sample_time);
      },
      fmt::format("cycle: {}: ", what));
}

//! m; how near the cut's ends a move may run below the bottom dug so far: it lifts out of the
//! cut at to_x and plunges into it at from_x there.
constexpr double plunge_margin{0.02};
//! m; a move running deeper than this below the bottom dug so far cuts soil.
constexpr double dip_tolerance{0.001};

//! Where a move's tip runs deepest below the bottom dug so far, `dug` below the surface, between
//! the cut's ends.
struct Dip {
  double depth{0.0};  //!< m below that bottom
  double x{0.0};      //!< m
};
Dip deepest_dip(const SetPointTable& move, const CycleProgram& cycle, double ground_y, double dug) {
  Dip dip;
  for (const SetPoint& row : move.rows) {
    const double x = row.tool.x;
    if (x <= cycle.to_x + plunge_margin || x >= cycle.from_x - plunge_margin) continue;
    const double below = surface_y(cycle, ground_y, x) - dug - row.tool.y;
    if (below > dip.depth) dip = {below, x};
  }
  return dip;
}

//! The table being built, part by part: t stays uniform, s runs on.
class CycleTable {
 public:
  CycleTable(double sample_time, std::vector<CyclePart>& parts) : parts_(parts) {
    table_.sample_time = sample_time;
  }

  void append(const SetPointTable& segment, CyclePart part) {
    part.start_time = table_.duration();
    const double s_start = table_.rows.empty() ? 0.0 : table_.rows.back().s;
    // A segment starts where the previous one ended, at rest: its first row is that end.
    for (std::size_t k = table_.rows.empty() ? 0 : 1; k < segment.rows.size(); ++k) {
      SetPoint row = segment.rows[k];
      row.t = table_.rows.size() * table_.sample_time;
      row.s += s_start;
      table_.rows.push_back(row);
    }
    part.end_time = table_.duration();
    parts_.push_back(part);
  }

  //! Holds the last set point at rest for `samples` more periods.
  void rest(int samples, CyclePart part) {
    part.start_time = table_.duration();
    SetPoint row = table_.rows.back();
    row.q_rate.setZero();
    row.q_acceleration.setZero();
    row.cylinder_rates.setZero();
    row.cylinder_accelerations.setZero();
    row.pump_flow = 0.0;
    for (int k = 0; k < samples; ++k) {
      row.t = table_.rows.size() * table_.sample_time;
      table_.rows.push_back(row);
    }
    part.end_time = table_.duration();
    parts_.push_back(part);
  }

  SetPointTable& table() { return table_; }

 private:
  SetPointTable table_;
  std::vector<CyclePart>& parts_;
};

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

//! Pass k + 1 of the cut, planned by CPC; a refusal names the pass.
Plan plan_pass(const Program& program, const std::vector<double>& depths, std::size_t k) {
  const CycleProgram& cycle = program.cycle();
  Program pass = program;
  pass.method = CpcProgram{};
  pass.cpc() = cycle.cut;
  pass.cpc().path = cycle_pass_path(cycle, program.machine.ground_y, depths[k]);
  pass.cpc().close_cycle = false;
  try {
    return plan_cpc(pass);
  } catch (const PlanError& error) {
    throw PlanError(fmt::format("cycle: pass {} of {}, {:.3f} m below the {}: {}", k + 1,
                                depths.size(), depths[k], name(cycle.kind), error.what()),
                    error);
  }
}

//! The cuts, the same at every station: one CPC plan per pass.
std::vector<Plan> plan_cuts(const Program& program, const std::vector<double>& depths) {
  std::vector<Plan> cuts;
  double cut_rows = 0.0;
  for (std::size_t k = 0; k < depths.size(); ++k) {
    cuts.push_back(plan_pass(program, depths, k));
    cut_rows += static_cast<double>(cuts.back().table.rows.size());
    detail::require_table_rows(cut_rows, program, "depth_per_pass");
  }
  return cuts;
}

//! The moves, the same at every station: from pass k − 1 into pass k (lift, carry, lower), out of
//! the last pass, and from there into the first pass after travel.
struct Moves {
  std::vector<SetPointTable> into;  //!< into pass k, from k = 1
  SetPointTable lift_out;
  SetPointTable after_travel;  //!< none with one station
};

Moves plan_moves(const Program& program, const Kinematics& kinematics, const CylinderLimits& limits,
                 const std::vector<Plan>& cuts) {
  const CycleProgram& cycle = program.cycle();
  const double ground_y = program.machine.ground_y, ts = program.sample_time;
  const int passes = static_cast<int>(cuts.size());
  // Where the bucket is held out of the cut: `clearance` over the surface above each pass's
  // end and start, at the bucket angle it ends or starts the pass with (or the nearest the
  // bucket can take there).
  const Vec2 above_end(cycle.to_x, surface_y(cycle, ground_y, cycle.to_x) + cycle.clearance);
  const Vec2 above_start(cycle.from_x, surface_y(cycle, ground_y, cycle.from_x) + cycle.clearance);
  std::vector<Vec3> lifted, over, start, end;
  for (int k = 0; k < passes; ++k) {
    const SetPointTable& table = cuts[k].table;
    lifted.push_back(lifted_pose(kinematics, above_end, table.rows.back().tool.phi,
                                 fmt::format("over the end of pass {}", k + 1)));
    over.push_back(lifted_pose(kinematics, above_start, table.rows.front().tool.phi,
                               fmt::format("over the start of pass {}", k + 1)));
    start.push_back(table.rows.front().cylinders);
    end.push_back(table.rows.back().cylinders);
  }
  Moves moves;
  moves.into.resize(passes);
  for (int k = 1; k < passes; ++k) {
    moves.into[k] = move_table(kinematics, limits, {end[k - 1], lifted[k - 1], over[k], start[k]},
                               cycle.node_tolerance, ts,
                               fmt::format("the move from pass {} into pass {}", k, k + 1));
  }
  moves.lift_out =
      move_table(kinematics, limits, {end[passes - 1], lifted[passes - 1]}, cycle.node_tolerance,
                 ts, fmt::format("the lift out of pass {}", passes));
  if (cycle.stations > 1) {
    moves.after_travel = move_table(kinematics, limits, {lifted[passes - 1], over[0], start[0]},
                                    cycle.node_tolerance, ts, "the move into pass 1 after travel");
  }
  return moves;
}

//! A move may not cut: between the cut's ends it stays above the bottom dug so far, `dug` below
//! the surface. The warning where it runs deeper.
void check_dip(const SetPointTable& move, const Program& program, double dug,
               const std::string& what, std::vector<std::string>& dips) {
  const Dip dip = deepest_dip(move, program.cycle(), program.machine.ground_y, dug);
  if (dip.depth > dip_tolerance) {
    dips.push_back(fmt::format(
        "{} runs {:.3f} m below the bottom dug so far at x = {:.3f} m, so it cuts there; raise "
        "clearance",
        what, dip.depth, dip.x));
  }
}

std::vector<std::string> dip_warnings(const Program& program, const Moves& moves,
                                      const std::vector<double>& depths) {
  std::vector<std::string> dips;
  for (std::size_t k = 1; k < depths.size(); ++k) {
    check_dip(moves.into[k], program, depths[k - 1], fmt::format("the move into pass {}", k + 1),
              dips);
  }
  check_dip(moves.lift_out, program, depths.back(),
            fmt::format("the lift out of pass {}", depths.size()), dips);
  if (program.cycle().stations > 1) {
    check_dip(moves.after_travel, program, 0.0, "the move into pass 1 after travel", dips);
  }
  return dips;
}

//! The whole table's rows, before it is put together: each station's cuts, moves and travel.
void require_cycle_rows(const Program& program, const std::vector<Plan>& cuts, const Moves& moves,
                        double travel_time) {
  double cut_rows = 0.0;
  for (const Plan& cut : cuts) cut_rows += static_cast<double>(cut.table.rows.size());
  double station_rows =
      cut_rows + std::round(travel_time / program.sample_time) +
      static_cast<double>(moves.lift_out.rows.size() + moves.after_travel.rows.size());
  for (std::size_t k = 1; k < cuts.size(); ++k) {
    station_rows += static_cast<double>(moves.into[k].rows.size());
  }
  detail::require_table_rows(station_rows * program.cycle().stations, program, "stations");
}

//! Every station's passes and moves, with the travel between stations.
void assemble(const CycleProgram& cycle, const std::vector<Plan>& cuts, const Moves& moves,
              const std::vector<double>& depths, int travel_samples, CycleTable& table) {
  const int passes = static_cast<int>(cuts.size());
  for (int station = 1; station <= cycle.stations; ++station) {
    for (int k = 0; k < passes; ++k) {
      if (k > 0) table.append(moves.into[k], {CyclePartKind::Move, station, k + 1, depths[k]});
      if (k == 0 && station > 1) {
        table.append(moves.after_travel, {CyclePartKind::Move, station, 1, depths[0]});
      }
      table.append(cuts[k].table, {CyclePartKind::Pass, station, k + 1, depths[k]});
    }
    table.append(moves.lift_out, {CyclePartKind::Move, station, 0, 0.0});
    if (station < cycle.stations) {
      table.rest(travel_samples, {CyclePartKind::Travel, station, 0, 0.0});
    }
  }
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

//! Each cut's warnings, and its slowed stretches at their times in the cycle's table.
void note_cuts(const std::vector<Plan>& cuts, const std::vector<double>& depths,
               const std::vector<CyclePart>& parts, PlanSummary& summary) {
  const int passes = static_cast<int>(cuts.size());
  for (int k = 0; k < passes; ++k) {
    const auto of_pass = [&](const std::string& text) {
      return fmt::format("pass {} ({:.3f} m, times within the pass): {}", k + 1, depths[k], text);
    };
    for (const std::string& warning : cuts[k].summary.warnings) {
      summary.warnings.push_back(of_pass(warning));
    }
    for (const std::string& note : cuts[k].summary.notes) summary.notes.push_back(of_pass(note));
  }
  for (const CyclePart& part : parts) {
    if (part.kind != CyclePartKind::Pass || part.pass < 1 || part.pass > passes) continue;
    for (const SlowedSummary& slowed : cuts[part.pass - 1].summary.slowed) {
      summary.slowed.push_back(
          {part.start_time + slowed.from, part.start_time + slowed.to,
           fmt::format("station {}, pass {}, {}", part.station, part.pass, slowed.at), slowed.limit,
           slowed.added});
    }
  }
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
  note_cuts(cuts, depths, parts, summary);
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
  const Kinematics kinematics(program.machine);
  const CylinderLimits limits = planning_limits_of(program);
  const double ts = program.sample_time;
  const std::vector<double> depths = cycle_pass_depths(cycle);
  const std::vector<Plan> cuts = plan_cuts(program, depths);
  const Moves moves = plan_moves(program, kinematics, limits, cuts);
  const std::vector<std::string> dips = dip_warnings(program, moves, depths);
  const double travel_time = cycle_travel_time(cycle, ts);
  require_cycle_rows(program, cuts, moves, travel_time);

  CyclePlan result;
  CycleTable table(ts, result.parts);
  assemble(cycle, cuts, moves, depths, static_cast<int>(std::lround(travel_time / ts)), table);
  Plan& plan = result.plan;
  plan = detail::begin_plan(program, limits, "constant speed cuts, time_optimal moves");
  plan.table = std::move(table.table());
  plan.table.space = plan.table.drives = program.machine.coordinates;
  describe_cycle(cycle, depths, cuts, result.parts, dips, plan.summary);
  detail::finish_plan(plan, limits_of(program), limit_break);
  return result;
}

Plan plan_cycle(const Program& program) { return plan_cycle_parts(program).plan; }

}  // namespace exmo
