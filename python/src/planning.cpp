// exmo.plan and exmo.simulate: a program (JSON text from a dict, or a file) read by io's strict
// reader, planned by its method and simulated as `exmo simulate` runs it, with the GIL released;
// the results as the columns of setpoints.csv and tracking.csv, and summary.json and
// metrics.json as their JSON text.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "binding.hpp"
#include "exmo/exmo.hpp"

namespace exmo::python {
namespace {

//! A program as the Python side hands it over: JSON text (from a dict) or a file's path.
struct Source {
  std::string text_or_path;
  bool is_text{false};
  std::string base_directory;  //!< where a text's `machine` path is relative to
};

//! The file name a dict's program is read under, as errors name it.
const std::string dict_origin = "program";

ProgramFile load(const Source& source) {
  if (source.is_text) {
    return parse_program_file(source.text_or_path, source.base_directory, dict_origin);
  }
  return load_program_file(source.text_or_path);
}

//! An error's message without the "file:line: " its reader put first: the lines of a text the
//! binding made from Python values (a dict's JSON, a fault's) mean nothing to the user.
std::string without_line(const Error& error) {
  const ErrorContext& context = error.context();
  const std::string message = error.what();
  const std::string prefix = context.file + ":" + std::to_string(context.line) + ": ";
  if (context.line > 0 && message.rfind(prefix, 0) == 0) return message.substr(prefix.size());
  return message;
}

//! Runs `step` (reading, planning or simulating `source`) with the GIL released. An error in a
//! dict's program is placed by its key path ("program: points[2].x: …"), not by a line of the
//! JSON text it was handed over as.
template <typename Step>
auto run_released(const Source& source, const Step& step) {
  try {
    py::gil_scoped_release release;
    return step();
  } catch (const Error& error) {
    const ErrorContext& context = error.context();
    // (A machine file the dict names keeps its own file and line.)
    if (!source.is_text || context.line == 0 || context.file != dict_origin) throw;
    ErrorContext place = context;
    place.line = 0;
    throw Error(error.kind(), context.file + ": " + without_line(error), place);
  }
}

//! A program file (its OSError if it cannot be opened, as Python's open() raises it) or a dict.
ProgramFile read_program(const Source& source) {
  if (!source.is_text) require_readable(source.text_or_path);
  return run_released(source, [&] { return load(source); });
}

//! `current`: three numbers in the program's space (SI) or quantities with units ("1.2 m").
std::optional<Vec3> current_of(const Program& program, const py::object& current) {
  if (current.is_none()) return std::nullopt;
  const Dimension dimension =
      program.space() == Space::Cylinders ? Dimension::Length : Dimension::Angle;
  std::vector<py::object> items;
  try {
    for (const auto item : current) items.push_back(py::reinterpret_borrow<py::object>(item));
  } catch (const py::error_already_set&) {
    argument_error("current", "expected three values b, a, k");
  }
  if (items.size() != 3) argument_error("current", "expected three values b, a, k");
  Vec3 values;
  for (int i = 0; i < 3; ++i) {
    if (py::isinstance<py::str>(items[i])) {
      try {
        values[i] = parse_quantity(items[i].cast<std::string>(), dimension);
      } catch (const std::invalid_argument& error) {
        argument_error("current", error.what());
      }
    } else {
      try {
        values[i] = items[i].cast<double>();
      } catch (const py::cast_error&) {
        argument_error("current", "expected numbers or quantities with units");
      }
    }
  }
  return values;
}

//! Named columns of `rows` doubles each, filled row by row in place.
class Columns {
 public:
  Columns(const std::vector<std::string>& names, std::size_t rows) : names_(names) {
    for (std::size_t c = 0; c < names.size(); ++c) {
      arrays_.emplace_back(static_cast<py::ssize_t>(rows));
      data_.push_back(arrays_.back().mutable_data());
    }
  }
  //! Row `i` of columns `first`, `first + 1`, … from `values`.
  template <typename... Values>
  std::size_t set(std::size_t i, std::size_t first, Values... values) {
    ((data_[first++][i] = values), ...);
    return first;
  }
  std::size_t set(std::size_t i, std::size_t first, const Vec3& v) {
    return set(i, first, v[0], v[1], v[2]);
  }
  std::size_t set(std::size_t i, std::size_t first, const ToolPose& p) {
    return set(i, first, p.x, p.y, p.phi);
  }
  py::dict dict() const {
    py::dict out;
    for (std::size_t c = 0; c < names_.size(); ++c) out[py::str(names_[c])] = arrays_[c];
    return out;
  }

