#include "exmo/io/plan_files.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <ostream>

#include "exmo/io/report.hpp"

namespace exmo {
namespace {

nlohmann::json triple(const Vec3& value) {
  return {{"boom", value[0]}, {"arm", value[1]}, {"bucket", value[2]}};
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
  for (const SetPoint& row : table.rows) {
    const Vec3& other = cylinders ? row.joints : row.cylinders;
    fmt::print(out, "{:.3f},{:.9f},{:.9f},{:.9f},{:.9f},{:.9f},{:.9f},{:.9f},{:.9f},{:.9f},", row.t,
               row.q[0], row.q[1], row.q[2], row.q_rate[0], row.q_rate[1], row.q_rate[2],
               row.q_acceleration[0], row.q_acceleration[1], row.q_acceleration[2]);
    if (other_columns) fmt::print(out, "{:.9f},{:.9f},{:.9f},", other[0], other[1], other[2]);
    fmt::print(out, "{:.9f},{:.9f},{:.9f},{:.9f},{:.9e}\n", row.tool.x, row.tool.y, row.tool.phi,
               row.cutting_angle, row.pump_flow);
  }
}

nlohmann::json summary_json(const PlanSummary& s) {
  const nlohmann::json json = {{"method", s.method},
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
                               {"peak_pump_flow_l_min", s.peak_pump_flow * 60e3},
                               {"limits",
                                {{"pump_flow", s.limits.pump_flow_m3s},
                                 {"max_speed", triple(s.limits.max_speed)},
                                 {"max_acceleration", triple(s.limits.max_acceleration)}}},
                               {"tool_path",
                                {{"deviation_from_chord_max", s.tool_deviation_from_chord},
                                 {"deviation_from_nodes_max", s.tool_deviation_from_nodes}}},
                               {"dilation", s.dilation},
                               {"warnings", s.warnings}};
  return json;
}

void write_plan(const Plan& plan, OutputFolder& folder) {
  folder.write("setpoints.csv", [&](std::ostream& out) { write_csv(plan.table, out); });
  folder.write("summary.json",
               [&](std::ostream& out) { out << summary_json(plan.summary).dump(2) << "\n"; });
  folder.write("report.html", [&](std::ostream& out) { out << report_html(plan); });
}

void write_plan(const Plan& plan, const std::filesystem::path& directory) {
  OutputFolder folder(directory);
  write_plan(plan, folder);
  folder.commit();
}

}  // namespace exmo
