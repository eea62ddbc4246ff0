// The design profile: a TIN cut by the arm plane, against known answers on the hand-made files
// of tests/data/landxml/ and against a slice of a random TIN computed here face by face, apart
// from the implementation; the site block's keys; and `exmo site profile`.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "exmo/exmo.hpp"

namespace {

using exmo::DesignProfile;
using exmo::DesignSurface;
using exmo::SitePose;

const std::string data_dir = std::string(EXMO_SOURCE_DIR) + "/tests/data/landxml/";
constexpr double degree = std::numbers::pi / 180.0;

DesignProfile profile_of(const std::string& file, const SitePose& pose) {
  return exmo::cut_profile(exmo::load_landxml_surface(data_dir + file, "Subgrade"), pose);
}

TEST(SiteProfile, APlaneAndABenchCutEastwards) {
  // The boom foot 1 m above the top of the slope, on the strip's centre line, facing east.
  const DesignProfile profile =
      profile_of("plane_bench_m.xml", {1000.0, 2005.0, 101.0, 90 * degree});
  ASSERT_EQ(profile.runs.size(), 1u);
  EXPECT_NEAR(profile.start_x(), 0.0, 1e-12);
  EXPECT_NEAR(profile.end_x(), 20.0, 1e-12);
  // The 10 % slope, the 1 m drop between x = 8 and 9, the flat bench.
  EXPECT_NEAR(*profile.height_at(0.0), -1.0, 1e-12);
  EXPECT_NEAR(*profile.height_at(4.0), -1.4, 1e-12);
  EXPECT_NEAR(*profile.height_at(8.0), -1.8, 1e-12);
  EXPECT_NEAR(*profile.height_at(8.5), -2.3, 1e-12);
  EXPECT_NEAR(*profile.height_at(9.0), -2.8, 1e-12);
  EXPECT_NEAR(*profile.height_at(20.0), -2.8, 1e-12);
  EXPECT_FALSE(profile.height_at(-0.001));
  EXPECT_FALSE(profile.height_at(20.001));
}

TEST(SiteProfile, HeadingWestMirrorsTheCut) {
  const DesignProfile east = profile_of("plane_bench_m.xml", {1000.0, 2005.0, 101.0, 90 * degree});
  const DesignProfile west = profile_of("plane_bench_m.xml", {1020.0, 2005.0, 101.0, -90 * degree});
  for (double x = 0.0; x <= 20.0; x += 0.25) {
    EXPECT_NEAR(*west.height_at(x), *east.height_at(20.0 - x), 1e-9) << x;
  }
}

TEST(SiteProfile, UsSurveyFeetCutLikeMetres) {
  const SitePose pose{1003.0, 1998.0, 100.0, 63 * degree};
  const DesignProfile metres = profile_of("plane_bench_m.xml", pose);
  const DesignProfile feet = profile_of("plane_bench_usft.xml", pose);
  ASSERT_FALSE(metres.empty());
  EXPECT_NEAR(feet.start_x(), metres.start_x(), 1e-6);
  EXPECT_NEAR(feet.end_x(), metres.end_x(), 1e-6);
  for (double x = metres.start_x() + 1e-3; x < metres.end_x(); x += 0.1) {
    EXPECT_NEAR(*feet.height_at(x), *metres.height_at(x), 1e-6) << x;
  }
}

TEST(SiteProfile, InvisibleFacesLeaveAGap) {
  const DesignProfile profile = profile_of("gap.xml", {1000.0, 2005.0, 100.0, 90 * degree});
  ASSERT_EQ(profile.runs.size(), 2u);
  EXPECT_NEAR(profile.runs[0].points.back().x(), 8.0, 1e-12);
  EXPECT_NEAR(profile.runs[1].points.front().x(), 12.0, 1e-12);
  EXPECT_NEAR(*profile.height_at(8.0), -0.4, 1e-12);
  EXPECT_FALSE(profile.height_at(8.001));
  EXPECT_FALSE(profile.height_at(10.0));
  EXPECT_FALSE(profile.height_at(11.999));
  EXPECT_NEAR(*profile.height_at(13.0), -0.65, 1e-12);
}

//! Where one face meets the vertical plane through `foot` along `heading`, found here by
//! intersecting the plane's line with each edge in plan (Cramer's rule): (x, y) at both ends.
struct Slice {
  double x0, y0, x1, y1;
};

std::optional<Slice> slice_face(const DesignSurface& surface,
                                const std::array<std::uint32_t, 3>& face, const SitePose& foot) {
  const Eigen::Vector2d origin(foot.easting, foot.northing);
  const Eigen::Vector2d along(std::sin(foot.heading), std::cos(foot.heading));
  std::vector<Eigen::Vector2d> hits;  // (x, elevation)
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d& p = surface.points[face[k]];
    const Eigen::Vector3d& q = surface.points[face[(k + 1) % 3]];
    const Eigen::Vector2d edge = (q - p).head<2>();
    const Eigen::Vector2d rhs = p.head<2>() - origin;
    // origin + x·along = p + t·edge  <=>  x·along − t·edge = p − origin
    const double det = along.x() * -edge.y() - along.y() * -edge.x();
    if (std::abs(det) < 1e-14) continue;  // the edge runs along the plane: its ends are hits
    const double x = (rhs.x() * -edge.y() - rhs.y() * -edge.x()) / det;
    const double t = (along.x() * rhs.y() - along.y() * rhs.x()) / det;
    if (t >= 0.0 && t <= 1.0) hits.emplace_back(x, p.z() + t * (q.z() - p.z()));
  }
  if (hits.size() < 2) return std::nullopt;
  auto low = hits[0], high = hits[0];
  for (const auto& hit : hits) {
    if (hit.x() < low.x()) low = hit;
    if (hit.x() > high.x()) high = hit;
  }
  if (high.x() - low.x() < 1e-12) return std::nullopt;
  return Slice{low.x(), low.y() - foot.elevation, high.x(), high.y() - foot.elevation};
}

