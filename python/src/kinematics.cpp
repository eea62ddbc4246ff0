// exmo.Machine: a preset or a machine file, its limits and workspace, and forward and inverse
// kinematics over arrays of configurations, the loop in C++ with the GIL released.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <iomanip>
#include <limits>
#include <memory>
#include <sstream>
#include <string>

#include "binding.hpp"
#include "exmo/exmo.hpp"
#include "exmo/io/urdf.hpp"

namespace exmo::python {
namespace {

using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;
constexpr double nan = std::numeric_limits<double>::quiet_NaN();

//! An argument as an array of doubles with `width` columns: (N, width), or (width,) for one row.
struct Rows {
  Array array;
  py::ssize_t count{0};
  bool single{false};
};

//! `value` with every string in it read as a quantity of `dimension` ("30 deg", "1200 mm"), as
//! the CLI reads its options; lists and tuples item by item, anything else as it is.
py::object quantities(const py::handle& value, const std::string& key, Dimension dimension) {
  if (py::isinstance<py::str>(value)) {
    try {
      return py::float_(parse_quantity(value.cast<std::string>(), dimension));
    } catch (const std::invalid_argument& error) {
      argument_error(key, error.what());
    }
  }
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    py::list out;
    for (const py::handle item : value) out.append(quantities(item, key, dimension));
    return out;
  }
  return py::reinterpret_borrow<py::object>(value);
}

//! `value` as an array of doubles: numbers in SI, or strings with units (`quantities`).
Array numbers_of(const py::object& value, const std::string& key, Dimension dimension,
                 const char* expected) {
  Array array = Array::ensure(value);
  if (!array) {
    PyErr_Clear();
    array = Array::ensure(quantities(value, key, dimension));
  }
  if (!array) {
    PyErr_Clear();
    argument_error(key, std::string("expected ") + expected + " of numbers or strings, each " +
                            describe(dimension));
  }
  return array;
}

Rows rows_of(const py::object& value, const std::string& key, py::ssize_t width,
             Dimension dimension) {
  Array array = numbers_of(value, key, dimension, "an array");
  Rows rows{array, 0, false};
  if (array.ndim() == 1 && array.shape(0) == width) {
    rows.count = 1;
    rows.single = true;
  } else if (array.ndim() == 2 && array.shape(1) == width) {
    rows.count = array.shape(0);
  } else {
    argument_error(key, "expected shape (" + std::to_string(width) + ",) or (N, " +
                            std::to_string(width) + ")");
  }
  return rows;
}

//! "raise" or "nan".
bool nan_rows(const py::object& errors) {
  const std::string text = py::str(errors);
  if (py::isinstance<py::str>(errors) && text == "nan") return true;
  if (!py::isinstance<py::str>(errors) || text != "raise") {
    argument_error("errors", "expected 'raise' or 'nan', got " + std::string(py::repr(errors)));
  }
  return false;
}

//! A preset's name or a machine file's path (str or os.PathLike).
std::string machine_argument(const py::object& name_or_path) {
  std::string text;
  try {
    text = py::module_::import("os").attr("fspath")(name_or_path).cast<std::string>();
  } catch (const py::error_already_set&) {
  } catch (const py::cast_error&) {
  }
  if (text.empty()) {
    argument_error("name_or_path", "expected a preset name or a machine file's path, got " +
                                       std::string(py::repr(name_or_path)));
  }
  if (names_a_file(text)) require_readable(text);
  return text;
}

//! The output arrays of fk and ik, filled row by row.
struct Poses {
  Array cylinders, joints, tip, bucket_angle;
  double *c, *j, *p, *phi;
  Poses(py::ssize_t n)
      : cylinders({n, py::ssize_t{3}}),
        joints({n, py::ssize_t{3}}),
        tip({n, py::ssize_t{2}}),
        bucket_angle(n),
        c(cylinders.mutable_data()),
        j(joints.mutable_data()),
        p(tip.mutable_data()),
        phi(bucket_angle.mutable_data()) {}
  void set(py::ssize_t i, const Vec3& lengths, const Vec3& angles, const ToolPose& pose) {
    for (int k = 0; k < 3; ++k) {
      c[3 * i + k] = lengths[k];
      j[3 * i + k] = angles[k];
    }
    p[2 * i] = pose.x;
    p[2 * i + 1] = pose.y;
    phi[i] = pose.phi;
  }
  void set_nan(py::ssize_t i) {
    set(i, Vec3::Constant(nan), Vec3::Constant(nan), ToolPose{nan, nan, nan});
  }
  py::dict dict(const Machine& machine, bool single) const {
    py::dict out;
    const auto shaped = [single](const Array& a, py::ssize_t width) -> py::object {
      if (!single) return a;
      return a.attr("reshape")(width);
    };
    // A joint machine has no cylinders (its "lengths" would repeat its joint angles).
    if (machine.coordinates == Space::Cylinders) out["cylinders"] = shaped(cylinders, 3);
    out["joints"] = shaped(joints, 3);
    out["tip"] = shaped(tip, 2);
    if (single) {
      out["bucket_angle"] = py::float_(bucket_angle.at(0));
    } else {
      out["bucket_angle"] = bucket_angle;
    }
    return out;
  }
};

//! The first failed row, to raise once the loop is over and the GIL held again.
struct Failure {
  py::ssize_t row{-1};
  KinematicsResult result{};
  std::string message;
  ErrorKind kind{ErrorKind::Value};  //!< with a message
};

[[noreturn]] void raise_row(const std::string& key, const Failure& failure, bool single) {
  const std::string place = single ? key : key + "[" + std::to_string(failure.row) + "]";
  const std::string what = failure.message.empty() ? describe(failure.result) : failure.message;
  ErrorContext context = ErrorContext::at_key(place);
  ErrorKind kind = failure.kind;
  if (failure.message.empty()) {
    kind = ErrorKind::Unreachable;
    context.value = failure.result.value;
    context.limit =
        failure.result.value < failure.result.low ? failure.result.low : failure.result.high;
  }
  throw Error(
      kind,
      single ? place + ": " + what : place + ": row " + std::to_string(failure.row) + ": " + what,
      context);
}

bool finite(const double* values, int count) {
  for (int k = 0; k < count; ++k)
    if (!std::isfinite(values[k])) return false;
  return true;
}

//! Joint values in and out are the URDF's joint positions q on a machine imported from URDF
//! (docs/urdf.md), exmo's angles θ elsewhere.
class PyMachine {
 public:
  explicit PyMachine(const py::object& name_or_path)
      : kinematics_(
            std::make_shared<const Kinematics>(load_machine(machine_argument(name_or_path)))),
        urdf_(in_urdf_positions(machine())) {}

