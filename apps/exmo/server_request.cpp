#include "server_request.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace exmo::app {

using nlohmann::json;

json error_json(const std::string& message, std::optional<ErrorKind> kind,
                const ErrorContext& context) {
  const auto or_null = [](bool present, json value) { return present ? value : json(nullptr); };
  return {{"error",
           {{"message", message},
            {"kind", or_null(kind.has_value(), kind ? json(std::string(name(*kind))) : json())},
            {"key", or_null(!context.key.empty(), context.key)},
            {"line", or_null(context.line > 0, context.line)}}}};
}

[[noreturn]] void fail(ErrorKind kind, std::string key, const std::string& message) {
  throw UsageError(message, ErrorContext::at_key(std::move(key)), kind);
}

double rounded(double value, int digits) {
  const double scale = std::pow(10.0, digits);
  return std::round(value * scale) / scale;
}

namespace {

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

}  // namespace

json fixture_at(const Kinematics& kinematics, const Vec3& joints) {
  FixturePoints points;
  const auto result = kinematics.fixture_points(joints, points);
  if (!result.ok()) throw UsageError(describe(result));
  return fixture_json(points);
}

json with_fixture(json pose, const Kinematics& kinematics) {
  const Vec3 joints(pose["joints"][0].get<double>(), pose["joints"][1].get<double>(),
                    pose["joints"][2].get<double>());
  pose["fixture"] = fixture_at(kinematics, joints);
  return pose;
}

json parse_body(const std::string& text) {
  json body;
  try {
    body = json::parse(text);
  } catch (const json::parse_error& error) {
    throw UsageError(fmt::format("request body: malformed JSON: {}", error.what()), {},
                     ErrorKind::Syntax);
  }
  if (!body.is_object()) {
    throw UsageError("request body: expected a JSON object", {}, ErrorKind::Syntax);
  }
  return body;
}

void expect_keys(const json& body, std::initializer_list<std::string_view> required,
                 std::initializer_list<std::string_view> optional, std::string_view prefix) {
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

}  // namespace exmo::app