 private:
  std::vector<std::string> names_;
  std::vector<py::array_t<double>> arrays_;
  std::vector<double*> data_;
};

//! setpoints.csv's columns, in its order, at full precision (plan_files.hpp's write_csv).
py::dict table_columns(const SetPointTable& table) {
  const bool cylinders = table.space == Space::Cylinders;
  const bool other_columns = table.drives == Space::Cylinders;
  std::vector<std::string> names = {"t",     "boom",     "arm",    "bucket", "boom_v",
                                    "arm_v", "bucket_v", "boom_a", "arm_a",  "bucket_a"};
  if (other_columns) {
    const std::vector<std::string> other =
        cylinders ? std::vector<std::string>{"boom_angle", "arm_angle", "bucket_angle"}
                  : std::vector<std::string>{"boom_length", "arm_length", "bucket_length"};
    names.insert(names.end(), other.begin(), other.end());
  }
  for (const char* name : {"x", "y", "phi", "cutting_angle", "pump_flow"}) names.push_back(name);
  Columns columns(names, table.rows.size());
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    const SetPoint& row = table.rows[i];
    std::size_t c = columns.set(i, 0, row.t);
    c = columns.set(i, c, row.q);
    c = columns.set(i, c, row.q_rate);
    c = columns.set(i, c, row.q_acceleration);
    if (other_columns) c = columns.set(i, c, cylinders ? row.joints : row.cylinders);
    c = columns.set(i, c, row.tool);
    columns.set(i, c, row.cutting_angle, row.pump_flow);
  }
  return columns.dict();
}

//! tracking.csv's columns, in its order (simulation_files.hpp's write_tracking_csv).
py::dict tracking_columns(const SimulationResult& result) {
  const std::vector<std::string> names = {
      "t",        "boom_set", "arm_set", "bucket_set", "boom", "arm", "bucket", "boom_u",   "arm_u",
      "bucket_u", "x_set",    "y_set",   "phi_set",    "x",    "y",   "phi",    "pump_flow"};
  const std::size_t n = result.samples.size();
  Columns columns(names, n);
  Columns clock({"plan_t", "rate"}, n);
  py::array_t<bool> flags(static_cast<py::ssize_t>(n));
  bool* shared = flags.mutable_data();
  for (std::size_t i = 0; i < n; ++i) {
    const TrackingSample& s = result.samples[i];
    std::size_t c = columns.set(i, 0, s.t);
    c = columns.set(i, c, s.set_point);
    c = columns.set(i, c, s.actual);
    c = columns.set(i, c, s.command);
    c = columns.set(i, c, s.planned_tool);
    c = columns.set(i, c, s.tool);
    columns.set(i, c, s.pump_flow);
    shared[i] = s.flow_shared;
    clock.set(i, 0, s.plan_time, s.rate);
  }
  py::dict out = columns.dict();
  out["flow_shared"] = flags;
  for (const auto item : clock.dict()) out[item.first] = item.second;
  return out;
}

std::optional<TrajectoryFormat> format_of(const py::object& format) {
  if (format.is_none()) return std::nullopt;
  const std::string text = py::str(format);
  if (text == "ros") return TrajectoryFormat::Ros;
  if (text == "json") return TrajectoryFormat::Json;
  argument_error("format", "expected None, 'ros' or 'json', got '" + text + "'");
}

//! Runs `write`, reporting a directory it cannot write as an exmo error naming it.
template <typename Write>
void write_into(const std::string& directory, const Write& write) {
  try {
    py::gil_scoped_release release;
    write();
  } catch (const Error&) {
    throw;
  } catch (const std::exception& error) {
    throw Error(ErrorKind::Syntax, directory + ": " + error.what(),
                ErrorContext::in_file(directory, 0, "directory"));
  }
}

struct PyPlan {
  std::shared_ptr<const Plan> plan;

  // As setpoints.csv: a machine imported from URDF in its joint positions.
  py::dict table() const {
    return table_columns(in_urdf_positions(plan->machine)
                             ? urdf_position_table(plan->table, plan->machine)
                             : plan->table);
  }
  std::string summary() const { return summary_json(plan->summary).dump(); }
  void write(const std::string& directory, const py::object& format) const {
    const std::optional<TrajectoryFormat> trajectory = format_of(format);
    write_into(directory, [&] {
      write_plan(*plan, directory);
      if (trajectory) write_joint_trajectory(*plan, directory, *trajectory);
    });
  }
};

struct PySimulation {
  std::shared_ptr<const Plan> plan;
  std::shared_ptr<const SimulationResult> result;

