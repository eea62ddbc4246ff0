#include "server.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <functional>
#include <map>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string_view>
#include <thread>
#include <vector>

#include "errors.hpp"
#include "exmo/exmo.hpp"
#include "queries.hpp"

// After Eigen (through the exmo headers): httplib brings <resolv.h>, whose _res macro breaks Eigen.
#include <httplib.h>

// The front end, built by Vite and embedded at build time by cmake/embed.cmake (cmake/web.cmake).
namespace exmo::web_assets {
std::string_view index_html();
std::string_view app_js();
std::string_view app_css();
}  // namespace exmo::web_assets

namespace exmo::app {
namespace {

using nlohmann::json;

//! How many fixture poses a plan's answer carries for the animation, evenly spaced in time.
constexpr std::size_t animation_frames{400};

//! An answer other than 200 that no input error gives, with its message and, when the input is at
//! fault, its kind (the sample cap: Limit).
struct HttpError : std::runtime_error {
  HttpError(int status, const std::string& message, std::optional<ErrorKind> kind = std::nullopt)
      : std::runtime_error(message), status(status), kind(kind) {}
  int status;
  std::optional<ErrorKind> kind;
};

//! Every error answer: {"error": {message, kind, key, line}}; kind null when the input is not at
//! fault (an unknown route, exmo's own error), key null when no key is named, line null when the
//! line is not known.
json error_json(const std::string& message, std::optional<ErrorKind> kind = std::nullopt,
                const ErrorContext& context = {}) {
  const auto or_null = [](bool present, json value) { return present ? value : json(nullptr); };
  return {{"error",
           {{"message", message},
            {"kind", or_null(kind.has_value(), kind ? json(std::string(name(*kind))) : json())},
            {"key", or_null(!context.key.empty(), context.key)},
            {"line", or_null(context.line > 0, context.line)}}}};
}

//! The kind of an error answer httplib gives before a handler runs: a body over the limit (413),
//! a request that cannot be read (400); none for an unknown route (404).
std::optional<ErrorKind> transport_fault(int status) {
  if (status == 413) return ErrorKind::Limit;
  if (status == 400) return ErrorKind::Syntax;
  return std::nullopt;
}

//! A field of the request at fault: its key path from the body's root (`levers.t[2]`).
[[noreturn]] void fail(ErrorKind kind, std::string key, const std::string& message) {
  throw UsageError(message, ErrorContext::at_key(std::move(key)), kind);
}

//! Runs `call`, and gives an exmo::Error it throws the key path it has in the request: `key` when
//! the library named none (a query's input), or its own key under `prefix` (a program's keys under
//! `program`).
template <class Call>
auto keyed(std::string_view key, std::string_view prefix, Call&& call) -> decltype(call()) {
  try {
    return call();
  } catch (const Error& error) {
    ErrorContext context = error.context();
    if (context.key.empty()) {
      context.key = std::string(key);
    } else if (!prefix.empty()) {
      context.key = fmt::format("{}.{}", prefix, context.key);
    }
    if (context.key == error.key()) throw;
    throw Error(error.kind(), error.what(), std::move(context));
  }
}
//! The library's errors for an input that is one field of the request.
template <class Call>
auto at_field(std::string_view key, Call&& call) -> decltype(call()) {
  return keyed(key, {}, std::forward<Call>(call));
}
//! The library's errors for the request's program: its keys under `program`.
template <class Call>
auto in_program(Call&& call) -> decltype(call()) {
  return keyed({}, "program", std::forward<Call>(call));
}

double rounded(double value, int digits) {
  const double scale = std::pow(10.0, digits);
  return std::round(value * scale) / scale;
}

json point_json(const Vec2& point) { return {rounded(point.x(), 5), rounded(point.y(), 5)}; }

//! Every pin of the fixture, for the desk to draw the bodies, cylinders and linkage.
json fixture_json(const FixturePoints& p) {
  return {{"boom_foot", point_json(p.boom_foot)},
          {"arm_pin", point_json(p.arm_pin)},
          {"bucket_pin", point_json(p.bucket_pin)},
          {"tip", point_json(p.tip)},
          {"boom_cylinder_base", point_json(p.boom_cylinder_base)},
          {"boom_cylinder_rod", point_json(p.boom_cylinder_rod)},
          {"arm_cylinder_base", point_json(p.arm_cylinder_base)},
          {"arm_cylinder_rod", point_json(p.arm_cylinder_rod)},
          {"bucket_cylinder_base", point_json(p.bucket_cylinder_base)},
          {"rocker_pivot", point_json(p.rocker_pivot)},
          {"rod_eye", point_json(p.rod_eye)},
          {"link_pin", point_json(p.link_pin)}};
}

json fixture_at(const Kinematics& kinematics, const Vec3& joints) {
  FixturePoints points;
  const auto result = kinematics.fixture_points(joints, points);
  if (!result.ok()) throw UsageError(describe(result));
  return fixture_json(points);
}

//! The shaded workspace: its grid and the runs of reached cells, [row, first column, last column].
json workspace_json(const Kinematics& kinematics) {
  const WorkspaceGrid grid = rasterize_workspace(kinematics);
  json runs = json::array();
  for (const WorkspaceRun& run : grid.runs) runs.push_back({run.row, run.first, run.last});
  return {{"cell", grid.cell}, {"x0", grid.x0}, {"y0", grid.y0}, {"runs", runs}};
}

json parse_body(const httplib::Request& request) {
  json body;
  try {
    body = json::parse(request.body);
  } catch (const json::parse_error& error) {
    throw UsageError(fmt::format("request body: malformed JSON: {}", error.what()), {},
                     ErrorKind::Syntax);
  }
  if (!body.is_object()) {
    throw UsageError("request body: expected a JSON object", {}, ErrorKind::Syntax);
  }
  return body;
}

//! The body's keys (or the keys of its map at `prefix`) must all be known, and the required ones
//! present, as in the files.
void expect_keys(const json& body, std::initializer_list<std::string_view> required,
                 std::initializer_list<std::string_view> optional, std::string_view prefix = {}) {
  const auto path = [&](std::string_view key) {
    return prefix.empty() ? std::string(key) : fmt::format("{}.{}", prefix, key);
  };
  std::string known;
  for (const auto list : {required, optional}) {
    for (const auto key : list) known += (known.empty() ? "" : ", ") + std::string(key);
  }
  for (const auto& [key, value] : body.items()) {
    const auto listed = [&](std::initializer_list<std::string_view> list) {
      return std::find(list.begin(), list.end(), key) != list.end();
    };
    if (!listed(required) && !listed(optional)) {
      fail(ErrorKind::Key, path(key),
           fmt::format("{}: unknown key (expected one of: {})", key, known));
    }
  }
  for (const auto key : required) {
    if (!body.contains(key)) {
      fail(ErrorKind::Key, path(key), fmt::format("{}: missing required key", key));
    }
  }
}

//! A number in SI, or a string with a unit ("2650 mm"), as in the files.
double quantity(const json& value, const std::string& key, Dimension dimension) {
  if (value.is_number()) {
    const double number = value.get<double>();
    if (!std::isfinite(number)) fail(ErrorKind::Value, key, key + ": not a finite number");
    return number;
  }
  if (value.is_string()) {
    try {
      return parse_quantity(value.get<std::string>(), dimension);
    } catch (const std::invalid_argument& error) {
      fail(ErrorKind::Value, key, fmt::format("{}: {}", key, error.what()));
    }
  }
  fail(ErrorKind::Key, key,
       fmt::format("{}: expected {}, got {}", key, describe(dimension),
                   std::string(value.type_name())));
}

std::vector<double> quantities(const json& value, const std::string& key, std::size_t count,
                               Dimension dimension) {
  if (!value.is_array() || value.size() != count) {
    fail(ErrorKind::Key, key,
         fmt::format("{}: expected a list of {} values, each {}", key, count, describe(dimension)));
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < count; ++i) {
    out.push_back(quantity(value[i], fmt::format("{}[{}]", key, i), dimension));
  }
  return out;
}

Vec3 triple(const json& value, const std::string& key, Dimension dimension) {
  const auto values = quantities(value, key, 3, dimension);
  return {values[0], values[1], values[2]};
}

//! The machine a request names: a preset, never a file (a request must not make the server read
//! files of its choosing).
//! `key` is its key path, `label` how the message names it.
std::string preset_name(const json& value, const std::string& key, const std::string& label) {
  if (!value.is_string())
    fail(ErrorKind::Key, key, fmt::format("{}: expected a preset name", label));
  const std::string name = value.get<std::string>();
  if (names_a_file(name)) {
    fail(ErrorKind::Unsupported, key,
         fmt::format("{}: '{}' names a file; the server plans on presets only ({})", label, name,
                     fmt::join(preset_names(), ", ")));
  }
  return name;
}

Kinematics machine_of(const json& body) {
  if (!body.contains("machine")) return Kinematics(load_machine("exact"));
  const std::string name = preset_name(body["machine"], "machine", "machine");
  return at_field("machine", [&] { return Kinematics(load_machine(name)); });
}

json with_fixture(json pose, const Kinematics& kinematics) {
  const Vec3 joints(pose["joints"][0].get<double>(), pose["joints"][1].get<double>(),
                    pose["joints"][2].get<double>());
  pose["fixture"] = fixture_at(kinematics, joints);
  return pose;
}

json forward(const httplib::Request& request) {
  const json body = parse_body(request);
  expect_keys(body, {}, {"machine", "cylinders", "joints"});
  if (body.contains("cylinders") == body.contains("joints")) {
    fail(ErrorKind::Key, "cylinders",
         "give exactly one of cylinders [b, a, k] or joints [b, a, k]");
  }
  const Kinematics kinematics = machine_of(body);
  if (body.contains("cylinders")) {
    const Vec3 lengths = triple(body["cylinders"], "cylinders", Dimension::Length);
    return with_fixture(
        at_field("cylinders",
                 [&] { return forward_from_cylinders(kinematics, lengths, "cylinders"); }),
        kinematics);
  }
  const Vec3 joints = triple(body["joints"], "joints", Dimension::Angle);
  return with_fixture(
      at_field("joints", [&] { return forward_from_joints(kinematics, joints, "joints"); }),
      kinematics);
}

json inverse_kinematics(const httplib::Request& request) {
  const json body = parse_body(request);
  expect_keys(body, {"tip", "bucket_angle"}, {"machine"});
  const Kinematics kinematics = machine_of(body);
  const auto tip = quantities(body["tip"], "tip", 2, Dimension::Length);
  const double phi = quantity(body["bucket_angle"], "bucket_angle", Dimension::Angle);
  const std::string input =
      fmt::format("tip {}, bucket_angle {}", body["tip"].dump(), body["bucket_angle"].dump());
  return with_fixture(at_field("tip",
                               [&] {
                                 return inverse(kinematics, ToolPose{tip[0], tip[1], phi}, input);
                               }),
                      kinematics);
}

json reach(const httplib::Request& request) {
  const json body = parse_body(request);
  expect_keys(body, {"tip"}, {"machine"});
  const Kinematics kinematics = machine_of(body);
  const auto tip = quantities(body["tip"], "tip", 2, Dimension::Length);
  json intervals = json::array();
  for (const AngleInterval& interval : kinematics.bucket_angle_intervals(tip[0], tip[1])) {
    intervals.push_back({interval.low, interval.high});
  }
  return {{"tip", {tip[0], tip[1]}}, {"bucket_angles", intervals}};
}

//! The longest lever script a teach request may give, s.
constexpr double max_teach_seconds{600.0};

//! `exmo teach` at the desk: the operator's lever positions (valve commands in [−1, 1], + extends,
//! linear between rows) drive the simulated valves from `start`; the sensors' readings every
//! 10 ms are the recording a teach-in program reproduces.
json teach(const httplib::Request& request) {
  const json body = parse_body(request);
  expect_keys(body, {"levers"}, {"machine", "start"});
  const Kinematics kinematics = machine_of(body);
  const Machine& machine = kinematics.machine();
  PlantParameters plant = plant_parameters(machine);
  // The sensors read without noise (still quantized to their resolution): teach-in estimates the
  // speed at a recording's ends by one-sided differences, which turn noise at rest into a start
  // or stop faster than the acceleration limits allow.
  plant.sensor_noise = 0.0;
  const Vec3 start = body.contains("start")
                         ? triple(body["start"], "start", Dimension::Length)
                         : Vec3((machine.min_lengths() + machine.max_lengths()) / 2.0);
  Vec3 joints;
  if (const auto result = kinematics.joints_from_cylinders(start, joints); !result.ok()) {
    fail(ErrorKind::Value, "start", "start: " + describe(result));
  }
  const json& levers = body["levers"];
  if (!levers.is_object()) {
    fail(ErrorKind::Key, "levers",
         "levers: expected {t: [...], boom: [...], arm: [...], bucket: [...]}");
  }
  expect_keys(levers, {"t", "boom", "arm", "bucket"}, {}, "levers");
  const std::size_t rows = levers["t"].is_array() ? levers["t"].size() : 0;
  for (const char* column : {"t", "boom", "arm", "bucket"}) {
    if (!levers[column].is_array() || levers[column].size() != rows || rows < 2) {
      fail(ErrorKind::Key, fmt::format("levers.{}", column),
           fmt::format("levers.{}: expected a list of numbers as long as levers.t's, with at least "
                       "2 rows (t has {})",
                       column, rows));
    }
  }
  LeverScript script;
  for (std::size_t k = 0; k < rows; ++k) {
    const std::string time_key = fmt::format("levers.t[{}]", k);
    const double t = quantity(levers["t"][k], time_key, Dimension::Time);
    if (k == 0 ? t != 0.0 : !(t > script.times.back())) {
      fail(ErrorKind::Value, time_key,
           fmt::format(
               "{}: {} s {}", time_key, t,
               k == 0 ? "is not 0: the script starts at 0 s" : "is not after the previous row's"));
    }
    if (t > max_teach_seconds) {
      fail(ErrorKind::Value, time_key,
           fmt::format("{}: {} s is longer than the server records ({} s)", time_key, t,
                       max_teach_seconds));
    }
    Vec3 lever;
    for (const Drive drive : drives) {
      const std::string key = fmt::format("levers.{}[{}]", name(drive), k);
      lever[index(drive)] =
          quantity(levers[std::string(name(drive))][k], key, Dimension::Dimensionless);
      if (std::abs(lever[index(drive)]) > 1.0) {
        fail(ErrorKind::Value, key,
             fmt::format("{}: {} is outside [-1, 1]", key, lever[index(drive)]));
      }
    }
    script.times.push_back(t);
    script.levers.push_back(lever);
  }
  const Recording recording = record_manual(plant, script, start, Program{}.sample_time);
  json t = json::array(),
       columns = {{"boom", json::array()}, {"arm", json::array()}, {"bucket", json::array()}};
  json xs = json::array(), ys = json::array();
  for (std::size_t k = 0; k < recording.times.size(); ++k) {
    t.push_back(rounded(recording.times[k], 6));
    for (const Drive drive : drives) {
      columns[std::string(name(drive))].push_back(rounded(recording.positions[k][index(drive)], 6));
    }
    ToolPose pose;
    if (kinematics.tool_from_cylinders(recording.positions[k], joints, pose).ok()) {
      xs.push_back(rounded(pose.x, 5));
      ys.push_back(rounded(pose.y, 5));
    }
  }
  columns["t"] = t;
  return {{"recording", columns}, {"tool_path", json::array({xs, ys})}};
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
  if (value.contains("recording") && value["recording"].is_string()) {
    fail(ErrorKind::Unsupported, "program.recording",
         "program: recording: the server reads no files; give the recording inline, as "
         "{t: [...], boom: [...], arm: [...], bucket: [...]}");
  }
  return in_program(
      [&] { return parse_program_file(value.dump(), std::filesystem::path(), "program"); });
}

std::string csv_text(const SetPointTable& table) {
  std::ostringstream out;
  write_csv(table, out);
  return out.str();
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

//! The closed loop's runs against time, per drive: set point, actual length and controller output
//! (tracking.csv's columns), and the actual tool path, at most max_path_points of it.
json simulation_series(const SimulationResult& result) {
  constexpr std::size_t max_path_points{2000};
  json t = json::array(), set = json::object(), actual = json::object(), command = json::object();
  for (const Drive drive : drives) {
    const std::string key(name(drive));
    set[key] = json::array();
    actual[key] = json::array();
    command[key] = json::array();
  }
  for (const TrackingSample& sample : result.samples) {
    t.push_back(rounded(sample.t, 6));
    for (const Drive drive : drives) {
      const std::string key(name(drive));
      set[key].push_back(rounded(sample.set_point[index(drive)], 7));
      actual[key].push_back(rounded(sample.actual[index(drive)], 7));
      command[key].push_back(rounded(sample.command[index(drive)], 5));
    }
  }
  json xs = json::array(), ys = json::array();
  const std::size_t stride =
      std::max<std::size_t>(1, (result.samples.size() + max_path_points - 1) / max_path_points);
  for (std::size_t k = 0; k < result.samples.size(); k += stride) {
    xs.push_back(rounded(result.samples[k].tool.x, 5));
    ys.push_back(rounded(result.samples[k].tool.y, 5));
  }
  return {{"t", t},
          {"set_point", set},
          {"actual", actual},
          {"command", command},
          {"tool_path", json::array({xs, ys})}};
}

}  // namespace

struct Server::Impl {
  ServerOptions options;
  httplib::Server http;
  std::mutex run_mutex;  //!< orders run() and stop(), which may come from different threads
  bool run_started{false};
  bool stop_requested{false};
  std::atomic<bool> run_finished{false};
  std::mutex machines_mutex;
  std::map<std::string, std::string> machine_answers;  //!< GET /api/machines/{name}, by name

