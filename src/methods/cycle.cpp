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

//! A rest-to-rest move of the cylinders along straight lines through `nodes`, its corners
//! rounded within `node_tolerance` (m of cylinder, at most half the move's shortest segment) so
//! that it stops only at its ends, in the shortest time the limits allow.
SetPointTable move_table(const Kinematics& kinematics, const CylinderLimits& limits,
                         std::vector<Vec3> nodes, double node_tolerance, double sample_time,
                         const std::string& what) {
  for (std::size_t k = 0; k + 1 < nodes.size(); ++k)
    node_tolerance = std::min(node_tolerance, 0.5 * (nodes[k + 1] - nodes[k]).norm());
  try {
    const ConfigurationDrivePath path(
        kinematics, ConfigurationPath::rounded(std::move(nodes), node_tolerance), Space::Cylinders);
    const TimeLaw law = time_optimal_law(path, limits, move_grid_points);
    return sample_table(kinematics, path, law, sample_time);
  } catch (const std::invalid_argument& error) {
    throw PlanError(fmt::format("cycle: {}: {}", what, error.what()), error);
  }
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

CyclePlan plan_cycle_parts(const Program& program) {
  const CycleProgram& cycle = program.cycle();
  const Kinematics kinematics(program.machine);
  const CylinderLimits limits = planning_limits_of(program);
  const double ts = program.sample_time;
  const double ground_y = program.machine.ground_y;
  const std::vector<double> depths = cycle_pass_depths(cycle);
  const int passes = static_cast<int>(depths.size());
  const std::string_view surface = name(cycle.kind);

  // The cuts, the same at every station: one CPC plan per pass.
  std::vector<Plan> cuts;
  double cut_rows = 0.0;
  for (int k = 0; k < passes; ++k) {
    Program pass = program;
    pass.method = CpcProgram{};
    pass.cpc() = cycle.cut;
    pass.cpc().path = cycle_pass_path(cycle, ground_y, depths[k]);
    pass.cpc().close_cycle = false;
    try {
      cuts.push_back(plan_cpc(pass));
    } catch (const PlanError& error) {
      throw PlanError(fmt::format("cycle: pass {} of {}, {:.3f} m below the {}: {}", k + 1, passes,
                                  depths[k], surface, error.what()),
                      error);
    }
    cut_rows += static_cast<double>(cuts.back().table.rows.size());
    detail::require_table_rows(cut_rows, program, "depth_per_pass");
  }
  // Where the bucket is held out of the cut: `clearance` over the surface above each pass's
  // end and start, at the bucket angle it ends or starts the pass with (or the nearest the
  // bucket can take there).
  const Vec2 above_end(cycle.to_x, surface_y(cycle, ground_y, cycle.to_x) + cycle.clearance);
  const Vec2 above_start(cycle.from_x, surface_y(cycle, ground_y, cycle.from_x) + cycle.clearance);
  std::vector<Vec3> lifted, over;
  for (int k = 0; k < passes; ++k) {
    const SetPointTable& table = cuts[k].table;
    lifted.push_back(lifted_pose(kinematics, above_end, table.rows.back().tool.phi,
                                 fmt::format("over the end of pass {}", k + 1)));
    over.push_back(lifted_pose(kinematics, above_start, table.rows.front().tool.phi,
                               fmt::format("over the start of pass {}", k + 1)));
  }
  const auto start_of = [&](int k) { return cuts[k].table.rows.front().cylinders; };
  const auto end_of = [&](int k) { return cuts[k].table.rows.back().cylinders; };
  // The moves, the same at every station: from pass k − 1 into pass k (lift, carry, lower),
  // out of the last pass, and from there into the first pass after travel.
  std::vector<SetPointTable> into(passes);
  for (int k = 1; k < passes; ++k) {
    into[k] = move_table(kinematics, limits, {end_of(k - 1), lifted[k - 1], over[k], start_of(k)},
                         cycle.node_tolerance, ts,
                         fmt::format("the move from pass {} into pass {}", k, k + 1));
  }
  const SetPointTable lift_out =
      move_table(kinematics, limits, {end_of(passes - 1), lifted[passes - 1]}, cycle.node_tolerance,
                 ts, fmt::format("the lift out of pass {}", passes));
  SetPointTable after_travel;
  if (cycle.stations > 1) {
    after_travel = move_table(kinematics, limits, {lifted[passes - 1], over[0], start_of(0)},
                              cycle.node_tolerance, ts, "the move into pass 1 after travel");
  }
  // A move may not cut: between the cut's ends it stays above the bottom dug so far.
  std::vector<std::string> dips;
  const auto check_dip = [&](const SetPointTable& move, double dug, const std::string& what) {
    const Dip dip = deepest_dip(move, cycle, ground_y, dug);
    if (dip.depth > dip_tolerance) {
      dips.push_back(fmt::format(
          "{} runs {:.3f} m below the bottom dug so far at x = {:.3f} m, so it cuts there; raise "
          "clearance",
          what, dip.depth, dip.x));
    }
  };
  for (int k = 1; k < passes; ++k) {
    check_dip(into[k], depths[k - 1], fmt::format("the move into pass {}", k + 1));
  }
  check_dip(lift_out, depths.back(), fmt::format("the lift out of pass {}", passes));
  if (cycle.stations > 1) check_dip(after_travel, 0.0, "the move into pass 1 after travel");
  const double travel_time = cycle_travel_time(cycle, ts);

  // The whole table's rows, before it is put together: each station's cuts, moves and travel.
  double station_rows = cut_rows + std::round(travel_time / ts) +
                        static_cast<double>(lift_out.rows.size() + after_travel.rows.size());
  for (int k = 1; k < passes; ++k) station_rows += static_cast<double>(into[k].rows.size());
  detail::require_table_rows(station_rows * cycle.stations, program, "stations");
  const int travel_samples = static_cast<int>(std::lround(travel_time / ts));

  CyclePlan result;
  Plan& plan = result.plan;
  CycleTable table(ts, result.parts);
  for (int station = 1; station <= cycle.stations; ++station) {
    for (int k = 0; k < passes; ++k) {
      if (k > 0) table.append(into[k], {CyclePartKind::Move, station, k + 1, depths[k]});
      if (k == 0 && station > 1) {
        table.append(after_travel, {CyclePartKind::Move, station, 1, depths[0]});
      }
      table.append(cuts[k].table, {CyclePartKind::Pass, station, k + 1, depths[k]});
    }
    table.append(lift_out, {CyclePartKind::Move, station, 0, 0.0});
    if (station < cycle.stations) {
      table.rest(travel_samples, {CyclePartKind::Travel, station, 0, 0.0});
    }
  }
  plan = detail::begin_plan(program, limits, "constant speed cuts, time_optimal moves");
  plan.table = std::move(table.table());
  plan.table.space = plan.table.drives = program.machine.coordinates;

  PlanSummary& summary = plan.summary;
  summary.path = fmt::format("{} passes at each of {} stations along the design line",
                             depths.size(), cycle.stations);
  summary.nodal_points = 0;
  std::string listed;
  for (const double depth : depths)
    listed += fmt::format("{}{:.3f}", listed.empty() ? "" : ", ", depth);
  const double station_time =
      result.parts.empty()
          ? 0.0
          : std::find_if(result.parts.begin(), result.parts.end(), [](const CyclePart& part) {
              return part.kind == CyclePartKind::Move && part.pass == 0;
            })->end_time;
  summary.warnings.push_back(fmt::format(
      "cycle: {} {} station{} of {} pass{} from x = {:.3f} to {:.3f} m, at {} m below the {}; "
      "the first station takes {:.2f} s",
      cycle.stations, cycle.kind == CycleKind::Trench ? "trench" : "slope",
      cycle.stations == 1 ? "" : "s", passes, passes == 1 ? "" : "es", cycle.from_x, cycle.to_x,
      listed, surface, station_time));
  for (int k = 0; k < passes; ++k) {
    for (const std::string& warning : cuts[k].summary.warnings) {
      summary.warnings.push_back(
          fmt::format("pass {} ({:.3f} m, times within the pass): {}", k + 1, depths[k], warning));
    }
  }
  // Each cut's slowed stretches, at their times in the cycle's table.
  for (const CyclePart& part : result.parts) {
    if (part.kind != CyclePartKind::Pass || part.pass < 1 || part.pass > passes) continue;
    for (const SlowedSummary& slowed : cuts[part.pass - 1].summary.slowed) {
      summary.slowed.push_back(
          {part.start_time + slowed.from, part.start_time + slowed.to,
           fmt::format("station {}, pass {}, {}", part.station, part.pass, slowed.at), slowed.limit,
           slowed.added});
    }
  }
  int travel = 0;
  for (const CyclePart& part : result.parts) {
    if (part.kind != CyclePartKind::Travel) continue;
    summary.warnings.push_back(fmt::format(
        "travel {} of {}: the machine moves {:.3f} m back at {:.3f} m/s; the fixture rests at its "
        "set points for {:.2f} s, t = {:.2f} to {:.2f} s; station {} cuts the same passes in the "
        "machine frame",
        ++travel, cycle.stations - 1, cycle.travel_distance, cycle.travel_speed, part.duration(),
        part.start_time, part.end_time, part.station + 1));
  }
  summary.warnings.insert(summary.warnings.end(), dips.begin(), dips.end());
  const double cut_length = cycle.from_x - cycle.to_x;
  if (cycle.kind == CycleKind::Trench && cycle.stations > 1 &&
      cycle.travel_distance > cut_length + 1e-9) {
    summary.warnings.push_back(fmt::format(
        "travel {:.3f} m is longer than the cut ({:.3f} m): {:.3f} m of trench is left between "
        "stations",
        cycle.travel_distance, cut_length, cycle.travel_distance - cut_length));
  }
  detail::finish_plan(plan, limits_of(program), [](const ValidationError& error) {
    return PlanError(fmt::format("cycle breaks a limit: {}", error.what()), error);
  });
  return result;
}

Plan plan_cycle(const Program& program) { return plan_cycle_parts(program).plan; }

}  // namespace exmo
