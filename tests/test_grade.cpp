// method: grade, held to the bars against the design re-read here from its LandXML file:
// no sample of the table below the design by more than grade_tolerance (5 mm), the last pass
// within it of the design at every station it reaches, corners included; the passes at most
// depth_per_pass apart, their areas the soil between existing ground and design; and the inputs
// it cannot dig refused naming their stations.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "cli_run.hpp"
#include "exmo/exmo.hpp"

namespace {

const std::string source_dir = EXMO_SOURCE_DIR;
const std::string example_file = source_dir + "/examples/site/grade.yaml";

std::string read_file(const std::string& file) {
  std::ifstream in(file);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

//! The design profile of a program's site, cut here from the file again.
exmo::DesignProfile design_of(const exmo::Site& site, const std::string& surface) {
  return exmo::cut_profile(exmo::load_landxml_surface(site.design, surface), site.machine);
}

//! The example's text with `from` replaced by `to`.
std::string example_with(const std::string& from, const std::string& to) {
  std::string text = read_file(example_file);
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

std::string grade_error(const std::string& text) {
  try {
    exmo::parse_program(text, source_dir + "/examples/site", "grade.yaml");
  } catch (const exmo::Error& error) {
    return error.what();
  }
  return "(no error)";
}

//! The bars of the issue on a planned grade, against the design and the existing ground read
//! here: returns how many rows of the last pass were checked.
int expect_bars(const exmo::Program& program, const exmo::CyclePlan& planned,
                const exmo::DesignProfile& design, const exmo::DesignProfile* existing) {
  const exmo::GradeProgram& grade = program.grade();
  const double tolerance = grade.grade_tolerance;
  const auto& rows = planned.plan.table.rows;
  // No sample below the design by more than the tolerance.
  double overdig = 0.0;
  for (const exmo::SetPoint& row : rows) {
    if (const auto y = design.height_at(row.tool.x)) overdig = std::max(overdig, *y - row.tool.y);
  }
  EXPECT_LE(overdig, tolerance);
  // The last pass: along the design within the tolerance, from from_x to to_x.
  int last = 0;
  for (const exmo::CyclePart& part : planned.parts) {
    if (part.kind == exmo::CyclePartKind::Pass) last = std::max(last, part.pass);
  }
  int checked = 0;
  double low_x = 1e9, high_x = -1e9;
  for (const exmo::CyclePart& part : planned.parts) {
    if (part.kind != exmo::CyclePartKind::Pass || part.pass != last) continue;
    for (const exmo::SetPoint& row : rows) {
      if (row.t < part.start_time - 1e-9 || row.t > part.end_time + 1e-9) continue;
      const auto y = design.height_at(row.tool.x);
      EXPECT_TRUE(y) << "x " << row.tool.x;
      if (!y) continue;
      EXPECT_LE(std::abs(row.tool.y - *y), tolerance) << "t " << row.t << " x " << row.tool.x;
      low_x = std::min(low_x, row.tool.x);
      high_x = std::max(high_x, row.tool.x);
      ++checked;
    }
  }
  EXPECT_NEAR(low_x, grade.to_x, 1e-6);
  EXPECT_NEAR(high_x, grade.from_x, 1e-6);
  // Each pass at most depth_per_pass deeper than the ground or the pass before, never below the
  // design: the area of soil between the existing ground and the design, integrated here on a
  // fine grid, is what the passes cut together.
  const auto ground = [&](double x) {
    return existing ? existing->height_at(x).value() : program.machine.ground_y;
  };
  double soil = 0.0;
  constexpr int steps = 20000;
  for (int k = 0; k < steps; ++k) {
    const double x = grade.to_x + (grade.from_x - grade.to_x) * (k + 0.5) / steps;
    soil += std::max(0.0, ground(x) - *design.height_at(x)) * (grade.from_x - grade.to_x) / steps;
  }
  const auto& summary = *planned.plan.summary.grade;
  double cut = 0.0;
  for (const double area : summary.pass_areas) {
    EXPECT_GT(area, 0.0);
    EXPECT_LE(area, grade.depth_per_pass * (grade.from_x - grade.to_x) + 1e-9);
    cut += area;
  }
  EXPECT_NEAR(cut, soil, 1e-6 + 1e-6 * soil);
  EXPECT_LE(summary.max_overdig, tolerance);
  EXPECT_NEAR(summary.max_overdig, overdig, 1e-12);
  EXPECT_LE(summary.max_deviation, tolerance);
  EXPECT_LE(summary.rms_deviation, summary.max_deviation);
  return checked;
}

TEST(Grade, TheExampleDigsToTheDesignWithoutOverdig) {
  const exmo::Program program = exmo::load_program(example_file);
  const exmo::CyclePlan planned = exmo::plan_grade_parts(program);
  const exmo::Site& site = program.grade().site;
  const exmo::DesignProfile design = design_of(site, "Subgrade");
  const exmo::DesignProfile existing = design_of(site, "Existing");
  EXPECT_GT(expect_bars(program, planned, design, &existing), 500);
  // The deepest cut, 0.372 m under the formation's far corner (x = 2.4 m), takes 3 passes.
  EXPECT_EQ(planned.plan.summary.grade->pass_areas.size(), 3u);
  // Through the formation's corners at x = 1.6 and 2.4 m the last pass stays on the design.
  const auto& rows = planned.plan.table.rows;
  for (const double corner : {1.6, 2.4}) {
    const auto nearest =
        std::min_element(rows.begin(), rows.end(), [&](const auto& a, const auto& b) {
          return std::abs(a.tool.x - corner) + std::abs(a.tool.y + 1.35) <
                 std::abs(b.tool.x - corner) + std::abs(b.tool.y + 1.35);
        });
    EXPECT_LT(std::abs(nearest->tool.x - corner), 0.01) << corner;
    EXPECT_LE(std::abs(nearest->tool.y + 1.35), program.grade().grade_tolerance) << corner;
  }
  EXPECT_EQ(planned.plan.summary.method, "grade");
}

TEST(Grade, APlaneAndABenchInMetresAndUsSurveyFeetGradeAlike) {
  exmo::Plan plans[2];
  int k = 0;
  for (const char* file : {"plane_bench_m.xml", "plane_bench_usft.xml"}) {
    // From x = 2.0 m on the 45° drop to 1.2 m on the 10 % slope, over the convex corner between
    // them at x = 1.5 m, which a rounded pass cuts below, from the machine's ground_y.
    std::string text = example_with(
        "  design: design.xml\n  surface: Subgrade\n  existing: Existing\n  machine: {easting: "
        "5123.4 m, northing: 8765.2 m, elevation: 102.5 m, heading: \"63 deg\"}\n",
        std::string("  design: ../../tests/data/landxml/") + file +
            "\n  surface: Subgrade\n  machine: {easting: 1006.5 m, northing: 2005 m, "
            "elevation: 100.3 m, heading: \"90 deg\"}\n");
    text.replace(text.find("from_x: 2.7 m"), 13, "from_x: 2.0 m");
    text.replace(text.find("to_x: 1.5 m"), 11, "to_x: 1.2 m");
    const exmo::Program program = exmo::parse_program(text, source_dir + "/examples/site");
    const exmo::CyclePlan planned = exmo::plan_grade_parts(program);
    const exmo::DesignProfile design = design_of(program.grade().site, "Subgrade");
    EXPECT_GT(expect_bars(program, planned, design, nullptr), 300) << file;
    // The corner is cut below, within the tolerance: the bar is met, not by a margin of nothing.
    EXPECT_GT(planned.plan.summary.grade->max_overdig, 0.001) << file;
    EXPECT_EQ(planned.plan.summary.grade->pass_areas.size(), 5u) << file;
    plans[k++] = planned.plan;
  }
  // The feet are given to 9 decimals, so the stations differ by nanometres: the passes cut the
  // same soil, and the timing differs only where a corner's blend meets a station.
  const auto& metres = *plans[0].summary.grade;
  const auto& feet = *plans[1].summary.grade;
  ASSERT_EQ(metres.pass_areas.size(), feet.pass_areas.size());
  for (std::size_t k = 0; k < metres.pass_areas.size(); ++k) {
    EXPECT_NEAR(metres.pass_areas[k], feet.pass_areas[k], 1e-6) << "pass " << k + 1;
  }
  // The samples fall at other places of the rounded corner: its depth agrees to 0.1 mm.
  EXPECT_NEAR(metres.max_overdig, feet.max_overdig, 1e-4);
  EXPECT_NEAR(plans[0].summary.duration, plans[1].summary.duration,
              0.01 * plans[0].summary.duration);
}

TEST(Grade, ASpanWithNoDesignIsRefusedNamingItsStations) {
  // gap.xml's invisible faces leave no design from easting 1008 to 1012 m: from the boom foot
  // at easting 1007 m, x = 1 to 5 m.
  const std::string gap = example_with(
      "  design: design.xml\n  surface: Subgrade\n  existing: Existing\n  machine: {easting: "
      "5123.4 m, northing: 8765.2 m, elevation: 102.5 m, heading: \"63 deg\"}\n",
      "  design: ../../tests/data/landxml/gap.xml\n  surface: Subgrade\n  machine: {easting: "
      "1006 m, northing: 2005 m, elevation: 101 m, heading: \"90 deg\"}\n");
  EXPECT_EQ(grade_error(gap),
            "grade.yaml:12: site.surface: surface 'Subgrade' has no design from x = 2.000 to "
            "2.700 m, within the cut from x = 1.500 to 2.700 m");
}

TEST(Grade, ADesignOutOfReachIsRefusedNamingItsStations) {
  EXPECT_EQ(grade_error(example_with("from_x: 2.7 m", "from_x: 4.4 m")),
            "grade.yaml:12: site.surface: the design from x = 2.840 to 4.400 m is out of reach "
            "at every cutting angle in [0, 1.2] rad");
}

TEST(Grade, BadKeysAreRefusedNamingTheKey) {
  EXPECT_EQ(grade_error(example_with("to_x: 1.5 m", "to_x: 2.9 m")),
            "grade.yaml:16: to_x: 2.9 m must be nearer the machine than from_x 2.7 m: a pass is "
            "dragged towards the machine");
  EXPECT_EQ(grade_error(example_with("clearance: 0.2 m", "grade_tolerance: 0.2 m")),
            "grade.yaml:22: grade_tolerance: 0.2 m is more than 0.1 m");
  EXPECT_EQ(grade_error(example_with("surface: Subgrade", "surface: Subgrad")),
            "grade.yaml:11: site.design: " + source_dir +
                "/examples/site/design.xml: no Surface named 'Subgrad' (its surfaces: "
                "'Subgrade', 'Existing')");
  EXPECT_EQ(grade_error(example_with("depth_per_pass: 0.15 m", "depth_per_pass: 0.1 mm")),
            "grade.yaml:17: depth_per_pass: 0.0001 m would cut the deepest 0.372 m in more than "
            "1000 passes");
  EXPECT_EQ(grade_error(example_with("depth_per_pass: 0.15 m", "depth: 0.15 m")),
            "grade.yaml:17: depth: unknown key (expected one of: "
            "machine, method, site, depth_per_pass, from_x, to_x, speed, cutting_angle, "
            "sample_time, limits, utilization, faults, simulation, control, fences, fence_margin, "
            "guard, cutting_angle_step, "
            "cutting_angle_range, clearance, grade_tolerance, node_tolerance)");
}

TEST(Grade, ASampleBelowTheDesignIsRefusedNamingItsTimeAndStation) {
  // At to_x = 1.0 m the design lies 1 cm over the existing ground: the bucket lifted 5 mm over
  // the ground there is below the design, by more than a 2 mm tolerance.
  std::string text = example_with("clearance: 0.2 m", "clearance: 0.005 m\ngrade_tolerance: 2 mm");
  text.replace(text.find("to_x: 1.5 m"), 11, "to_x: 1.0 m");
  try {
    exmo::plan(exmo::parse_program(text, source_dir + "/examples/site"));
    FAIL() << "no error";
  } catch (const exmo::PlanError& error) {
    EXPECT_EQ(std::string(error.what()),
              "grade: at t = 13.07 s, in the move into pass 2, the teeth at x = 1.000 m are "
              "0.0029 m below the design, more than grade_tolerance 0.0020 m; raise clearance");
    EXPECT_EQ(error.key(), "grade_tolerance");
  }
}

TEST(Grade, NothingToCutIsRefused) {
  // The existing ground as the design: it lies nowhere below itself.
  EXPECT_EQ(grade_error(example_with("surface: Subgrade", "surface: Existing")),
            "grade.yaml:12: site.surface: the design lies nowhere below the existing ground from "
            "x = 1.500 to 2.700 m: there is nothing to cut");
}

TEST(Grade, PlanWritesTheGradeSummaryAndTheProfile) {
  const auto run = exmo::testing::run_cli("plan " + example_file + " --out " + testing::TempDir() +
                                          "exmo-grade-out");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const std::string folder = testing::TempDir() + "exmo-grade-out/";
  const auto summary = nlohmann::json::parse(read_file(folder + "summary.json"));
  EXPECT_EQ(summary.at("method"), "grade");
  EXPECT_LE(summary.at("grade").at("overdig_max").get<double>(), 0.005);
  EXPECT_LE(summary.at("grade").at("final_pass").at("deviation_max").get<double>(), 0.005);
  EXPECT_EQ(summary.at("grade").at("pass_areas").size(), 3u);
  const std::string profile = read_file(folder + "profile.csv");
  EXPECT_EQ(profile.rfind("x,design_y,existing_y\n", 0), 0u) << profile;
  // The design's vertices where the arm plane crosses the formation's grid lines at x = 1.6 m
  // and 2.4 m (design.xml's coordinates are to 0.1 mm).
  std::istringstream lines(profile);
  std::string line;
  std::getline(lines, line);
  int corners = 0;
  while (std::getline(lines, line)) {
    double x = 0.0, y = 0.0;
    char comma = 0;
    std::istringstream fields(line);
    ASSERT_TRUE(fields >> x >> comma >> y) << line;
    if (std::abs(x - 1.6) < 1e-5 || std::abs(x - 2.4) < 1e-5) {
      EXPECT_NEAR(y, -1.35, 1e-6) << line;
      ++corners;
    }
  }
  EXPECT_EQ(corners, 2) << profile;
}

}  // namespace
