// exmo._exmo: the compiled half of the Python package exmo (python/exmo/__init__.py is the
// other). Every exmo::Error, and every std::invalid_argument the library lets through, reaches
// Python as exmo.Error (a ValueError) with its kind, key, file, line, value and limit.
#include <pybind11/stl.h>

#include <exception>
#include <filesystem>
#include <stdexcept>
#include <string>

#include "binding.hpp"
#include "exmo/exmo.hpp"

namespace exmo::python {
namespace {

//! exmo.Error, defined in __init__.py and handed over by _set_error_type. Never freed: it
//! lives as long as the interpreter.
PyObject* error_type = nullptr;

py::object optional_double(const std::optional<double>& value) {
  return value ? py::object(py::float_(*value)) : py::object(py::none());
}
py::object optional_string(const std::string& value) {
  return value.empty() ? py::object(py::none()) : py::object(py::str(value));
}

void raise(const std::string& message, ErrorKind kind, const ErrorContext& context) {
  if (error_type == nullptr) {
    PyErr_SetString(PyExc_ValueError, message.c_str());
    return;
  }
  py::object error = py::reinterpret_borrow<py::object>(error_type)(
      message, py::arg("kind") = std::string(name(kind)),
      py::arg("key") = optional_string(context.key),
      py::arg("file") = optional_string(context.file),
      py::arg("line") =
          context.line > 0 ? py::object(py::int_(context.line)) : py::object(py::none()),
      py::arg("value") = optional_double(context.value),
      py::arg("limit") = optional_double(context.limit));
  PyErr_SetObject(error_type, error.ptr());
}

void translate(std::exception_ptr pointer) {
  try {
    if (pointer) std::rethrow_exception(pointer);
  } catch (const Error& error) {
    raise(error.what(), error.kind(), error.context());
  } catch (const std::filesystem::filesystem_error& error) {
    raise(error.what(), ErrorKind::Syntax, ErrorContext::in_file(error.path1().string()));
  } catch (const std::invalid_argument& error) {
    // core's and sim's mathematics reject a value this way (an option out of range).
    raise(error.what(), ErrorKind::Value, {});
  }
}

}  // namespace
}  // namespace exmo::python

PYBIND11_MODULE(_exmo, m) {
  namespace py = pybind11;
  using namespace exmo::python;
  m.doc() = "exmo's C++ library, bound for Python; use the package exmo, not this module.";
  m.attr("__version__") = EXMO_VERSION;  // CMakeLists.txt's project(exmo VERSION …)
  m.def(
      "_set_error_type",
      [](py::object type) {
        Py_XDECREF(error_type);
        error_type = type.release().ptr();
      },
      "Sets the Python class every exmo error is raised as.");
  py::register_exception_translator(&translate);
  m.def("preset_names", &exmo::preset_names, "The names of the bundled machine presets, sorted.");
  bind_kinematics(m);
  bind_planning(m);
  bind_site(m);
}