  py::dict tracking() const { return tracking_columns(*result); }
  std::string metrics() const { return metrics_json(*result).dump(); }
  py::list events() const {
    py::list out;
    for (const SimulationEvent& e : result->events) {
      py::dict event;
      event["time"] = e.time;
      event["kind"] = e.kind;
      event["detail"] = e.detail;
      out.append(event);
    }
    return out;
  }
  void write(const std::string& directory) const {
    write_into(directory, [&] { write_simulation(*plan, *result, directory); });
  }
};

PyPlan plan_program(const Source& source, const py::object& current) {
  const ProgramFile file = read_program(source);
  const std::optional<Vec3> position = current_of(file.program, current);
  auto result =
      std::make_shared<Plan>(run_released(source, [&] { return plan(file.program, position); }));
  return PyPlan{std::move(result)};
}

//! The keyword options of exmo.simulate, over the program's `simulation` section.
void apply_options(SimulationOptions& options, const py::dict& kwargs) {
  for (const auto& [key_handle, value] : kwargs) {
    const std::string key = py::str(key_handle);
    const std::string place = "simulation." + key;
    try {
      if (key == "feedforward") {
        options.velocity_feedforward = value.cast<bool>();
      } else if (key == "time_scaling") {
        options.time_scaling.enabled = value.cast<bool>();
      } else if (key == "gravity") {
        options.load.gravity = value.cast<bool>();
      } else if (key == "seed") {
        const long long seed = value.cast<long long>();
        if (seed < 1 || seed > 4294967295LL) argument_error(place, "must be a positive integer");
        options.seed = static_cast<unsigned>(seed);
      } else if (key == "settle_time" || key == "cutting_resistance") {
        const bool time = key == "settle_time";
        const double number =
            py::isinstance<py::str>(value)
                ? parse_quantity(value.cast<std::string>(),
                                 time ? Dimension::Time : Dimension::ForcePerLength)
                : value.cast<double>();
        (time ? options.settle_time : options.load.cutting_resistance) = number;
      } else {
        argument_error(place,
                       "unknown option; expected feedforward, time_scaling, settle_time, seed, "
                       "gravity or cutting_resistance",
                       ErrorKind::Key);
      }
    } catch (const py::cast_error&) {
      argument_error(place, "wrong type");
    } catch (const Error&) {
      throw;
    } catch (const std::invalid_argument& error) {
      argument_error(place, error.what());
    }
  }
}

PySimulation simulate_program_source(const Source& source, const py::object& current,
                                     const std::vector<std::string>& faults,
                                     const py::dict& options) {
  ProgramFile file = read_program(source);
  for (std::size_t i = 0; i < faults.size(); ++i) {
    try {
      file.simulation.faults.push_back(parse_fault(faults[i]));
    } catch (const Error& error) {
      // parse_fault reads its text as the file "--fault" with keys under "fault"; here the key
      // is the argument's, faults[i].drive.
      const ErrorContext& context = error.context();
      std::string message = without_line(error);
      const std::string key = context.key + ": ";
      if (message.rfind(key, 0) == 0) message = message.substr(key.size());
      std::string inner = context.key;
      if (inner.rfind("fault", 0) == 0) inner = inner.substr(5);
      ErrorContext place = ErrorContext::at_key("faults[" + std::to_string(i) + "]" + inner);
      place.value = context.value;
      place.limit = context.limit;
      throw Error(error.kind(), place.key + ": " + message, place);
    }
  }
  apply_options(file.simulation, options);
  const std::optional<Vec3> position = current_of(file.program, current);
  auto planned =
      std::make_shared<Plan>(run_released(source, [&] { return plan(file.program, position); }));
  auto result = std::make_shared<SimulationResult>(run_released(source, [&] {
    try {
      return simulate_program(file.program, *planned, file.simulation);
    } catch (const Error&) {
      throw;
    } catch (const std::invalid_argument& error) {
      // An option out of range, named first in the message ("simulation.settle_time must …").
      const std::string message = error.what();
      std::string key;
      if (message.rfind("simulation.", 0) == 0) key = message.substr(0, message.find(' '));
      throw Error(ErrorKind::Value, message, ErrorContext::at_key(key));
    }
  }));
  return PySimulation{std::move(planned), std::move(result)};
}

//! Seconds per call of the C++ read and plan of a program, for benchmarks/python.
double time_plan(const Source& source, int repeats) {
  py::gil_scoped_release release;
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < repeats; ++i) {
    const ProgramFile file = load(source);
    const Plan planned = plan(file.program);
    if (planned.table.rows.empty()) return 0.0;
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() / repeats;
}

}  // namespace

void bind_planning(py::module_& m) {
  py::class_<Source>(m, "_Source")
      .def(py::init([](std::string text_or_path, bool is_text, std::string base_directory) {
             return Source{std::move(text_or_path), is_text, std::move(base_directory)};
           }),
           py::arg("text_or_path"), py::arg("is_text"), py::arg("base_directory") = ".");
  py::class_<PyPlan>(m, "_Plan")
      .def_property_readonly("table", &PyPlan::table)
      .def_property_readonly("summary_json", &PyPlan::summary)
      .def_property_readonly("machine", [](const PyPlan& self) { return self.plan->machine.name; })
      .def("write", &PyPlan::write, py::arg("directory"), py::arg("format") = py::none());
  py::class_<PySimulation>(m, "_Simulation")
      .def_property_readonly("plan", [](const PySimulation& self) { return PyPlan{self.plan}; })
      .def_property_readonly("tracking", &PySimulation::tracking)
      .def_property_readonly("metrics_json", &PySimulation::metrics)
      .def_property_readonly("events", &PySimulation::events)
      .def("write", &PySimulation::write, py::arg("directory"));
  m.def("_plan", &plan_program, py::arg("source"), py::arg("current") = py::none());
  m.def("_simulate", &simulate_program_source, py::arg("source"), py::arg("current") = py::none(),
        py::arg("faults") = std::vector<std::string>{}, py::arg("options") = py::dict());
  m.def("_time_plan", &time_plan, py::arg("source"), py::arg("repeats") = 1);
}

}  // namespace exmo::python
