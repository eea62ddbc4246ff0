#include "exmo/io/plan_files.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <cmath>
#include <optional>
#include <ostream>

#include "csv.hpp"
#include "exmo/io/report.hpp"
#include "exmo/io/urdf.hpp"

namespace exmo {
namespace {

nlohmann::json triple(const Vec3& value) {
  return {{"boom", value[0]}, {"arm", value[1]}, {"bucket", value[2]}};
}

nlohmann::json limits_json(const CylinderLimits& limits) {
  return {{"pump_flow", limits.pump_flow_m3s},
          {"max_speed", triple(limits.max_speed)},
          {"max_acceleration", triple(limits.max_acceleration)}};
}

//! y of the runs at x, linear between their vertices; none outside them.
std::optional<double> runs_y(const std::vector<std::vector<Vec2>>& runs, double x) {
  for (const std::vector<Vec2>& run : runs) {
    for (std::size_t k = 1; k < run.size(); ++k) {
      if (x >= run[k - 1].x() && x <= run[k].x()) {
        const double span = run[k].x() - run[k - 1].x();
        return run[k - 1].y() +
               (span > 0.0 ? (x - run[k - 1].x()) / span : 0.0) * (run[k].y() - run[k - 1].y());
      }
    }
  }
  return std::nullopt;
}

//! profile.csv: the design profile's vertices with the existing ground's y there, and a row
//! with no design in the middle of each gap between its runs.
void write_profile_csv(const PlanMarks& marks, std::ostream& out) {
  out << "x,design_y,existing_y\n";
  std::string line;
  const auto row = [&](double x, std::optional<double> design) {
    line.clear();
    detail::append_csv_number(line, x, detail::csv_si_decimals);
    line += ',';
    if (design) detail::append_csv_number(line, *design, detail::csv_si_decimals);
    line += ',';
    if (const auto existing = runs_y(marks.existing, x)) {
      detail::append_csv_number(line, *existing, detail::csv_si_decimals);
    }
    out << line << '\n';
  };
  for (std::size_t r = 0; r < marks.design.size(); ++r) {
    if (r > 0) row(0.5 * (marks.design[r - 1].back().x() + marks.design[r].front().x()), {});
    for (const Vec2& point : marks.design[r]) row(point.x(), point.y());
  }
}

}  // namespace

void write_csv(const SetPointTable& table, std::ostream& out) {
  const bool cylinders = table.space == Space::Cylinders;
  // A joint machine's cylinder columns would repeat its joint angles, so it has none.
  const bool other_columns = table.drives == Space::Cylinders;
  fmt::print(out,
             "t,boom,arm,bucket,boom_v,arm_v,bucket_v,boom_a,arm_a,bucket_a,{}x,y,phi,"
             "cutting_angle,pump_flow\n",
             !other_columns ? ""
             : cylinders    ? "boom_angle,arm_angle,bucket_angle,"
                            : "boom_length,arm_length,bucket_length,");
  // t with the fewest decimals (at least 3, ms) that write every multiple of the sample time
  // exactly, so that no two rows print the same time.
  int time_decimals = 3;
  while (time_decimals < 9) {
    const double scaled = table.sample_time * std::pow(10.0, time_decimals);
    if (std::abs(scaled - std::round(scaled)) <= 1e-6 * scaled) break;
    ++time_decimals;
  }
  std::string line;
  const auto add = [&line](double value) {
    line += ',';
    detail::append_csv_number(line, value, detail::csv_si_decimals);
  };
  for (const SetPoint& row : table.rows) {
    const Vec3& other = cylinders ? row.joints : row.cylinders;
    line.clear();
    detail::append_csv_number(line, row.t, time_decimals);
    for (const Vec3* values : {&row.q, &row.q_rate, &row.q_acceleration}) {
      for (const double value : *values) add(value);
    }
    if (other_columns) {
      for (const double value : other) add(value);
    }
    for (const double value :
         {row.tool.x, row.tool.y, row.tool.phi, row.cutting_angle, row.pump_flow}) {
      add(value);
    }
    line += '\n';
    out << line;
  }
}

nlohmann::json summary_json(const PlanSummary& s) {
  nlohmann::json slowed = nlohmann::json::array();
  for (const SlowedSummary& stretch : s.slowed) {
    slowed.push_back({{"from", stretch.from},
                      {"to", stretch.to},
                      {"at", stretch.at},
                      {"limit", stretch.limit},
                      {"added_s", stretch.added}});
  }
  // A measure that means nothing for the path (a chord on a closed one) is left out.
  nlohmann::json tool_path = nlohmann::json::object();
  if (s.tool_deviation_from_chord)
    tool_path["deviation_from_chord_max"] = *s.tool_deviation_from_chord;
  if (s.tool_deviation_from_nodes)
    tool_path["deviation_from_nodes_max"] = *s.tool_deviation_from_nodes;
  // Each fence's closest approach over the table's continuous motion (docs/fences.md).
  nlohmann::json fences = nlohmann::json::array();
  for (const FenceApproach& approach : s.fences) {
    fences.push_back({{"fence", approach.fence},
                      {"part", name(approach.part)},
                      {"clearance", approach.clearance},
                      {"t", approach.t},
                      {"tip", {approach.tip.x(), approach.tip.y()}}});
  }
  nlohmann::json json = {{"method", s.method},
                         {"machine", s.machine},
                         {"timing", s.timing},
                         {"path", s.path},
                         {"space", s.space == Space::Cylinders ? "cylinders" : "joints"},
                         {"interpolation", name(s.interpolation)},
                         {"nodal_points", s.nodal_points},
                         {"sample_time", s.sample_time},
                         {"duration", s.duration},
                         {"samples", s.samples},
                         {"peak_speeds", triple(s.peak_speeds)},
                         {"peak_accelerations", triple(s.peak_accelerations)},
                         {"peak_pump_flow", s.peak_pump_flow},
                         {"limits", limits_json(s.limits)},
                         {"planning_limits", limits_json(s.planning_limits)},
                         {"tool_path", tool_path},
                         {"slowed", slowed},
                         {"warnings", s.warnings},
                         {"notes", s.notes}};
  if (!s.fences.empty()) json["fences"] = fences;
  if (s.grade) {
    json["grade"] = {
        {"grade_tolerance", s.grade->tolerance},
        {"final_pass",
         {{"deviation_max", s.grade->max_deviation}, {"deviation_rms", s.grade->rms_deviation}}},
        {"overdig_max", s.grade->max_overdig},
        {"pass_areas", s.grade->pass_areas}};
  }
  return json;
}

void write_plan(const Plan& plan, OutputFolder& folder) {
  folder.write("setpoints.csv", [&](std::ostream& out) {
    // A machine imported from URDF shows its joints as the URDF's positions (docs/urdf.md).
    write_csv(in_urdf_positions(plan.machine) ? urdf_position_table(plan.table, plan.machine)
                                              : plan.table,
              out);
  });
  folder.write("summary.json",
               [&](std::ostream& out) { out << summary_json(plan.summary).dump(2) << "\n"; });
  folder.write("report.html", [&](std::ostream& out) { out << report_html(plan); });
  if (!plan.marks.design.empty()) {
    folder.write("profile.csv", [&](std::ostream& out) { write_profile_csv(plan.marks, out); });
  }
}

void write_plan(const Plan& plan, const std::filesystem::path& directory) {
  OutputFolder folder(directory);
  write_plan(plan, folder);
  folder.commit();
}

}  // namespace exmo