  explicit Impl(ServerOptions chosen) : options(std::move(chosen)) {
    http.new_task_queue = [threads = options.worker_threads] {
      return new httplib::ThreadPool(static_cast<std::size_t>(threads));
    };
    // SO_REUSEADDR only: a restart may bind while old connections linger, but a second server on
    // the same port fails (httplib's default, SO_REUSEPORT, would let both listen and share it).
    http.set_socket_options([](socket_t socket) {
      const int yes = 1;
      setsockopt(socket, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof(yes));
    });
    http.set_payload_max_length(options.max_body_bytes);
    const auto seconds = static_cast<time_t>(options.socket_timeout.count());
    http.set_read_timeout(seconds, 0);
    http.set_write_timeout(seconds, 0);
    http.set_keep_alive_timeout(seconds);
    http.set_error_handler([this](const httplib::Request& request, httplib::Response& response) {
      if (!response.body.empty()) return;
      std::string message;
      if (response.status == 404) {
        message = fmt::format("no such resource: {} {}", request.method, request.path);
      } else if (response.status == 413) {
        message = fmt::format("request body: larger than the server's limit of {} bytes",
                              options.max_body_bytes);
      } else if (response.status == 400) {
        message = fmt::format(
            "{} {}: the request could not be read (malformed, or not complete within {} s)",
            request.method, request.path, options.socket_timeout.count());
      } else {
        message =
            fmt::format("{} {}: HTTP status {}", request.method, request.path, response.status);
      }
      response.set_content(error_json(message, transport_fault(response.status)).dump(),
                           "application/json");
    });
    serve_front_end();
    http.Get("/api/machines", [](const httplib::Request&, httplib::Response& response) {
      answer(response, [] { return json(preset_names()).dump(); });
    });
    http.Get("/api/schema", [](const httplib::Request&, httplib::Response& response) {
      static const std::string schema = vocabulary_json().dump();
      answer(response, [] { return schema; });
    });
    http.Get(R"(/api/machines/([^/]+))",
             [this](const httplib::Request& request, httplib::Response& response) {
               answer(response, [&] { return machine_answer(request.matches[1]); });
             });
    post("/api/fk", forward);
    post("/api/ik", inverse_kinematics);
    post("/api/reach", reach);
    post("/api/teach", teach);
    post("/api/plan", [this](const httplib::Request& request) { return plan_answer(request); });
    post("/api/simulate",
         [this](const httplib::Request& request) { return simulate_answer(request); });
  }

