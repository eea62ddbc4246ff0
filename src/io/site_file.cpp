#include "exmo/io/site_file.hpp"

#include <fmt/format.h>

#include <numbers>

#include "exmo/io/landxml.hpp"
#include "exmo/io/program_file.hpp"
#include "io/site_reader.hpp"

namespace exmo {

Site read_site(const YamlReader& reader, const YAML::Node& node,
               const std::filesystem::path& base_directory) {
  reader.expect_keys(node, "site", {"design", "surface", "machine"}, {"existing"});
  Site site;
  const std::string design = reader.string(node["design"], "site.design");
  site.design = base_directory / design;
  if (std::error_code error; !std::filesystem::is_regular_file(site.design, error)) {
    reader.fail(node["design"], "site.design",
                fmt::format("no LandXML file '{}'", site.design.string()));
  }
  site.surface = reader.string(node["surface"], "site.surface");
  if (site.surface.empty()) reader.fail(node["surface"], "site.surface", "the name is empty");
  if (node["existing"]) {
    site.existing = reader.string(node["existing"], "site.existing");
    if (site.existing->empty()) reader.fail(node["existing"], "site.existing", "the name is empty");
  }
  const YAML::Node machine = node["machine"];
  reader.expect_keys(machine, "site.machine", {"easting", "northing", "elevation", "heading"}, {});
  site.machine.easting =
      reader.quantity(machine["easting"], "site.machine.easting", Dimension::Coordinate);
  site.machine.northing =
      reader.quantity(machine["northing"], "site.machine.northing", Dimension::Coordinate);
  site.machine.elevation =
      reader.quantity(machine["elevation"], "site.machine.elevation", Dimension::Coordinate);
  site.machine.heading =
      reader.quantity(machine["heading"], "site.machine.heading", Dimension::Angle);
  return site;
}

Site parse_site(const std::string& text, const std::filesystem::path& base_directory,
                const std::string& origin) {
  const auto thrower = [](const std::string& message, ErrorKind kind, const ErrorContext& context) {
    throw ProgramError(message, kind, context);
  };
  const YamlReader reader = YamlReader::parse(text, origin, thrower);
  if (!reader.root().IsMap())
    reader.fail(reader.root(), "", "expected a map of keys", ErrorKind::Key);
  const YAML::Node node = reader.root()["site"];
  if (!node) reader.fail(reader.root(), "site", "missing required key", ErrorKind::Key);
  return read_site(reader, node, base_directory);
}

SiteProfiles cut_site_profiles(const Site& site) {
  std::vector<std::string> names{site.surface};
  if (site.existing) names.push_back(*site.existing);
  const std::vector<DesignSurface> surfaces = load_landxml_surfaces(site.design, names);
  SiteProfiles profiles{cut_profile(surfaces[0], site.machine), std::nullopt};
  if (profiles.design.empty()) {
    throw Error(ErrorKind::Unreachable,
                fmt::format("{}: the arm plane (heading {:.6g} deg from the boom foot at easting "
                            "{:.3f} m, northing {:.3f} m) does not cross surface '{}'",
                            site.design.string(), site.machine.heading * 180.0 / std::numbers::pi,
                            site.machine.easting, site.machine.northing, site.surface),
                ErrorContext::in_file(site.design.string(), 0, "surface"));
  }
  if (site.existing) profiles.existing = cut_profile(surfaces[1], site.machine);
  return profiles;
}

}  // namespace exmo
