#include "exmo/io/landxml.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <fstream>
#include <optional>
#include <pugixml.hpp>
#include <sstream>
#include <string_view>
#include <unordered_map>

namespace exmo {
namespace {

//! A face is degenerate when its height over its longest edge, in plan, is below this: its points
//! lie on one line, so it has no elevation of its own.
constexpr double degenerate_face_ratio{1e-12};

//! The file's text and its parse, for messages that name a line.
class LandXmlText {
 public:
  explicit LandXmlText(const std::filesystem::path& file) : file_(file.string()) {
    if (std::error_code error; std::filesystem::is_directory(file, error)) {
      throw LandXmlError(fmt::format("{}: is a folder, not a LandXML file", file_),
                         ErrorKind::Syntax, ErrorContext::in_file(file_));
    }
    std::ifstream in(file, std::ios::binary);
    if (!in) {
      throw LandXmlError(fmt::format("{}: cannot open the LandXML file", file_), ErrorKind::Syntax,
                         ErrorContext::in_file(file_));
    }
    std::ostringstream read;
    read << in.rdbuf();
    if (in.bad()) {
      throw LandXmlError(fmt::format("{}: cannot read the file (an input/output error)", file_),
                         ErrorKind::Syntax, ErrorContext::in_file(file_));
    }
    text_ = std::move(read).str();
    const pugi::xml_parse_result parsed = document_.load_buffer(text_.data(), text_.size());
    if (!parsed) {
      const auto offset = static_cast<std::size_t>(parsed.offset);
      throw LandXmlError(fmt::format("{}:{}: malformed XML at byte {}: {}", file_, line_at(offset),
                                     offset, parsed.description()),
                         ErrorKind::Syntax, ErrorContext::in_file(file_, line_at(offset)));
    }
  }

  const pugi::xml_document& document() const { return document_; }

  //! Refuses the file: "file:line: what", `node` giving the line.
  [[noreturn]] void fail(const pugi::xml_node& node, const std::string& key,
                         const std::string& what) const {
    const std::ptrdiff_t offset = node ? node.offset_debug() : -1;
    const int line = offset >= 0 ? line_at(static_cast<std::size_t>(offset)) : 0;
    const std::string where = line > 0 ? fmt::format("{}:{}", file_, line) : file_;
    throw LandXmlError(fmt::format("{}: {}", where, what), ErrorKind::Value,
                       ErrorContext::in_file(file_, line, key));
  }

 private:
  int line_at(std::size_t offset) const {
    const auto end = text_.begin() + static_cast<std::ptrdiff_t>(std::min(offset, text_.size()));
    return 1 + static_cast<int>(std::count(text_.begin(), end, '\n'));
  }