  void serve_front_end() {
    const auto asset = [this](const char* path, std::string_view content, const char* type) {
      http.Get(path, [content, type](const httplib::Request&, httplib::Response& response) {
        response.set_header("Cache-Control", "no-cache");
        response.set_header("X-Content-Type-Options", "nosniff");
        response.set_content(content.data(), content.size(), type);
      });
    };
    asset("/", web_assets::index_html(), "text/html; charset=utf-8");
    asset("/index.html", web_assets::index_html(), "text/html; charset=utf-8");
    asset("/app.js", web_assets::app_js(), "text/javascript; charset=utf-8");
    asset("/app.css", web_assets::app_css(), "text/css; charset=utf-8");
  }

  //! Runs `make` and answers with its JSON text, or with {error} and the status the error earns.
  static void answer(httplib::Response& response, const std::function<std::string()>& make) {
    int status = 200;
    std::string body;
    try {
      body = make();
    } catch (const HttpError& error) {
      status = error.status;
      body = error_json(error.what(), error.kind).dump();
    } catch (const std::exception& error) {
      const auto input = input_error(error);
      status = !input ? 500 : input->fault == InputFault::Infeasible ? 422 : 400;
      body = input ? error_json(input->message, input->kind, input->context).dump()
                   : error_json(fmt::format("internal error: {}", error.what())).dump();
    }
    response.status = status;
    response.set_content(body, "application/json");
  }