  const Machine& machine() const { return kinematics_->machine(); }
  const Kinematics& kinematics() const { return *kinematics_; }
  const char* joint_values() const { return urdf_ ? "urdf" : "angles"; }

  py::dict fk(const py::object& cylinders, const py::object& joints,
              const py::object& errors) const {
    if (cylinders.is_none() == joints.is_none()) {
      argument_error("fk", "give exactly one of cylinders= or joints=");
    }
    const bool nan_mode = nan_rows(errors);
    const bool from_cylinders = !cylinders.is_none();
    const std::string key = from_cylinders ? "cylinders" : "joints";
    if (from_cylinders && machine().coordinates == Space::Joints) {
      argument_error(key,
                     "machine '" + machine().name +
                         "' is driven in joint angles and has no cylinders; give joints=",
                     ErrorKind::Unsupported);
    }
    const Rows rows = rows_of(from_cylinders ? cylinders : joints, key, 3,
                              from_cylinders ? Dimension::Length : Dimension::Angle);
    Poses out(rows.count);
    Failure failure;
    {
      const double* in = rows.array.data();
      py::gil_scoped_release release;
      const Kinematics& k = *kinematics_;
      const Machine& m = machine();
      for (py::ssize_t i = 0; i < rows.count; ++i) {
        const double* row = in + 3 * i;
        Vec3 lengths, angles;
        ToolPose pose;
        KinematicsResult result;
        if (!finite(row, 3)) {
          if (nan_mode) {
            out.set_nan(i);
            continue;
          }
          failure = {i, {}, "values must be finite numbers"};
          break;
        }
        if (from_cylinders) {
          lengths = Vec3(row[0], row[1], row[2]);
          result = k.tool_from_cylinders(lengths, angles, pose);
        } else {
          const Vec3 values(row[0], row[1], row[2]);
          angles = urdf_ ? angles_from_urdf(m, values) : values;
          result = k.cylinders_from_joints(angles, lengths);
          if (result.ok()) pose = k.tool_from_joints(angles);
        }
        if (result.ok()) {
          out.set(i, lengths, shown(angles), pose);
        } else if (nan_mode) {
          out.set_nan(i);
        } else {
          failure = {i, result, {}};
          break;
        }
      }
    }
    if (failure.row >= 0 && urdf_ && !from_cylinders && failure.message.empty()) {
      // Named by the URDF's joint and limits, which the user's q broke.
      const double* row = rows.array.data() + 3 * failure.row;
      failure.message = urdf_position_fault(machine(), Vec3(row[0], row[1], row[2]));
      if (!failure.message.empty()) failure.kind = ErrorKind::Unreachable;
    }
    if (failure.row >= 0) raise_row(key, failure, rows.single);
    return out.dict(machine(), rows.single);
  }