  std::string file_;
  std::string text_;
  pugi::xml_document document_;
};

//! Metres per unit of the file's Units/Metric or Units/Imperial @linearUnit.
double metres_per_unit(const LandXmlText& xml, const pugi::xml_node& root) {
  const pugi::xml_node units = root.child("Units");
  if (!units) {
    xml.fail(root, "Units",
             "LandXML has no Units element (Units/Metric or Units/Imperial with a linearUnit); "
             "without it the lengths have no unit");
  }
  pugi::xml_node system = units.child("Metric");
  if (!system) system = units.child("Imperial");
  const pugi::xml_attribute unit = system.attribute("linearUnit");
  if (!unit) {
    xml.fail(system ? system : units, "Units",
             "Units has no Metric or Imperial element with a linearUnit");
  }
  constexpr std::pair<std::string_view, double> known[] = {
      {"meter", 1.0}, {"foot", 0.3048}, {"USSurveyFoot", 1200.0 / 3937.0}};
  for (const auto& [name, metres] : known) {
    if (unit.value() == name) return metres;
  }
  xml.fail(system, "Units",
           fmt::format("Units/{} linearUnit '{}' is not read (expected meter, foot or "
                       "USSurveyFoot)",
                       system.name(), unit.value()));
}

//! The first three whitespace-separated words of `text`, and whether there are exactly three:
//! without a vector, since a TIN has a hundred thousand points and faces.
struct ThreeWords {
  std::array<std::string_view, 3> words;
  bool exactly_three{false};
  std::string_view operator[](std::size_t k) const { return words[k]; }
};

ThreeWords three_words(std::string_view text) {
  ThreeWords out;
  std::size_t count = 0, at = 0;
  while (true) {
    at = text.find_first_not_of(" \t\r\n", at);
    if (at == std::string_view::npos) break;
    const std::size_t end = std::min(text.find_first_of(" \t\r\n", at), text.size());
    if (count == 3) return out;  // a fourth word
    out.words[count++] = text.substr(at, end - at);
    at = end;
  }
  out.exactly_three = count == 3;
  return out;
}

std::optional<double> number_of(std::string_view word) {
  double value = 0.0;
  const auto [end, error] = std::from_chars(word.data(), word.data() + word.size(), value);
  if (error != std::errc{} || end != word.data() + word.size() || !std::isfinite(value)) {
    return std::nullopt;
  }
  return value;
}

bool degenerate_in_plan(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const Eigen::Vector3d& c) {
  const Eigen::Vector2d ab = (b - a).head<2>(), ac = (c - a).head<2>(), bc = (c - b).head<2>();
  const double longest = std::max({ab.squaredNorm(), ac.squaredNorm(), bc.squaredNorm()});
  const double doubled_area = std::abs(ab.x() * ac.y() - ab.y() * ac.x());
  return doubled_area <= degenerate_face_ratio * longest;
}

DesignSurface read_surface(const LandXmlText& xml, const pugi::xml_node& surface,
                           const std::string& name, double metres) {
  const std::string where = fmt::format("Surface '{}'", name);
  const pugi::xml_node definition = surface.child("Definition");
  if (!definition) xml.fail(surface, name, where + " has no Definition");
  if (std::string_view(definition.attribute("surfType").value()) != "TIN") {
    xml.fail(definition, name,
             fmt::format("{} Definition surfType '{}' is not read (exmo reads TIN surfaces)", where,
                         definition.attribute("surfType").value()));
  }
  DesignSurface out;
  out.name = name;
  std::unordered_map<std::string_view, std::uint32_t> index_of;
  for (const pugi::xml_node point : definition.child("Pnts").children("P")) {
    const std::string_view id = point.attribute("id").value();
    if (id.empty()) xml.fail(point, name, where + " Pnts/P has no id");
    const ThreeWords words = three_words(point.child_value());
    std::optional<double> values[3];
    for (std::size_t k = 0; k < 3 && words.exactly_three; ++k) values[k] = number_of(words[k]);
    if (!values[0] || !values[1] || !values[2]) {
      xml.fail(point, name,
               fmt::format("{} Pnts/P id '{}': expected three numbers 'northing easting "
                           "elevation', got '{}'",
                           where, id, point.child_value()));
    }
    if (!index_of.emplace(id, static_cast<std::uint32_t>(out.points.size())).second) {
      xml.fail(point, name, fmt::format("{} Pnts/P id '{}' is given twice", where, id));
    }
    out.points.emplace_back(*values[1] * metres, *values[0] * metres, *values[2] * metres);
  }
  std::size_t number = 0;  // 1-based, across the Definition's Faces, as messages name faces
  for (const pugi::xml_node face : definition.child("Faces").children("F")) {
    ++number;
    const ThreeWords words = three_words(face.child_value());
    if (!words.exactly_three) {
      xml.fail(face, name,
               fmt::format("{} Faces/F {}: expected three point ids, got '{}'", where, number,
                           face.child_value()));
    }
    std::array<std::uint32_t, 3> corners{};
    for (std::size_t k = 0; k < 3; ++k) {
      const auto found = index_of.find(words[k]);
      if (found == index_of.end()) {
        xml.fail(face, name,
                 fmt::format("{} Faces/F {}: point id '{}' is not in its Pnts", where, number,
                             words[k]));
      }
      corners[k] = found->second;
    }
    if (std::string_view(face.attribute("i").value()) == "1") continue;  // no design there
    if (corners[0] == corners[1] || corners[1] == corners[2] || corners[0] == corners[2] ||
        degenerate_in_plan(out.points[corners[0]], out.points[corners[1]],
                           out.points[corners[2]])) {
      xml.fail(face, name,
               fmt::format("{} Faces/F {}: a degenerate face, points {}, {} and {} lie on one "
                           "line in plan",
                           where, number, words[0], words[1], words[2]));
    }
    out.faces.push_back(corners);
  }
  return out;
}

}  // namespace

std::vector<DesignSurface> load_landxml_surfaces(const std::filesystem::path& file,
                                                 const std::vector<std::string>& names) {
  const LandXmlText xml(file);
  const pugi::xml_node root = xml.document().child("LandXML");
  if (!root) xml.fail(xml.document().first_child(), "LandXML", "no LandXML root element");
  const double metres = metres_per_unit(xml, root);
  std::vector<DesignSurface> surfaces;
  for (const std::string& name : names) {
    const pugi::xml_node surface =
        root.child("Surfaces").find_child_by_attribute("Surface", "name", name.c_str());
    if (!surface) {
      std::string known;
      for (const pugi::xml_node other : root.child("Surfaces").children("Surface")) {
        known += fmt::format("{}'{}'", known.empty() ? "" : ", ", other.attribute("name").value());
      }
      xml.fail(pugi::xml_node(), name,
               fmt::format("no Surface named '{}' (its surfaces: {})", name,
                           known.empty() ? "none" : known));
    }
    surfaces.push_back(read_surface(xml, surface, name, metres));
  }
  return surfaces;
}

DesignSurface load_landxml_surface(const std::filesystem::path& file, const std::string& name) {
  return std::move(load_landxml_surfaces(file, {name}).front());
}

}  // namespace exmo