  void post(const char* path, std::function<json(const httplib::Request&)> handler) {
    http.Post(path, [handler = std::move(handler)](const httplib::Request& request,
                                                   httplib::Response& response) {
      answer(response, [&] { return handler(request).dump(); });
    });
  }

  std::string machine_answer(const std::string& name) {
    {
      const std::lock_guard lock(machines_mutex);
      if (const auto found = machine_answers.find(name); found != machine_answers.end()) {
        return found->second;
      }
    }
    const auto presets = preset_names();
    if (std::find(presets.begin(), presets.end(), name) == presets.end()) {
      throw HttpError(404,
                      fmt::format("machine '{}': no such preset (the presets: {})", name,
                                  fmt::join(presets, ", ")),
                      ErrorKind::Value);
    }
    const Kinematics kinematics(load_machine(name));
    json out = machine_json(kinematics);
    out["teeth_angle"] = kinematics.machine().teeth_angle;
    // The valves, for the desk to turn its levers into valve commands as the plant reads them;
    // absent when the machine cannot be simulated (no bores, say).
    try {
      const PlantParameters plant = plant_parameters(kinematics.machine());
      const auto list = [](const Vec3& v) { return json{v[0], v[1], v[2]}; };
      out["plant"] = {{"valve_flow", list(plant.valve_flow)},
                      {"extend_area", list(plant.extend_area)},
                      {"retract_area", list(plant.retract_area)},
                      {"valve_dead_band", plant.valve_dead_band}};
    } catch (const MachineError&) {
    }
    out["workspace"] = workspace_json(kinematics);
    const Vec3 middle = 0.5 * (kinematics.min_joints() + kinematics.max_joints());
    out["fixture"] = fixture_at(kinematics, middle);
    std::string text = out.dump();
    const std::lock_guard lock(machines_mutex);
    machine_answers.emplace(name, text);
    return text;
  }

