#include <fmt/format.h>

#include <cmath>

#include "server_request.hpp"
#include "server_routes.hpp"

namespace exmo::app {

using nlohmann::json;

namespace {

//! The longest lever script a teach request may give, s.
constexpr double max_teach_seconds{600.0};

}  // namespace

//! `exmo teach` at the desk: the operator's lever positions (valve commands in [−1, 1], + extends,
//! linear between rows) drive the simulated valves from `start`; the sensors' readings every
//! 10 ms are the recording a teach-in program reproduces.
json teach_answer(const json& body) {
  expect_keys(body, {"levers"}, {"machine", "start"});
  const Kinematics kinematics = machine_of(body);
  const Machine& machine = kinematics.machine();
  const PlantParameters plant = recording_plant(machine);
  const Vec3 start = body.contains("start") ? triple(body["start"], "start", Dimension::Length)
                                            : mid_stroke(machine);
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
    if (!levers[column].is_array() || levers[column].size() != rows || rows < min_lever_rows) {
      fail(ErrorKind::Key, fmt::format("levers.{}", column),
           fmt::format("levers.{}: expected a list of numbers as long as levers.t's, with at least "
                       "{} rows (t has {})",
                       column, min_lever_rows, rows));
    }
  }
  const auto lever_key = [](Drive drive, std::size_t k) {
    return fmt::format("levers.{}[{}]", name(drive), k);
  };
  LeverScript script;
  for (std::size_t k = 0; k < rows; ++k) {
    const std::string time_key = fmt::format("levers.t[{}]", k);
    const double t = quantity(levers["t"][k], time_key, Dimension::Time);
    if (k == 0 && t != 0.0) {
      fail(ErrorKind::Value, time_key,
           fmt::format("{}: {} s is not 0: the script starts at 0 s", time_key, t));
    }
    Vec3 lever;
    for (const Drive drive : drives) {
      lever[index(drive)] = quantity(levers[std::string(name(drive))][k], lever_key(drive, k),
                                     Dimension::Dimensionless);
    }
    if (const auto fault = lever_row_fault(script, t, lever)) {
      if (fault->what == LeverRowFault::What::TimeNotAfter) {
        fail(ErrorKind::Value, time_key,
             fmt::format("{}: {} s is not after the previous row's", time_key, t));
      }
      const std::string key = lever_key(fault->drive, k);
      fail(ErrorKind::Value, key, fmt::format("{}: {} is outside [-1, 1]", key, fault->value));
    }
    if (t > max_teach_seconds) {
      fail(ErrorKind::Value, time_key,
           fmt::format("{}: {} s is longer than the server records ({} s)", time_key, t,
                       max_teach_seconds));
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

}  // namespace exmo::app
