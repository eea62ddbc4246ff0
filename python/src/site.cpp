// exmo.site_profile: a LandXML design surface cut by the arm plane, as `exmo site profile` prints
// it, its columns as numpy arrays.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include "binding.hpp"
#include "exmo/exmo.hpp"

namespace exmo::python {
namespace {

//! A number in SI or a string with a unit ("63 deg", "5123.4 m"), as the CLI reads its options.
double quantity_argument(const py::handle& value, const std::string& key, Dimension dimension) {
  if (py::isinstance<py::str>(value)) {
    try {
      return parse_quantity(value.cast<std::string>(), dimension);
    } catch (const std::invalid_argument& error) {
      argument_error(key, error.what());
    }
  }
  if (!py::isinstance<py::bool_>(value) &&
      (py::isinstance<py::float_>(value) || py::isinstance<py::int_>(value))) {
    const double number = value.cast<double>();
    if (std::isfinite(number)) return number;
  }
  argument_error(key, "expected a finite number in SI or a string with a unit, got " +
                          std::string(py::repr(value)));
}

std::optional<double> optional_length(const py::object& value, const std::string& key) {
  if (value.is_none()) return std::nullopt;
  return quantity_argument(value, key, Dimension::Length);
}

py::dict site_profile(const std::string& design, const std::string& surface,
                      const py::object& easting, const py::object& northing,
                      const py::object& elevation, const py::object& heading,
                      const std::optional<std::string>& existing, const py::object& from_x,
                      const py::object& to_x, const py::object& step) {
  require_readable(design);
  Site site;
  site.design = design;
  site.surface = surface;
  site.existing = existing;
  site.machine = {quantity_argument(easting, "easting", Dimension::Coordinate),
                  quantity_argument(northing, "northing", Dimension::Coordinate),
                  quantity_argument(elevation, "elevation", Dimension::Coordinate),
                  quantity_argument(heading, "heading", Dimension::Angle)};
  const std::optional<double> from = optional_length(from_x, "from_x");
  const std::optional<double> to = optional_length(to_x, "to_x");
  const double spacing = quantity_argument(step, "step", Dimension::Length);
  std::vector<ProfileStation> stations;
  {
    py::gil_scoped_release release;
    const SiteProfiles profiles = cut_site_profiles(site);
    stations = sample_profile(profiles.design, profiles.existing ? &*profiles.existing : nullptr,
                              from.value_or(profiles.design.start_x()),
                              to.value_or(profiles.design.end_x()), spacing);
  }
  const auto n = static_cast<py::ssize_t>(stations.size());
  py::array_t<double> x(n), design_y(n), existing_y(n);
  constexpr double nan = std::numeric_limits<double>::quiet_NaN();
  for (py::ssize_t k = 0; k < n; ++k) {
    const ProfileStation& station = stations[static_cast<std::size_t>(k)];
    x.mutable_at(k) = station.x;
    design_y.mutable_at(k) = station.design.value_or(nan);
    existing_y.mutable_at(k) = station.existing.value_or(nan);
  }
  py::dict out;
  out["x"] = x;
  out["design"] = design_y;
  out["existing"] = existing_y;
  return out;
}

}  // namespace

void bind_site(py::module_& m) {
  m.def("_site_profile", &site_profile, py::arg("design"), py::arg("surface"), py::arg("easting"),
        py::arg("northing"), py::arg("elevation"), py::arg("heading"), py::arg("existing"),
        py::arg("from_x"), py::arg("to_x"), py::arg("step"));
}

}  // namespace exmo::python
