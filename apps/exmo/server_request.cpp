#include "server_request.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "exmo/io/utf8.hpp"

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

std::string json_text(const json& value) {
  return value.dump(-1, ' ', false, json::error_handler_t::replace);
}

namespace {

//! Refuses a body nested deeper than max_json_depth, by its brackets outside strings, before
//! the parser builds anything.
void check_depth(std::string_view text) {
  std::size_t depth = 0;
  bool in_string = false;
  for (std::size_t k = 0; k < text.size(); ++k) {
    const char c = text[k];
    if (in_string) {
      if (c == '\\') {
        ++k;
      } else if (c == '"') {
        in_string = false;
      }
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_json_depth) {
        throw UsageError(
            fmt::format("request body: arrays and objects nested deeper than the server's limit "
                        "of {} (at byte {})",
                        max_json_depth, k),
            {}, ErrorKind::Syntax);
      }
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
}

//! Refuses a number the parser read as infinite (`1e999`), naming its key. The depth is bounded
//! by check_depth, and so is this recursion.
void check_finite(const json& value, const std::string& key) {
  if (value.is_number_float() && !std::isfinite(value.get<double>())) {
    fail(ErrorKind::Value, key,
         fmt::format("{}: the number is out of range (not a finite double)",
                     key.empty() ? "request body" : key));
  }
  if (value.is_object()) {
    for (const auto& entry : value.items()) {
      check_finite(entry.value(), key.empty() ? entry.key() : key + "." + entry.key());
    }
  } else if (value.is_array()) {
    for (std::size_t i = 0; i < value.size(); ++i) {
      check_finite(value[i], fmt::format("{}[{}]", key, i));
    }
  }
}

}  // namespace

json parse_body(const std::string& text) {
  if (const auto bad = first_invalid_utf8(text)) {
    throw UsageError(fmt::format("request body: not valid UTF-8 (byte {}, 0x{:02X}); send the JSON "
                                 "text as UTF-8",
                                 *bad, static_cast<unsigned char>(text[*bad])),
                     {}, ErrorKind::Syntax);
  }
  // The JSON parser takes a NUL byte for the end of its input and would ignore what follows; JSON
  // has no raw NUL (not even in a string), so any is refused, naming what it would have hidden.
  if (const auto nul = text.find('\0'); nul != std::string::npos) {
    throw UsageError(
        fmt::format("request body: a NUL byte at byte {}{}; send the JSON text alone", nul,
                    nul + 1 < text.size()
                        ? fmt::format(", with {} more bytes after it", text.size() - nul - 1)
                        : std::string()),
        {}, ErrorKind::Syntax);
  }
  check_depth(text);
  // Where the parser is, for a number it cannot hold (`1e999` throws out_of_range): one frame
  // per open array or object, with the key or the count of elements read so far.
  struct Frame {
    bool array;
    std::string key;
    std::size_t elements{0};
  };
  std::vector<Frame> frames;
  const auto element_begins = [&] {
    if (!frames.empty() && frames.back().array) ++frames.back().elements;
  };
  const json::parser_callback_t track = [&](int, json::parse_event_t event, json& parsed) {
    switch (event) {
      case json::parse_event_t::object_start:
      case json::parse_event_t::array_start:
        element_begins();
        frames.push_back({event == json::parse_event_t::array_start, {}, 0});
        break;
      case json::parse_event_t::object_end:
      case json::parse_event_t::array_end:
        if (!frames.empty()) frames.pop_back();
        break;
      case json::parse_event_t::key:
        if (!frames.empty()) frames.back().key = parsed.get<std::string>();
        break;
      case json::parse_event_t::value:
        element_begins();
        break;
    }
    return true;
  };
  json body;
  try {
    body = json::parse(text, track);
  } catch (const json::parse_error& error) {
    throw UsageError(fmt::format("request body: malformed JSON: {}", error.what()), {},
                     ErrorKind::Syntax);
  } catch (const json::out_of_range& error) {
    // The failing value has not begun in its array yet: it is element `elements` there.
    std::string key;
    for (std::size_t k = 0; k < frames.size(); ++k) {
      const Frame& frame = frames[k];
      if (frame.array) {
        key += fmt::format("[{}]", k + 1 == frames.size() ? frame.elements : frame.elements - 1);
      } else {
        key += (key.empty() ? "" : ".") + frame.key;
      }
    }
    fail(ErrorKind::Value, key,
         fmt::format("{}: the number is out of range (not a finite double)",
                     key.empty() ? "request body" : key));
  }
  if (!body.is_object()) {
    throw UsageError("request body: expected a JSON object", {}, ErrorKind::Syntax);
  }
  check_finite(body, "");
  return body;
}

void expect_keys(const json& body, std::initializer_list<std::string_view> required,
                 std::initializer_list<std::string_view> optional, std::string_view prefix) {
  const auto path = [&](std::string_view key) {
    return prefix.empty() ? std::string(key) : fmt::format("{}.{}", prefix, key);
  };
  std::vector<std::string_view> known;
  for (const auto list : {required, optional}) known.insert(known.end(), list.begin(), list.end());
  for (const auto& item : body.items()) {
    const std::string& key = item.key();  // a variable, not a binding: clang 14 cannot capture one
    const auto listed = [&](std::initializer_list<std::string_view> list) {
      return std::find(list.begin(), list.end(), key) != list.end();
    };
    if (!listed(required) && !listed(optional)) {
      const std::string_view nearest = nearest_name(key, known);
      fail(ErrorKind::Key, path(key),
           fmt::format("{}: unknown key ({}expected one of: {})", key,
                       nearest.empty() ? "" : fmt::format("did you mean {}? ", nearest),
                       fmt::join(known, ", ")));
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
  const auto presets = preset_names();
  if (names_a_file(name)) {
    fail(ErrorKind::Unsupported, key,
         fmt::format("{}: '{}' names a file; the server plans on presets only ({})", label, name,
                     fmt::join(presets, ", ")));
  }
  // Only a listed preset reaches load_machine: no other name becomes a file name.
  if (std::find(presets.begin(), presets.end(), name) == presets.end()) {
    fail(ErrorKind::Value, key,
         fmt::format("{}: unknown machine '{}' (the presets: {})", label, name,
                     fmt::join(presets, ", ")));
  }
  return name;
}

Kinematics machine_of(const json& body) {
  if (!body.contains("machine")) return Kinematics(load_machine("exact"));
  const std::string name = preset_name(body["machine"], "machine", "machine");
  return at_field("machine", [&] { return Kinematics(load_machine(name)); });
}

}  // namespace exmo::app
