#include "methods/pass_cycle.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <string>

#include "exmo/methods/cpc.hpp"
#include "methods/planning.hpp"

namespace exmo::detail {
namespace {

//! Grid points of the time-optimal law of a move between cuts.
constexpr int move_grid_points{1000};

//! Cylinder lengths that put the tip at `position` with a bucket angle as near `phi` as the
//! bucket can take there.
Vec3 lifted_pose(const Kinematics& kinematics, const Vec2& position, double phi,
                 const std::string& what, const std::string& method) {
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
      "{}: the tip cannot be lifted to ({:.3f}, {:.3f}) m {}: it is out of reach at every "
      "bucket angle; lower the clearance",
      method, position.x(), position.y(), what));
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
                         const std::string& what, const std::string& method) {
  for (std::size_t k = 0; k + 1 < nodes.size(); ++k)
    node_tolerance = std::min(node_tolerance, 0.5 * (nodes[k + 1] - nodes[k]).norm());
  return as_plan_error(
      [&] {
        return fastest_run(kinematics, limits, std::move(nodes), node_tolerance, sample_time);
      },
      fmt::format("{}: {}: ", method, what));
}

//! m; how near the cut's ends a move may run below the bottom dug so far: it lifts out of the
//! cut at to_x and plunges into it at from_x there.
constexpr double plunge_margin{0.02};
//! m; a move running deeper than this below the bottom dug so far cuts soil.
constexpr double dip_tolerance{0.001};

