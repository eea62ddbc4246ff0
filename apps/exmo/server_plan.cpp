#include <fmt/format.h>

#include <algorithm>
#include <filesystem>
#include <optional>
#include <ostream>
#include <vector>

#include "server_request.hpp"
#include "server_routes.hpp"

namespace exmo::app {

using nlohmann::json;

namespace {

//! How many fixture poses a plan's answer carries for the animation, evenly spaced in time.
constexpr std::size_t animation_frames{400};
//! How many instants a JSON answer's charts carry, at most, evenly spaced with the last one: the
//! desk draws no more than a screen's width, and so an answer's size is bounded before it is
//! built, whatever the plan's length. The full tables are streamed as CSV (plan_table_csv).
constexpr std::size_t display_points{2000};

//! Every stride-th of `count` indices, and the last: at most display_points of them.
std::vector<std::size_t> shown_indices(std::size_t count) {
  std::vector<std::size_t> shown;
  if (count == 0) return shown;
  const std::size_t stride = (count + display_points - 2) / (display_points - 1);
  for (std::size_t k = 0; k < count - 1; k += std::max<std::size_t>(1, stride)) shown.push_back(k);
  shown.push_back(count - 1);
  return shown;
}

//! A program given in a request, checked for what only the server forbids, then read by the
//! library exactly as a file would be.
ProgramFile program_of(const json& value) {
  if (!value.is_object()) {
    fail(ErrorKind::Key, "program", "program: expected a map of keys, as in a program file");
  }
  if (value.contains("machine")) {
    preset_name(value["machine"], "program.machine", "program: machine");
  }
  // The library reads a recording that is not a map as a file name (`true` as ./true, `123` as
  // ./123): the server takes the inline form only, checked here before the library sees it.
  if (value.contains("recording") && !value["recording"].is_object()) {
    const json& recording = value["recording"];
    fail(recording.is_string() ? ErrorKind::Unsupported : ErrorKind::Key, "program.recording",
         fmt::format("program: recording: {}; give the recording inline, as "
                     "{{t: [...], boom: [...], arm: [...], bucket: [...]}}",
                     recording.is_string() ? "the server reads no files"
                                           : fmt::format("expected a map of columns, got {}",
                                                         std::string(recording.type_name()))));
  }
  return in_program(
      [&] { return parse_program_file(value.dump(), std::filesystem::path(), "program"); });
}

//! The fixture at up to `animation_frames` instants, evenly spaced, with the last sample.
json animation_json(const Plan& plan) {
  const Kinematics kinematics(plan.machine);
  const auto& rows = plan.table.rows;
  json times = json::array(), poses = json::array();
  if (rows.empty()) return {{"t", times}, {"fixture", poses}};
  const std::size_t stride = std::max<std::size_t>(1, rows.size() / animation_frames);
  for (std::size_t k = 0;; k = std::min(k + stride, rows.size() - 1)) {
    times.push_back(rounded(rows[k].t, 6));
    poses.push_back(fixture_at(kinematics, rows[k].joints));
    if (k == rows.size() - 1) break;
  }
  return {{"t", times}, {"fixture", poses}};
}

//! The closed loop's runs against time, per drive, at display_points instants at most: set point,
//! actual length and controller output (tracking.csv's columns), and the actual tool path.
json simulation_series(const SimulationResult& result) {
  json t = json::array(), set = json::object(), actual = json::object(), command = json::object();
  for (const Drive drive : drives) {
    const std::string key(name(drive));
    set[key] = json::array();
    actual[key] = json::array();
    command[key] = json::array();
  }
  json xs = json::array(), ys = json::array();
  for (const std::size_t k : shown_indices(result.samples.size())) {
    const TrackingSample& sample = result.samples[k];
    t.push_back(rounded(sample.t, 6));
    for (const Drive drive : drives) {
      const std::string key(name(drive));
      set[key].push_back(rounded(sample.set_point[index(drive)], 7));
      actual[key].push_back(rounded(sample.actual[index(drive)], 7));
      command[key].push_back(rounded(sample.command[index(drive)], 5));
    }
    xs.push_back(rounded(sample.tool.x, 5));
    ys.push_back(rounded(sample.tool.y, 5));
  }
  return {{"t", t},
          {"set_point", set},
          {"actual", actual},
          {"command", command},
          {"tool_path", json::array({xs, ys})}};
}

//! Refuses an answer of more than max_samples rows, which the CLI writes to files instead.
void require_answerable(std::size_t max_samples, std::size_t rows, const std::string& what,
                        double sample_time, const char* command) {
  if (rows <= max_samples) return;
  throw HttpError(
      422,
      fmt::format("{}; the server answers with at most {} ({:g} s at {:g} ms): "
                  "run `{}` instead",
                  what, max_samples, max_samples * sample_time, sample_time * 1e3, command),
      ErrorKind::Limit);
}

//! A plan or simulate request: the program read as a file is, and the plan of it.
struct Planned {
  ProgramFile file;
  Plan plan;
};

Planned plan_request(const json& body, std::size_t max_samples) {
  expect_keys(body, {"program"}, {"current"});
  ProgramFile file = program_of(body["program"]);
  Program& program = file.program;
  // The planners refuse a longer table before they build it.
  program.max_table_rows = static_cast<double>(max_samples);
  std::optional<Vec3> current;
  if (body.contains("current")) {
    current = triple(body["current"], "current",
                     program.space() == Space::Cylinders ? Dimension::Length : Dimension::Angle);
  }
  Plan result = in_program([&] {
    try {
      return plan(program, current);
    } catch (const PlanError& error) {
      const ErrorContext& context = error.context();
      if (context.value && context.limit == program.max_table_rows) {
        require_answerable(max_samples, static_cast<std::size_t>(*context.value),
                           fmt::format("the plan would have {:.0f} set points", *context.value),
                           program.sample_time, "exmo plan");
      }
      throw;
    }
  });
  require_answerable(max_samples, result.table.rows.size(),
                     fmt::format("the plan has {} set points", result.table.rows.size()),
                     result.table.sample_time, "exmo plan");
  return {std::move(file), std::move(result)};
}

//! The plan for the desk: its charts at display_points instants at most, the animation, the
//! summary of the whole. The table itself is offered as setpoints.csv (plan_table_csv).
json plan_json(const Plan& result) {
  Plan shown{{result.table.space, result.table.drives, result.table.sample_time, {}},
             result.summary,
             result.machine,
             result.marks,
             result.fences};
  for (const std::size_t k : shown_indices(result.table.rows.size())) {
    shown.table.rows.push_back(result.table.rows[k]);
  }
  return {{"summary", summary_json(result.summary)},
          {"plot", report_data_json(shown)},
          {"animation", animation_json(result)}};
}

//! The closed loop as `exmo simulate` runs it.
SimulationResult simulation_of(const Planned& planned, std::size_t max_samples) {
  SimulationResult result;
  try {
    result = in_program([&] {
      return simulate_program(planned.file.program, planned.plan, planned.file.simulation);
    });
  } catch (const std::invalid_argument& error) {
    fail(ErrorKind::Value, "program", fmt::format("program: {}", error.what()));
  }
  require_answerable(max_samples, result.samples.size(),
                     fmt::format("the simulation has {} samples", result.samples.size()),
                     result.sample_time, "exmo simulate");
  return result;
}

}  // namespace

json plan_answer(const json& body, std::size_t max_samples) {
  return plan_json(plan_request(body, max_samples).plan);
}

void plan_table_csv(const json& body, std::size_t max_samples, std::ostream& out) {
  write_csv(plan_request(body, max_samples).plan.table, out);
}

void simulate_tracking_csv(const json& body, std::size_t max_samples, std::ostream& out) {
  write_tracking_csv(simulation_of(plan_request(body, max_samples), max_samples), out);
}

//! The plan, then the closed loop as `exmo simulate` runs it: metrics.json, and the runs to plot
//! over the set points (tracking.csv is simulate_tracking_csv's).
json simulate_answer(const json& body, std::size_t max_samples) {
  const Planned planned = plan_request(body, max_samples);
  const SimulationResult result = simulation_of(planned, max_samples);
  json out = plan_json(planned.plan);
  out["metrics"] = metrics_json(result);
  // As `exmo simulate`'s exit code 3: the run ended in a stop.
  out["stopped"] = result.metrics.stop_time.has_value();
  out["simulation"] = simulation_series(result);
  return out;
}

}  // namespace exmo::app
