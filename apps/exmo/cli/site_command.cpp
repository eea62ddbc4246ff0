// exmo site profile: a LandXML design surface cut by the arm plane.
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <nlohmann/json.hpp>

#include "cli/commands.hpp"
#include "errors.hpp"

namespace exmo::cli {
namespace {

//! Stations every 10 cm when --step is not given: finer than a bucket's width, and a 10 m reach
//! is 100 rows.
constexpr const char* default_step{"0.1 m"};

struct ProfileArguments {
  std::string file, surface, existing;
  std::string easting, northing, elevation, heading;
  std::string from, to, step{default_step};
  bool as_json{false};
};

double quantity_of(const std::string& option, const std::string& text, Dimension dimension) {
  return parse_list(option, text, 1, dimension)[0];
}

nlohmann::json station_json(const ProfileStation& station) {
  const auto value = [](const std::optional<double>& y) {
    return y ? nlohmann::json(*y) : nlohmann::json(nullptr);
  };
  return {
      {"x", station.x}, {"design", value(station.design)}, {"existing", value(station.existing)}};
}

void print_table(const std::vector<ProfileStation>& stations, bool with_existing) {
  const auto cell = [](const std::optional<double>& y) {
    return y ? fmt::format("{:.3f}", *y) : std::string("-");
  };
  fmt::print("{:>10} {:>14}{}\n", "x [m]", "design y [m]",
             with_existing ? "   existing y [m]" : "");
  for (const ProfileStation& station : stations) {
    fmt::print("{:>10.3f} {:>14}", station.x, cell(station.design));
    if (with_existing) fmt::print(" {:>16}", cell(station.existing));
    fmt::print("\n");
  }
}

void run_profile(const ProfileArguments& a) {
  Site site;
  site.design = a.file;
  site.surface = a.surface;
  if (!a.existing.empty()) site.existing = a.existing;
  site.machine = {quantity_of("--easting", a.easting, Dimension::Coordinate),
                  quantity_of("--northing", a.northing, Dimension::Coordinate),
                  quantity_of("--elevation", a.elevation, Dimension::Coordinate),
                  quantity_of("--heading", a.heading, Dimension::Angle)};
  const SiteProfiles profiles = cut_site_profiles(site);
  const double from =
      a.from.empty() ? profiles.design.start_x() : quantity_of("--from", a.from, Dimension::Length);
  const double to =
      a.to.empty() ? profiles.design.end_x() : quantity_of("--to", a.to, Dimension::Length);
  const double step = quantity_of("--step", a.step, Dimension::Length);
  std::vector<ProfileStation> stations;
  try {
    stations = sample_profile(profiles.design, profiles.existing ? &*profiles.existing : nullptr,
                              from, to, step);
  } catch (const Error& error) {
    const std::string option = error.key() == "step" ? "--step" : "--from/--to";
    throw app::UsageError(fmt::format("{}: {}", option, error.what()),
                          ErrorContext::at_key(option));
  }
  if (a.as_json) {
    nlohmann::json rows = nlohmann::json::array();
    for (const ProfileStation& station : stations) rows.push_back(station_json(station));
    std::cout << nlohmann::json{{"stations", rows}}.dump(2) << "\n";
  } else {
    print_table(stations, site.existing.has_value());
  }
}

}  // namespace

std::vector<Command> add_site(CLI::App& app) {
  auto a = std::make_shared<ProfileArguments>();
  auto* site = app.add_subcommand("site", "a site's LandXML design surfaces in the arm plane");
  site->require_subcommand(1);
  auto* profile = site->add_subcommand(
      "profile", "the design surface cut by the arm plane: station x, design y, existing y");
  profile->add_option("design", a->file, "LandXML file")->required();
  profile->add_option("--surface", a->surface, "the design surface's name")->required();
  profile->add_option("--existing", a->existing, "the existing ground's surface in the same file");
  profile->add_option("--easting", a->easting, "the boom foot's easting (m, or with units)")
      ->required();
  profile->add_option("--northing", a->northing, "the boom foot's northing (m, or with units)")
      ->required();
  profile
      ->add_option("--elevation", a->elevation,
                   "the boom foot's elevation, the machine's y = 0 (m, or with units)")
      ->required();
  profile
      ->add_option("--heading", a->heading,
                   "azimuth of the arm plane's +x, clockwise from north (rad, or with units)")
      ->required();
  profile->add_option("--from", a->from,
                      "first station x (m, or with units; default: where the plane enters the "
                      "design surface)");
  profile->add_option("--to", a->to,
                      "last station x (default: where the plane leaves the design surface)");
  profile->add_option("--step", a->step, "distance between stations")->capture_default_str();
  profile->add_flag("--json", a->as_json, "print JSON");
  return {{profile, [a] { run_profile(*a); }}};
}

}  // namespace exmo::cli