  py::dict ik(const py::object& tip, const py::object& bucket_angle,
              const py::object& errors) const {
    const bool nan_mode = nan_rows(errors);
    const Rows tips = rows_of(tip, "tip", 2, Dimension::Length);
    const Array angles =
        numbers_of(bucket_angle, "bucket_angle", Dimension::Angle, "a number or an array");
    const bool scalar_angle = angles.ndim() == 0 || (angles.ndim() == 1 && angles.shape(0) == 1);
    if (!scalar_angle && !(angles.ndim() == 1 && angles.shape(0) == tips.count)) {
      argument_error("bucket_angle", "expected a number or shape (" + std::to_string(tips.count) +
                                         ",), one per tip");
    }
    Poses out(tips.count);
    Failure failure;
    {
      const double* in = tips.array.data();
      const double* phi = angles.data();
      py::gil_scoped_release release;
      const Kinematics& k = *kinematics_;
      for (py::ssize_t i = 0; i < tips.count; ++i) {
        const ToolPose pose{in[2 * i], in[2 * i + 1], scalar_angle ? phi[0] : phi[i]};
        Vec3 lengths, joints;
        if (!std::isfinite(pose.x) || !std::isfinite(pose.y) || !std::isfinite(pose.phi)) {
          if (nan_mode) {
            out.set_nan(i);
            continue;
          }
          failure = {i, {}, "values must be finite numbers"};
          break;
        }
        KinematicsResult result = k.joints_from_tool(pose, joints);
        if (result.ok()) result = k.cylinders_from_joints(joints, lengths);
        if (result.ok()) {
          out.set(i, lengths, shown(joints), pose);
        } else if (nan_mode) {
          out.set_nan(i);
        } else {
          failure = {i, result, {}};
          break;
        }
      }
    }
    if (failure.row >= 0) raise_row("tip", failure, tips.single);
    return out.dict(machine(), tips.single);
  }

  py::dict limits() const {
    const Machine& m = machine();
    const Kinematics& k = *kinematics_;
    const auto per_drive = [](const Vec3& v) {
      py::dict d;
      for (const Drive drive : drives) d[py::str(std::string(name(drive)))] = v[index(drive)];
      return d;
    };
    const auto ranges = [](const Vec3& low, const Vec3& high) {
      py::dict d;
      for (const Drive drive : drives) {
        d[py::str(std::string(name(drive)))] =
            py::make_tuple(low[index(drive)], high[index(drive)]);
      }
      return d;
    };
    py::dict out;
    out["coordinates"] = m.coordinates == Space::Cylinders ? "cylinders" : "joints";
    out["cylinders"] = m.coordinates == Space::Cylinders
                           ? py::object(ranges(m.min_lengths(), m.max_lengths()))
                           : py::object(py::none());
    if (urdf_) {
      // The URDF's own position limits: q of θ's limits, swapped where urdf_sign is −1.
      const Vec3 a = urdf_positions(m, k.min_joints()), b = urdf_positions(m, k.max_joints());
      out["joints"] = ranges(a.cwiseMin(b), a.cwiseMax(b));
    } else {
      out["joints"] = ranges(k.min_joints(), k.max_joints());
    }
    const Hydraulics& h = m.hydraulics;
    out["max_speed"] = h.given ? py::object(per_drive(h.max_speed)) : py::object(py::none());
    out["max_acceleration"] =
        h.given ? py::object(per_drive(h.max_acceleration)) : py::object(py::none());
    out["pump_flow"] = h.given && m.coordinates == Space::Cylinders
                           ? py::object(py::float_(h.pump_flow_m3s))
                           : py::object(py::none());
    return out;
  }

  py::dict workspace(int samples_per_cylinder) const {
    if (samples_per_cylinder < 2) argument_error("samples_per_cylinder", "must be at least 2");
    WorkspaceSummary w;
    {
      py::gil_scoped_release release;
      w = kinematics_->summarize_workspace(samples_per_cylinder);
    }
    py::dict out;
    out["max_reach"] = w.max_reach;
    out["max_x"] = w.max_x;
    out["min_y"] = w.min_y;
    out["max_y"] = w.max_y;
    out["max_depth_below_ground"] = machine().ground_y - w.min_y;
    out["bucket_angle"] = py::make_tuple(w.min_phi, w.max_phi);
    return out;
  }