//! Where a move's tip runs deepest below the bottom dug by `done` passes, between the cut's ends.
struct Dip {
  double depth{0.0};  //!< m below that bottom
  double x{0.0};      //!< m
};
Dip deepest_dip(const SetPointTable& move, const PassCycleSpec& spec, std::size_t done) {
  Dip dip;
  for (const SetPoint& row : move.rows) {
    const double x = row.tool.x;
    if (x <= spec.to_x + plunge_margin || x >= spec.from_x - plunge_margin) continue;
    const double below = spec.bottom(done, x) - row.tool.y;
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

//! Pass k + 1 of the cut, planned by CPC; a refusal names the pass.
Plan plan_pass(const Program& program, const PassCycleSpec& spec, std::size_t k) {
  Program pass = program;
  pass.method = spec.cut;
  pass.cpc().path = spec.paths[k];
  pass.cpc().close_cycle = false;
  try {
    return plan_cpc(pass);
  } catch (const PlanError& error) {
    throw PlanError(fmt::format("{}: {}: {}", spec.method, spec.names[k], error.what()), error);
  }
}

//! The cuts, the same at every station: one CPC plan per pass.
std::vector<Plan> plan_cuts(const Program& program, const PassCycleSpec& spec) {
  std::vector<Plan> cuts;
  double cut_rows = 0.0;
  for (std::size_t k = 0; k < spec.paths.size(); ++k) {
    cuts.push_back(plan_pass(program, spec, k));
    cut_rows += static_cast<double>(cuts.back().table.rows.size());
    require_table_rows(cut_rows, program, spec.rows_key);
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

Moves plan_moves(const Program& program, const PassCycleSpec& spec, const Kinematics& kinematics,
                 const CylinderLimits& limits, const std::vector<Plan>& cuts) {
  const double ts = program.sample_time;
  const int passes = static_cast<int>(cuts.size());
  const std::string& method = spec.method;
  // Where the bucket is held out of the cut: `clearance` over the surface above each pass's
  // end and start, at the bucket angle it ends or starts the pass with (or the nearest the
  // bucket can take there).
  const Vec2 above_end(spec.to_x, spec.bottom(0, spec.to_x) + spec.clearance);
  const Vec2 above_start(spec.from_x, spec.bottom(0, spec.from_x) + spec.clearance);
  std::vector<Vec3> lifted, over, start, end;
  for (int k = 0; k < passes; ++k) {
    const SetPointTable& table = cuts[k].table;
    lifted.push_back(lifted_pose(kinematics, above_end, table.rows.back().tool.phi,
                                 fmt::format("over the end of pass {}", k + 1), method));
    over.push_back(lifted_pose(kinematics, above_start, table.rows.front().tool.phi,
                               fmt::format("over the start of pass {}", k + 1), method));
    start.push_back(table.rows.front().cylinders);
    end.push_back(table.rows.back().cylinders);
  }
  Moves moves;
  moves.into.resize(passes);
  for (int k = 1; k < passes; ++k) {
    moves.into[k] = move_table(kinematics, limits, {end[k - 1], lifted[k - 1], over[k], start[k]},
                               spec.node_tolerance, ts,
                               fmt::format("the move from pass {} into pass {}", k, k + 1), method);
  }
  moves.lift_out =
      move_table(kinematics, limits, {end[passes - 1], lifted[passes - 1]}, spec.node_tolerance, ts,
                 fmt::format("the lift out of pass {}", passes), method);
  if (spec.stations > 1) {
    moves.after_travel =
        move_table(kinematics, limits, {lifted[passes - 1], over[0], start[0]}, spec.node_tolerance,
                   ts, "the move into pass 1 after travel", method);
  }
  return moves;
}

//! A move may not cut: between the cut's ends it stays above the bottom dug by `done` passes.
//! The warning where it runs deeper.
void check_dip(const SetPointTable& move, const PassCycleSpec& spec, std::size_t done,
               const std::string& what, std::vector<std::string>& dips) {
  const Dip dip = deepest_dip(move, spec, done);
  if (dip.depth > dip_tolerance) {
    dips.push_back(fmt::format(
        "{} runs {:.3f} m below the bottom dug so far at x = {:.3f} m, so it cuts there; raise "
        "clearance",
        what, dip.depth, dip.x));
  }
}

std::vector<std::string> dip_warnings(const PassCycleSpec& spec, const Moves& moves) {
  std::vector<std::string> dips;
  const std::size_t passes = spec.paths.size();
  for (std::size_t k = 1; k < passes; ++k) {
    check_dip(moves.into[k], spec, k, fmt::format("the move into pass {}", k + 1), dips);
  }
  check_dip(moves.lift_out, spec, passes, fmt::format("the lift out of pass {}", passes), dips);
  if (spec.stations > 1)
    check_dip(moves.after_travel, spec, 0, "the move into pass 1 after travel", dips);
  return dips;
}

//! The whole table's rows, before it is put together: each station's cuts, moves and travel.
void require_cycle_rows(const Program& program, const PassCycleSpec& spec,
                        const std::vector<Plan>& cuts, const Moves& moves) {
  double cut_rows = 0.0;
  for (const Plan& cut : cuts) cut_rows += static_cast<double>(cut.table.rows.size());
  double station_rows =
      cut_rows + std::round(spec.travel_time / program.sample_time) +
      static_cast<double>(moves.lift_out.rows.size() + moves.after_travel.rows.size());
  for (std::size_t k = 1; k < cuts.size(); ++k) {
    station_rows += static_cast<double>(moves.into[k].rows.size());
  }
  require_table_rows(station_rows * spec.stations, program, "stations");
}

//! Every station's passes and moves, with the travel between stations.
void assemble(const PassCycleSpec& spec, const std::vector<Plan>& cuts, const Moves& moves,
              int travel_samples, CycleTable& table) {
  const int passes = static_cast<int>(cuts.size());
  const std::vector<double>& depths = spec.depths;
  for (int station = 1; station <= spec.stations; ++station) {
    for (int k = 0; k < passes; ++k) {
      if (k > 0) table.append(moves.into[k], {CyclePartKind::Move, station, k + 1, depths[k]});
      if (k == 0 && station > 1) {
        table.append(moves.after_travel, {CyclePartKind::Move, station, 1, depths[0]});
      }
      table.append(cuts[k].table, {CyclePartKind::Pass, station, k + 1, depths[k]});
    }
    table.append(moves.lift_out, {CyclePartKind::Move, station, 0, 0.0});
    if (station < spec.stations) {
      table.rest(travel_samples, {CyclePartKind::Travel, station, 0, 0.0});
    }
  }
}

}  // namespace

PassCycleRun run_pass_cycle(const Program& program, const PassCycleSpec& spec) {
  const Kinematics kinematics(program.machine);
  const CylinderLimits limits = planning_limits_of(program);
  PassCycleRun run;
  run.cuts = plan_cuts(program, spec);
  const Moves moves = plan_moves(program, spec, kinematics, limits, run.cuts);
  run.dips = dip_warnings(spec, moves);
  require_cycle_rows(program, spec, run.cuts, moves);
  CycleTable table(program.sample_time, run.parts);
  assemble(spec, run.cuts, moves,
           static_cast<int>(std::lround(spec.travel_time / program.sample_time)), table);
  run.table = std::move(table.table());
  return run;
}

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

}  // namespace exmo::detail
