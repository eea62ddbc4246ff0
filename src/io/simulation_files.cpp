#include "exmo/io/simulation_files.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <array>
#include <fstream>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "csv.hpp"
#include "exmo/io/lever_script.hpp"
#include "exmo/io/plan_files.hpp"
#include "exmo/io/program_file.hpp"
#include "exmo/io/report.hpp"

namespace exmo {

namespace {
using json = nlohmann::json;
}  // namespace

void write_tracking_csv(const SimulationResult& result, std::ostream& out) {
  out << "t,boom_set,arm_set,bucket_set,boom,arm,bucket,boom_u,arm_u,bucket_u,"
         "x_set,y_set,phi_set,x,y,phi,pump_flow,flow_shared,plan_t,rate\n";
  std::string row;
  const auto add = [&row](double value, int decimals) {
    detail::append_csv_number(row, value, decimals);
    row += ',';
  };
  for (const TrackingSample& s : result.samples) {
    row.clear();
    add(s.t, detail::csv_time_decimals);
    for (const Vec3* v : {&s.set_point, &s.actual}) {
      for (const double value : *v) add(value, detail::csv_si_decimals);
    }
    for (const double command : s.command) add(command, detail::csv_command_decimals);
    for (const ToolPose* pose : {&s.planned_tool, &s.tool}) {
      for (const double value : {pose->x, pose->y, pose->phi}) add(value, detail::csv_si_decimals);
    }
    add(s.pump_flow, detail::csv_si_decimals);
    row += s.flow_shared ? "1," : "0,";
    add(s.plan_time, detail::csv_time_decimals);
    detail::append_csv_number(row, s.rate, detail::csv_command_decimals);
    row += '\n';
    out << row;
  }
}

nlohmann::json metrics_json(const SimulationResult& result) {
  const SimulationMetrics& m = result.metrics;
  const auto triple = [](const Vec3& v) {
    return json{{"boom", v[0]}, {"arm", v[1]}, {"bucket", v[2]}};
  };
  const auto optional = [](const std::optional<double>& value) {
    return value ? json(*value) : json(nullptr);
  };
  json events = json::array();
  for (const SimulationEvent& e : result.events) {
    events.push_back({{"time", e.time}, {"kind", e.kind}, {"detail", e.detail}});
  }
  json gains;
  for (const Drive drive : drives) {
    const PidGains& g = result.gains[index(drive)];
    gains[std::string(name(drive))] = {
        {"Kreg", g.gain}, {"Tireg", g.integral_time}, {"Tdreg", g.derivative_time}};
  }
  const PlantParameters& p = result.plant;
  json out = {{"rms_error", triple(m.rms_error)},
              {"max_error", triple(m.max_error)},
              {"tracking_until", m.tracking_until},
              {"path_deviation_max", m.path_deviation_max},
              {"peak_pump_flow", m.peak_pump_flow},
              {"pump_flow_limit", p.pump_flow},
              {"flow_sharing",
               {{"periods", m.flow_sharing_periods},
                {"time", m.flow_sharing_periods * result.sample_time},
                {"min_ratio", m.min_sharing_ratio}}},
              {"time_scaling",
               {{"plan_duration", m.plan_duration},
                {"motion_time", m.motion_time},
                {"stretch", m.motion_time - m.plan_duration},
                {"min_rate", m.min_rate},
                {"periods", m.scaled_periods}}},
              {"stopped", m.stop_time.has_value()},
              {"settling_time", optional(m.settling_time)},
              {"final_error", triple(m.final_error)},
              {"stop_time", optional(m.stop_time)},
              {"rest_time", optional(m.rest_time)},
              {"missed_end", m.missed_end ? json{{"drive", name(m.missed_end->drive)},
                                                 {"distance", m.missed_end->distance},
                                                 {"limit", m.missed_end->limit}}
                                          : json(nullptr)},
              {"stroke_used", {{"min", triple(m.min_length)}, {"max", triple(m.max_length)}}},
              {"gains", gains},
              {"plant",
               {{"integration_step", p.integration_step},
                {"valve_time_constant", p.valve_time_constant},
                {"valve_dead_band", p.valve_dead_band},
                {"valve_flow", triple(p.valve_flow)},
                {"max_pressure", p.max_pressure},
                {"sensor_resolution", p.sensor_resolution},
                {"sensor_noise", p.sensor_noise},
                {"transport_delay", p.transport_delay}}},
              {"sample_time", result.sample_time},
              {"duration", result.samples.empty() ? 0.0 : result.samples.back().t},
              {"events", events}};
  return out;
}

void write_simulation(const Plan& plan, const SimulationResult& result, OutputFolder& folder) {
  folder.write("setpoints.csv", [&](std::ostream& out) { write_csv(plan.table, out); });
  folder.write("summary.json",
               [&](std::ostream& out) { out << summary_json(plan.summary).dump(2) << "\n"; });
  folder.write("tracking.csv", [&](std::ostream& out) { write_tracking_csv(result, out); });
  folder.write("metrics.json",
               [&](std::ostream& out) { out << metrics_json(result).dump(2) << "\n"; });
  folder.write("report.html", [&](std::ostream& out) { out << report_html(plan, &result); });
}

void write_simulation(const Plan& plan, const SimulationResult& result,
                      const std::filesystem::path& directory) {
  OutputFolder folder(directory);
  write_simulation(plan, result, folder);
  folder.commit();
}

LeverScript load_lever_script(const std::filesystem::path& file) {
  std::ifstream in(file);
  if (!in) throw ProgramError(fmt::format("{}: cannot read the lever script", file.string()));
  constexpr std::array<std::string_view, 4> columns{"t", "boom", "arm", "bucket"};
  detail::CsvReader reader(in);
  std::vector<std::string> fields;
  reader.next(fields);
  if (!std::equal(fields.begin(), fields.end(), columns.begin(), columns.end())) {
    throw ProgramError(fmt::format("{}:1: the header must be t,boom,arm,bucket, got '{}'",
                                   file.string(), fmt::join(fields, ",")));
  }
  LeverScript script;
  while (reader.next(fields)) {
    const int row = reader.line();
    if (fields.empty()) continue;
    std::array<double, 4> values{};
    for (std::size_t c = 0; c < values.size(); ++c) {
      if (c >= fields.size()) {
        throw ProgramError(
            fmt::format("{}:{}: column {} is missing", file.string(), row, columns[c]));
      }
      const std::optional<double> value = reader.number(fields[c]);
      if (!value) {
        throw ProgramError(fmt::format("{}:{}: column {}: '{}' is not a number", file.string(), row,
                                       columns[c], fields[c]));
      }
      values[c] = *value;
    }
    const Vec3 levers(values[1], values[2], values[3]);
    if (const auto fault = lever_row_fault(script, values[0], levers)) {
      if (fault->what == LeverRowFault::What::LeverOutside) {
        throw ProgramError(fmt::format("{}:{}: column {}: lever {} is outside [-1, 1]",
                                       file.string(), row, name(fault->drive), fault->value));
      }
      throw ProgramError(fmt::format("{}:{}: column t: {} s does not come after {} s",
                                     file.string(), row, fault->value, fault->previous));
    }
    script.times.push_back(values[0]);
    script.levers.push_back(levers);
  }
  if (script.times.size() < min_lever_rows) {
    throw ProgramError(fmt::format("{}: a lever script needs at least two rows", file.string()));
  }
  return script;
}

}  // namespace exmo