  //! A plan or simulate request: the program read as a file is, and the plan of it.
  struct Planned {
    ProgramFile file;
    Plan plan;
  };

  Planned plan_request(const httplib::Request& request) {
    const json body = parse_body(request);
    expect_keys(body, {"program"}, {"current"});
    ProgramFile file = program_of(body["program"]);
    const Program& program = file.program;
    std::optional<Vec3> current;
    if (body.contains("current")) {
      current = triple(body["current"], "current",
                       program.space() == Space::Cylinders ? Dimension::Length : Dimension::Angle);
    }
    Plan result = in_program([&] { return plan(program, current); });
    require_answerable(result.table.rows.size(),
                       fmt::format("the plan has {} set points", result.table.rows.size()),
                       result.table.sample_time, "exmo plan");
    return {std::move(file), std::move(result)};
  }

  //! Refuses an answer of more than max_samples rows, which the CLI writes to files instead.
  void require_answerable(std::size_t rows, const std::string& what, double sample_time,
                          const char* command) const {
    if (rows <= options.max_samples) return;
    throw HttpError(422,
                    fmt::format("{}; the server answers with at most {} ({:g} s at {:g} ms): "
                                "run `{}` instead",
                                what, options.max_samples, options.max_samples * sample_time,
                                sample_time * 1e3, command),
                    ErrorKind::Limit);
  }