//! The slices' y at x: of any slice that holds it (to 1e-9 m), none if none does.
std::optional<double> slice_height(const std::vector<Slice>& slices, double x) {
  for (const Slice& s : slices) {
    if (x >= s.x0 - 1e-9 && x <= s.x1 + 1e-9)
      return s.y0 + (x - s.x0) / (s.x1 - s.x0) * (s.y1 - s.y0);
  }
  return std::nullopt;
}

//! A jittered 24 x 24 grid of cells with random elevations and diagonals, around 5e6 m northing
//! as on a national grid, with one face in nine left out (invisible).
DesignSurface random_tin(std::mt19937& random) {
  std::uniform_real_distribution<double> jitter(-0.3, 0.3), elevation(95.0, 105.0), coin(0.0, 1.0);
  DesignSurface surface;
  surface.name = "random";
  constexpr int n = 25;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      surface.points.emplace_back(500000.0 + 2.0 * i + jitter(random),
                                  5000000.0 + 2.0 * j + jitter(random), elevation(random));
    }
  }
  for (int i = 0; i + 1 < n; ++i) {
    for (int j = 0; j + 1 < n; ++j) {
      const auto a = static_cast<std::uint32_t>(i * n + j), b = a + 1, c = a + n, d = c + 1;
      const bool flip = coin(random) < 0.5;
      for (const auto& face :
           flip ? std::vector<std::array<std::uint32_t, 3>>{{a, c, d}, {a, d, b}}
                : std::vector<std::array<std::uint32_t, 3>>{{a, c, b}, {b, c, d}}) {
        if (coin(random) > 1.0 / 9.0) surface.faces.push_back(face);
      }
    }
  }
  return surface;
}

