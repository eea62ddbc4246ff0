// The Python module's parts (docs/python.md): each file binds one area of the public API.
#pragma once

#include <pybind11/pybind11.h>

#include <string>

#include "exmo/core/error.hpp"

namespace exmo::python {

namespace py = pybind11;

//! Machine and its vectorized fk/ik (kinematics.cpp).
void bind_kinematics(py::module_& m);
//! plan and simulate, their results and files (planning.cpp).
void bind_planning(py::module_& m);
//! site_profile, a LandXML design surface cut by the arm plane (site.cpp).
void bind_site(py::module_& m);

//! A bad argument to the binding itself, as an exmo::Error naming it.
[[noreturn]] inline void argument_error(const std::string& key, const std::string& message,
                                        ErrorKind kind = ErrorKind::Value) {
  throw Error(kind, key + ": " + message, ErrorContext::at_key(key));
}

//! Opens `path` with Python's open() and closes it again, so that a file that cannot be read
//! raises the OSError Python users expect (FileNotFoundError, IsADirectoryError,
//! PermissionError) rather than an exmo.Error. Needs the GIL.
inline void require_readable(const std::string& path) {
  py::module_::import("builtins").attr("open")(path, "rb").attr("close")();
}

}  // namespace exmo::python