  static json plan_json(const Plan& result) {
    return {{"summary", summary_json(result.summary)},
            {"table", csv_text(result.table)},
            {"plot", report_data_json(result)},
            {"animation", animation_json(result)}};
  }

  json plan_answer(const httplib::Request& request) {
    return plan_json(plan_request(request).plan);
  }

  //! The plan, then the closed loop as `exmo simulate` runs it: metrics.json, tracking.csv, and
  //! the runs to plot over the set points.
  json simulate_answer(const httplib::Request& request) {
    const Planned planned = plan_request(request);
    SimulationResult result;
    try {
      result = in_program([&] {
        return simulate_program(planned.file.program, planned.plan, planned.file.simulation);
      });
    } catch (const std::invalid_argument& error) {
      fail(ErrorKind::Value, "program", fmt::format("program: {}", error.what()));
    }
    require_answerable(result.samples.size(),
                       fmt::format("the simulation has {} samples", result.samples.size()),
                       result.sample_time, "exmo simulate");
    json out = plan_json(planned.plan);
    out["metrics"] = metrics_json(result);
    std::ostringstream tracking;
    write_tracking_csv(result, tracking);
    out["tracking"] = tracking.str();
    out["simulation"] = simulation_series(result);
    return out;
  }
};

Server::Server(ServerOptions options) : impl_(std::make_unique<Impl>(std::move(options))) {}
Server::~Server() = default;

int Server::bind() {
  const auto& options = impl_->options;
  const int port = options.port == 0 ? impl_->http.bind_to_any_port(options.host)
                   : impl_->http.bind_to_port(options.host, options.port) ? options.port
                                                                          : -1;
  if (port <= 0) {
    throw UsageError(fmt::format("--host {} --port {}: cannot listen there (the port is in use, or "
                                 "the address is not this machine's)",
                                 options.host, options.port),
                     ErrorContext::at_key("--port"));
  }
  return port;
}

void Server::run() {
  {
    const std::lock_guard lock(impl_->run_mutex);
    if (impl_->stop_requested) return;
    impl_->run_started = true;
  }
  impl_->http.listen_after_bind();
  impl_->run_finished = true;
}

void Server::stop() {
  {
    const std::lock_guard lock(impl_->run_mutex);
    impl_->stop_requested = true;
    if (!impl_->run_started) return;
  }
  // httplib forgets a stop that comes before its loop runs: wait for the loop (or its end).
  while (!impl_->http.is_running() && !impl_->run_finished) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  impl_->http.stop();
}

}  // namespace exmo::app