TEST(SiteProfile, MatchesAnIndependentSliceOfARandomTinTo1e6) {
  std::mt19937 random(30);
  std::uniform_real_distribution<double> heading(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> inside(10.0, 38.0);
  int compared = 0, gaps = 0;
  for (int trial = 0; trial < 20; ++trial) {
    const DesignSurface surface = random_tin(random);
    const SitePose foot{500000.0 + inside(random), 5000000.0 + inside(random), 102.5,
                        heading(random)};
    const DesignProfile profile = exmo::cut_profile(surface, foot);
    std::vector<Slice> slices;
    for (const auto& face : surface.faces) {
      if (const auto slice = slice_face(surface, face, foot)) slices.push_back(*slice);
    }
    ASSERT_FALSE(slices.empty());
    for (double x = -60.0; x <= 60.0; x += 0.0731) {
      const auto expected = slice_height(slices, x);
      const auto got = profile.height_at(x);
      ASSERT_EQ(got.has_value(), expected.has_value()) << "trial " << trial << " x " << x;
      if (!got) {
        ++gaps;
        continue;
      }
      EXPECT_NEAR(*got, *expected, 1e-6) << "trial " << trial << " x " << x;
      ++compared;
    }
    // Every vertex of the profile lies on the slices.
    for (const auto& run : profile.runs) {
      for (const auto& vertex : run.points) {
        const auto on = slice_height(slices, vertex.x());
        ASSERT_TRUE(on) << "trial " << trial << " vertex x " << vertex.x();
        EXPECT_NEAR(vertex.y(), *on, 1e-6);
      }
    }
  }
  EXPECT_GT(compared, 5000);
  EXPECT_GT(gaps, 100);  // the plane leaves the surface, and crosses left-out faces
}

TEST(SiteProfile, APlaneAlongAnEdgeOrThroughAPointHasNoGap) {
  // The plane along the bench file's grid line at northing 2000 (the faces' south edges), and
  // through the points of the diagonal at easting 1008 to 1009.
  const DesignProfile edge = profile_of("plane_bench_m.xml", {1000.0, 2000.0, 100.0, 90 * degree});
  ASSERT_EQ(edge.runs.size(), 1u);
  EXPECT_NEAR(*edge.height_at(8.5), -1.3, 1e-12);
  const double diagonal = std::atan2(1.0, 10.0);  // from (1008, 2000) to (1009, 2010)
  const DesignProfile across = profile_of("plane_bench_m.xml", {1008.0, 2000.0, 100.0, diagonal});
  ASSERT_EQ(across.runs.size(), 1u);
  EXPECT_NEAR(across.start_x(), 0.0, 1e-9);
  EXPECT_NEAR(across.end_x(), std::hypot(1.0, 10.0), 1e-9);
}

TEST(SiteProfile, OverlappingFacesAreRefused) {
  DesignSurface surface;
  surface.name = "folded";
  surface.points = {{0, 0, 0}, {10, 0, 0}, {0, 10, 0}, {2, -1, 1}, {12, -1, 1}, {2, 9, 1}};
  surface.faces = {{0, 1, 2}, {3, 4, 5}};
  try {
    exmo::cut_profile(surface, {0.0, 1.0, 0.0, 90 * degree});
    FAIL() << "no error";
  } catch (const exmo::Error& error) {
    EXPECT_EQ(std::string(error.what()),
              "surface 'folded': faces 1 and 2 overlap in plan at station x = 2 m; a TIN has "
              "one elevation per plan position");
  }
}

TEST(SiteProfile, StationsRunFromToEveryStepAndEndAtTo) {
  const DesignProfile profile = profile_of("gap.xml", {1000.0, 2005.0, 100.0, 90 * degree});
  const auto stations = exmo::sample_profile(profile, nullptr, 7.0, 12.5, 1.0);
  ASSERT_EQ(stations.size(), 7u);
  const double xs[] = {7.0, 8.0, 9.0, 10.0, 11.0, 12.0, 12.5};
  for (std::size_t k = 0; k < stations.size(); ++k) {
    EXPECT_DOUBLE_EQ(stations[k].x, xs[k]);
    EXPECT_FALSE(stations[k].existing);
  }
  EXPECT_NEAR(*stations[1].design, -0.4, 1e-12);
  EXPECT_FALSE(stations[2].design);
  EXPECT_FALSE(stations[4].design);
  EXPECT_NEAR(*stations[5].design, -0.6, 1e-12);
  // A step that divides the span ends exactly at to, once.
  EXPECT_EQ(exmo::sample_profile(profile, nullptr, 0.0, 1.0, 0.1).size(), 11u);
}

std::string sample_error(double from, double to, double step) {
  try {
    exmo::sample_profile({}, nullptr, from, to, step);
  } catch (const exmo::Error& error) {
    return error.what();
  }
  return {};
}

TEST(SiteProfile, BadStationsAreRefusedNamingTheLimit) {
  EXPECT_EQ(sample_error(2.0, 2.0, 0.1), "profile stations: from x = 2 m must be below to x = 2 m");
  EXPECT_EQ(sample_error(0.0, 2.0, 0.0), "profile stations: the step must be positive, got 0 m");
  EXPECT_EQ(sample_error(0.0, 2000.0, 0.001),
            "profile stations: a step of 0.001 m from 0 to 2000 m gives more than 1000000 "
            "stations; take a larger step or a shorter span");
}

//! A site block, with `design` relative to tests/data/landxml/.
std::string site_error(const std::string& text) {
  try {
    exmo::parse_site(text, data_dir, "site.yaml");
  } catch (const exmo::ProgramError& error) {
    return error.what();
  }
  return {};
}

TEST(SiteProfile, TheSiteBlockIsReadWithUnits) {
  const exmo::Site site = exmo::parse_site(
      "method: grade\n"
      "site:\n"
      "  design: two_surfaces.xml\n"
      "  surface: Subgrade\n"
      "  existing: Existing\n"
      "  machine: {easting: 5123.4 m, northing: 28757.2 usft, elevation: 102500 mm, heading: "
      "\"63 deg\"}\n",
      data_dir, "site.yaml");
  EXPECT_EQ(site.design, std::filesystem::path(data_dir) / "two_surfaces.xml");
  EXPECT_EQ(site.surface, "Subgrade");
  EXPECT_EQ(site.existing, "Existing");
  EXPECT_DOUBLE_EQ(site.machine.easting, 5123.4);
  EXPECT_NEAR(site.machine.northing, 28757.2 * 1200.0 / 3937.0, 1e-9);
  EXPECT_DOUBLE_EQ(site.machine.elevation, 102.5);
  EXPECT_DOUBLE_EQ(site.machine.heading, 63 * degree);
  // Without `existing`, none: the machine's ground_y stands for it.
  EXPECT_FALSE(exmo::parse_site("site: {design: gap.xml, surface: Subgrade, machine: {easting: 1, "
                                "northing: 2, elevation: 3, heading: 0}}",
                                data_dir)
                   .existing);
}

TEST(SiteProfile, ABadSiteBlockNamesTheKeyAndTheLine) {
  const std::string site =
      "site:\n"
      "  design: {}\n"
      "  surface: Subgrade\n"
      "  machine: {{easting: 1000, northing: 2005, elevation: 101, {}: 90 deg}}\n";
  EXPECT_EQ(site_error(fmt::format(fmt::runtime(site), "gap.xml", "heading")), "");
  EXPECT_EQ(site_error(fmt::format(fmt::runtime(site), "nothere.xml", "heading")),
            "site.yaml:2: site.design: no LandXML file '" + data_dir + "nothere.xml'");
  EXPECT_EQ(site_error(fmt::format(fmt::runtime(site), "gap.xml", "headng")),
            "site.yaml:4: site.machine.headng: unknown key (did you mean heading? expected one "
            "of: easting, northing, elevation, heading)");
  EXPECT_EQ(site_error("site: {design: gap.xml, surface: Subgrade, machine: {easting: 1 km, "
                       "northing: 2, elevation: 3, heading: 0}}"),
            "site.yaml:1: site.machine.easting: unknown unit 'km' in '1 km': expected a site "
            "coordinate (a number in SI, or a string with a unit: mm, cm, m, in, ft, usft)");
  EXPECT_EQ(site_error("site: {design: gap.xml, machine: {}}"),
            "site.yaml:1: site.surface: missing required key");
  EXPECT_EQ(site_error("program: 1\n"), "site.yaml:1: site: missing required key");
}

TEST(SiteProfile, ASitesProfilesComeFromOneFile) {
  exmo::Site site;
  site.design = data_dir + "two_surfaces.xml";
  site.surface = "Subgrade";
  site.existing = "Existing";
  site.machine = {1000.0, 2005.0, 101.0, 90 * degree};
  const exmo::SiteProfiles profiles = exmo::cut_site_profiles(site);
  EXPECT_NEAR(*profiles.design.height_at(2.0), -1.2, 1e-12);
  ASSERT_TRUE(profiles.existing);
  // Across the existing ground's west face, from 101.25 at x = 0 to its centre point's 100.4.
  EXPECT_NEAR(*profiles.existing->height_at(2.0), 0.25 - 0.085 * 2.0, 1e-12);
  EXPECT_NEAR(*profiles.existing->height_at(15.0), -0.6 - 0.115 * 5.0, 1e-12);

  site.machine.northing = 3000.0;  // far north of the surfaces: the plane misses them
  try {
    exmo::cut_site_profiles(site);
    FAIL() << "no error";
  } catch (const exmo::Error& error) {
    EXPECT_EQ(error.kind(), exmo::ErrorKind::Unreachable);
    EXPECT_EQ(std::string(error.what()),
              data_dir +
                  "two_surfaces.xml: the arm plane (heading 90 deg from the boom foot at easting "
                  "1000.000 m, northing 3000.000 m) does not cross surface 'Subgrade'");
  }
}

const std::string profile_command =
    "site profile " + data_dir +
    "two_surfaces.xml --surface Subgrade --existing Existing --easting 1000 --northing \"2005 "
    "m\" --elevation 101 --heading \"90 deg\"";

TEST(SiteProfile, TheCliPrintsATable) {
  const auto run = exmo::testing::run_cli(profile_command + " --from 0 --to 2 --step 1");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.out,
            "     x [m]   design y [m]   existing y [m]\n"
            "     0.000         -1.000            0.250\n"
            "     1.000         -1.100            0.165\n"
            "     2.000         -1.200            0.080\n");
}

