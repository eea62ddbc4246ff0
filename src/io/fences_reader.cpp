#include "io/fences_reader.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <string_view>

#include "exmo/io/program_file.hpp"

namespace exmo {
namespace {

constexpr std::array<FenceType, 5> fence_types{FenceType::Ceiling, FenceType::Floor,
                                               FenceType::FrontWall, FenceType::CabWall,
                                               FenceType::Zone};

//! m; the widest band before a fence that `fence_margin` may ask for.
constexpr double max_fence_margin{1.0};

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

bool proper_crossing(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a);
  const double d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  return ((d1 > 0.0) != (d2 > 0.0)) && ((d3 > 0.0) != (d4 > 0.0));
}

//! A zone's polygon: at least 3 points, an area, and no edge crossing another.
std::vector<Vec2> read_polygon(const YamlReader& reader, const YAML::Node& node,
                               const std::string& key) {
  if (!node.IsSequence() || node.size() < 3) {
    reader.fail(node, key, "expected a polygon of at least 3 points [x, y]");
  }
  std::vector<Vec2> polygon;
  for (std::size_t k = 0; k < node.size(); ++k) {
    polygon.push_back(reader.point(node[k], fmt::format("{}[{}]", key, k)));
  }
  const std::size_t n = polygon.size();
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // adjacent through the closing edge
      if (proper_crossing(polygon[i], polygon[i + 1], polygon[j], polygon[(j + 1) % n])) {
        reader.fail(node, key,
                    fmt::format("edge {}–{} crosses edge {}–{}: a zone is a simple polygon", i,
                                i + 1, j, (j + 1) % n));
      }
    }
  }
  double area = 0.0;
  for (std::size_t i = 0, j = polygon.size() - 1; i < polygon.size(); j = i++) {
    area += 0.5 * cross(polygon[j], polygon[i]);
  }
  if (!(std::abs(area) > 1e-6)) {
    reader.fail(node, key, fmt::format("the polygon encloses no area ({:.2g} m²)", area));
  }
  return polygon;
}

Fence read_fence(const YamlReader& reader, const YAML::Node& node, const std::string& key) {
  if (!node.IsMap() || !node["type"]) {
    reader.fail(node, key,
                "expected a map with a type: ceiling, floor, front_wall, cab_wall or zone",
                ErrorKind::Key);
  }
  const std::string type = reader.string(node["type"], key + ".type");
  const auto found = std::find_if(fence_types.begin(), fence_types.end(),
                                  [&](FenceType candidate) { return name(candidate) == type; });
  if (found == fence_types.end()) {
    std::vector<std::string_view> names;
    for (const FenceType candidate : fence_types) names.push_back(name(candidate));
    const std::string_view nearest = nearest_name(type, names);
    reader.fail(
        node["type"], key + ".type",
        fmt::format("unknown fence type '{}'{} (expected one of: ceiling, floor, "
                    "front_wall, cab_wall, zone)",
                    type, nearest.empty() ? "" : fmt::format(": did you mean '{}'?", nearest)));
  }
  Fence fence;
  fence.type = *found;
  if (fence.type == FenceType::Zone) {
    reader.expect_keys(node, key, {"type", "polygon"}, {});
    fence.polygon = read_polygon(reader, node["polygon"], key + ".polygon");
    return fence;
  }
  const char* axis = fence.type == FenceType::Ceiling || fence.type == FenceType::Floor ? "y" : "x";
  reader.expect_keys(node, key, {"type", axis}, {});
  fence.level = reader.quantity(node[axis], key + "." + axis, Dimension::Length);
  return fence;
}

void read_fence_list(const YamlReader& reader, const YAML::Node& node, Fences& fences) {
  if (!node.IsSequence() || node.size() == 0) {
    reader.fail(node, "fences", "expected a list of fences, or the name of a fences file");
  }
  for (std::size_t k = 0; k < node.size(); ++k) {
    fences.fences.push_back(read_fence(reader, node[k], fmt::format("fences[{}]", k)));
  }
}

double read_margin(const YamlReader& reader, const YAML::Node& node) {
  const double margin = reader.quantity(node, "fence_margin", Dimension::Length);
  if (!(margin >= 0.0 && margin <= max_fence_margin)) {
    reader.fail(node, "fence_margin",
                fmt::format("{:g} m is outside [0, {:g}] m", margin, max_fence_margin));
  }
  return margin;
}

void fences_file_error(const std::string& message, ErrorKind kind, const ErrorContext& context) {
  throw ProgramError(message, kind, context);
}

Fences read_fences_file(const YamlReader& reader) {
  const YAML::Node& root = reader.root();
  if (!root.IsMap()) reader.fail(root, "", "a fences file is a map of keys", ErrorKind::Key);
  reader.expect_keys(root, "", {"fences"}, {"fence_margin"});
  Fences fences;
  read_fence_list(reader, root["fences"], fences);
  if (root["fence_margin"]) fences.margin = read_margin(reader, root["fence_margin"]);
  return fences;
}

}  // namespace

Fences load_fences(const std::filesystem::path& file) {
  return read_fences_file(YamlReader::open(file, fences_file_error));
}

Fences read_fences(const YamlReader& reader, const YAML::Node& root,
                   const std::filesystem::path& base_directory) {
  Fences fences;
  const YAML::Node node = root["fences"];
  if (node && node.IsScalar()) {
    const std::string file = reader.string(node, "fences");
    try {
      fences = load_fences(base_directory / file);
    } catch (const ProgramError& error) {
      reader.fail(node, "fences", error.what(), error.kind());
    }
  } else if (node) {
    read_fence_list(reader, node, fences);
  }
  if (root["fence_margin"]) {
    if (!node)
      reader.fail(root["fence_margin"], "fence_margin", "there are no fences to keep it from");
    fences.margin = read_margin(reader, root["fence_margin"]);
  }
  if (const YAML::Node guard = root["guard"]) {
    if (!node) reader.fail(guard, "guard", "there are no fences to guard against");
    if (!guard.IsSequence() || guard.size() == 0) {
      reader.fail(
          guard, "guard",
          "expected a list of guarded parts: teeth, bucket, bucket_pin, arm_pin, arm, boom");
    }
    fences.guard.clear();
    std::vector<std::string_view> names;
    for (const GuardedPart part : all_guarded_parts) names.push_back(name(part));
    for (std::size_t k = 0; k < guard.size(); ++k) {
      const std::string key = fmt::format("guard[{}]", k);
      const std::string part = reader.string(guard[k], key);
      const auto found = std::find(names.begin(), names.end(), part);
      if (found == names.end()) {
        const std::string_view nearest = nearest_name(part, names);
        reader.fail(
            guard[k], key,
            fmt::format("unknown guarded part '{}'{} (expected one of: teeth, bucket, "
                        "bucket_pin, arm_pin, arm, boom)",
                        part, nearest.empty() ? "" : fmt::format(": did you mean '{}'?", nearest)));
      }
      const GuardedPart chosen = all_guarded_parts[static_cast<std::size_t>(found - names.begin())];
      if (std::find(fences.guard.begin(), fences.guard.end(), chosen) == fences.guard.end()) {
        fences.guard.push_back(chosen);
      }
    }
  }
  return fences;
}

}  // namespace exmo