  //! <exmo.Machine 'exact': 3 cylinders, pump 120 l/min, exact.yaml>
  std::string repr() const {
    const Machine& m = machine();
    std::ostringstream out;
    out << "<exmo.Machine '" << m.name << "': 3 "
        << (m.coordinates == Space::Cylinders ? "cylinders" : "joints");
    if (urdf_) out << " in URDF positions";
    if (m.hydraulics.given && m.coordinates == Space::Cylinders) {
      out << ", pump " << std::setprecision(4) << m.hydraulics.pump_flow_m3s * 60000.0 << " l/min";
    }
    if (!m.file.empty()) out << ", " << m.file.filename().string();
    out << ">";
    return out.str();
  }

  py::list bucket_angles(double x, double y) const {
    py::list out;
    for (const AngleInterval& interval : kinematics_->bucket_angle_intervals(x, y)) {
      out.append(py::make_tuple(interval.low, interval.high));
    }
    return out;
  }

 private:
  //! exmo's angles θ as the user's joint values: q on a machine imported from URDF.
  Vec3 shown(const Vec3& angles) const {
    return urdf_ ? urdf_positions(machine(), angles) : angles;
  }

  std::shared_ptr<const Kinematics> kinematics_;
  bool urdf_;
};

}  // namespace

void bind_kinematics(py::module_& m) {
  py::class_<PyMachine>(
      m, "Machine",
      R"doc(A machine: a preset ("exact", "mid20t") or a machine file (also one imported
from URDF, driven in joint angles). Made by exmo.load_machine.

Properties: name, coordinates ("cylinders" or "joints"), joint_values ("urdf" or "angles"),
file, source, ground_y, and limits: a dict of the cylinder strokes and joint ranges as
(min, max) per drive, max_speed, max_acceleration per drive and pump_flow (None when the machine
has none).

Joint values, in and out, are the URDF's joint positions q (as /joint_states shows them) on a
machine imported from URDF (joint_values "urdf"), exmo's joint angles elsewhere ("angles").

fk(cylinders=None, joints=None, errors="raise") and ik(tip, bucket_angle, errors="raise") take
one configuration, shape (3,) or (2,), or N of them, (N, 3) or (N, 2), and return a dict of
numpy arrays: cylinders (N, 3) (absent on a joint machine), joints (N, 3), tip (N, 2),
bucket_angle (N,) (a float for one configuration). A row that cannot be solved raises
exmo.Error naming the row ("tip[3]"); errors="nan" gives a NaN row instead.

workspace(samples_per_cylinder=41) gives the reach, depth, height and bucket-angle range;
bucket_angles(x, y) the intervals of bucket angles at which the tip can be at (x, y).
)doc")
      .def(py::init<const py::object&>(), py::arg("name_or_path"))
      .def_property_readonly("name", [](const PyMachine& self) { return self.machine().name; })
      .def_property_readonly("coordinates",
                             [](const PyMachine& self) {
                               return self.machine().coordinates == Space::Cylinders ? "cylinders"
                                                                                     : "joints";
                             })
      .def_property_readonly("joint_values", &PyMachine::joint_values)
      .def_property_readonly("file",
                             [](const PyMachine& self) { return self.machine().file.string(); })
      .def_property_readonly("source", [](const PyMachine& self) { return self.machine().source; })
      .def_property_readonly("ground_y",
                             [](const PyMachine& self) { return self.machine().ground_y; })
      .def_property_readonly("limits", &PyMachine::limits)
      .def("__repr__", &PyMachine::repr)
      .def("fk", &PyMachine::fk, py::arg("cylinders") = py::none(), py::arg("joints") = py::none(),
           py::arg("errors") = py::str("raise"),
           "Forward kinematics of one configuration (3,) or N (N, 3), from cylinder lengths (m) "
           "or joint angles (rad), or strings with units (\"30 deg\"): a dict of cylinders, "
           "joints, tip and bucket_angle.")
      .def("ik", &PyMachine::ik, py::arg("tip"), py::arg("bucket_angle"),
           py::arg("errors") = py::str("raise"),
           "Inverse kinematics of one tip (2,) or N (N, 2) (m) at a bucket angle (rad; one, or "
           "one per tip), or strings with units: a dict of cylinders, joints, tip and "
           "bucket_angle.")
      .def("workspace", &PyMachine::workspace, py::arg("samples_per_cylinder") = 41,
           "Reach, depth, height and bucket-angle range, sampled on a grid over the strokes.")
      .def("bucket_angles", &PyMachine::bucket_angles, py::arg("x"), py::arg("y"),
           "The intervals (low, high) of bucket angles at which the tip can be at (x, y); "
           "empty when out of reach.");
}

}  // namespace exmo::python