TEST(SiteProfile, TheCliPrintsJsonWithNullInAGap) {
  const auto run = exmo::testing::run_cli(
      "site profile " + data_dir +
      "gap.xml --surface Subgrade --easting 1000 --northing 2005 --elevation 100 --heading 90deg "
      "--step 2 --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto stations = nlohmann::json::parse(run.out).at("stations");
  // Without --from and --to, the design's extent along the plane: x = 0 to 16.
  ASSERT_EQ(stations.size(), 9u);
  for (std::size_t k = 0; k < stations.size(); ++k) {
    const double x = 2.0 * static_cast<double>(k);
    EXPECT_NEAR(stations[k].at("x").get<double>(), x, 1e-9);
    EXPECT_TRUE(stations[k].at("existing").is_null());
    if (x > 8.0 && x < 12.0) {
      EXPECT_TRUE(stations[k].at("design").is_null()) << x;
    } else {
      EXPECT_NEAR(stations[k].at("design").get<double>(), -0.05 * x, 1e-12) << x;
    }
  }
}

TEST(SiteProfile, TheCliNamesABadArgument) {
  const auto missing = exmo::testing::run_cli(
      "site profile " + data_dir +
      "two_surfaces.xml --surface Subgrad --easting 1000 --northing 2005 --elevation 101 "
      "--heading 0");
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_EQ(missing.err, "exmo: " + data_dir +
                             "two_surfaces.xml: no Surface named 'Subgrad' (its surfaces: "
                             "'Subgrade', 'Existing')\n");
  const auto step = exmo::testing::run_cli(profile_command + " --step -1");
  EXPECT_EQ(step.exit_code, 2);
  EXPECT_EQ(step.err, "exmo: --step: profile stations: the step must be positive, got -1 m\n");
  const auto unit = exmo::testing::run_cli(profile_command + " --from \"3 kg\"");
  EXPECT_EQ(unit.exit_code, 2);
  EXPECT_EQ(unit.err,
            "exmo: --from: unknown unit 'kg' in '3 kg': expected a length (a number in SI, or a "
            "string with a unit: mm, cm, m, in, ft)\n");
}

}  // namespace
