// Work-space fences (docs/fences.md): each fence type against each guarded part, refused and
// clear against a reference computed here from the joint angles of the same motion planned at
// 1 ms; a crossing between two 10 ms rows; and the readers' messages.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <string>
#include <vector>

#include "exmo/exmo.hpp"
#include "fixture_geometry.hpp"

namespace {

// A PTP2 motion of `exact` that turns every cylinder, through blended nodes.
constexpr const char* motion =
    "machine: exact\nmethod: ptp2\nspace: cylinders\ninterpolation: blend\n"
    "timing: {mode: time_optimal}\n"
    "points: [[1.05, 1.25, 1.00], [1.20, 1.40, 1.10], [1.10, 1.30, 1.20]]\n";

exmo::Program program(const std::string& extra, const char* sample_time = "10 ms") {
  return exmo::parse_program(fmt::format("{}sample_time: {}\n{}", motion, sample_time, extra),
                             EXMO_SOURCE_DIR, "f.yaml");
}

struct Extreme {
  double value{-std::numeric_limits<double>::infinity()};
  double t{0.0};
  Vec2 point;
};

// The part's farthest reach toward the fence over the motion at 1 ms.
Extreme extreme(const exmo::Plan& fine, const std::string& type, const std::string& part) {
  Extreme e;
  for (const exmo::SetPoint& row : fine.table.rows) {
    for (const Vec2& point : points_of(pose(fine.machine, row.joints), part)) {
      if (outward(type, point) > e.value) e = {outward(type, point), row.t, point};
    }
  }
  return e;
}

std::string half_plane(const std::string& type, double outward_level) {
  const bool vertical = type == "ceiling" || type == "floor";
  const double level = type == "ceiling" || type == "front_wall" ? outward_level : -outward_level;
  return fmt::format("{{type: {}, {}: {:.6f}}}", type, vertical ? "y" : "x", level);
}

std::string square(const Vec2& centre, double side) {
  const double h = side / 2;
  return fmt::format("{{type: zone, polygon: [[{0}, {1}], [{2}, {1}], [{2}, {3}], [{0}, {3}]]}}",
                     centre.x() - h, centre.y() - h, centre.x() + h, centre.y() + h);
}

std::string fenced(const std::string& fence, const std::string& part) {
  return fmt::format("fences: [{}]\nguard: [{}]\n", fence, part);
}

std::string words(const std::string& part) {
  if (part == "bucket") return "the bucket's outline";
  return "the " + std::string(part == "bucket_pin" ? "bucket pin"
                              : part == "arm_pin"  ? "arm pin"
                                                   : part);
}

const std::vector<std::string> parts{"teeth", "bucket", "bucket_pin", "arm_pin", "arm", "boom"};
const std::vector<std::string> half_planes{"ceiling", "floor", "front_wall", "cab_wall"};

TEST(Fences, EachHalfPlaneAgainstEachPartIsRefusedJustInsideItsReachAndClearJustBeyond) {
  const exmo::Plan fine = exmo::plan(program("", "1 ms"));
  for (const std::string& type : half_planes) {
    for (const std::string& part : parts) {
      SCOPED_TRACE(type + " against " + part);
      const Extreme e = extreme(fine, type, part);
      // 2 mm beyond the farthest reach: clear, and the summary's approach says by how much.
      const exmo::Plan clear = exmo::plan(program(fenced(half_plane(type, e.value + 0.002), part)));
      ASSERT_EQ(clear.summary.fences.size(), 1u);
      EXPECT_NEAR(clear.summary.fences[0].clearance, 0.002, 2e-5);
      EXPECT_EQ(exmo::name(clear.summary.fences[0].part), part);
      EXPECT_NEAR(clear.summary.fences[0].t, e.t, 0.05);
      // 2 mm inside it: refused, naming the fence, the part, the depth and the time.
      try {
        exmo::plan(program(fenced(half_plane(type, e.value - 0.002), part)));
        ADD_FAILURE() << "not refused";
      } catch (const exmo::PlanError& error) {
        const std::string message = error.what();
        EXPECT_NE(message.find("fences[0] (" + type + " at "), std::string::npos) << message;
        EXPECT_NE(message.find(words(part) + " goes 0.002 m"), std::string::npos) << message;
      }
    }
  }
}

TEST(Fences, AZoneOnAPartsWayIsRefusedAndOneJustBeyondItsReachIsClear) {
  const exmo::Plan fine = exmo::plan(program("", "1 ms"));
  const std::size_t middle = fine.table.rows.size() / 2;
  for (const std::string& part : parts) {
    SCOPED_TRACE(part);
    const std::vector<Vec2> at_middle =
        points_of(pose(fine.machine, fine.table.rows[middle].joints), part);
    try {
      exmo::plan(program(fenced(square(at_middle.back(), 0.04), part)));
      ADD_FAILURE() << "not refused";
    } catch (const exmo::PlanError& error) {
      const std::string message = error.what();
      EXPECT_NE(message.find("fences[0] (zone of 4 vertices"), std::string::npos) << message;
      EXPECT_NE(message.find(words(part) + " goes"), std::string::npos) << message;
      EXPECT_NE(message.find("inside it"), std::string::npos) << message;
    }
    // A 4 cm square whose lower edge is 3 mm above the part's highest reach, at its x there.
    const Extreme top = extreme(fine, "ceiling", part);
    const exmo::Plan clear =
        exmo::plan(program(fenced(square(top.point + Vec2(0.0, 0.023), 0.04), part)));
    ASSERT_EQ(clear.summary.fences.size(), 1u);
    EXPECT_GT(clear.summary.fences[0].clearance, 0.0);
    EXPECT_LE(clear.summary.fences[0].clearance, 0.003 + 2e-5);
  }
}

TEST(Fences, ACrossingBetweenTwoRowsIsFound) {
  // A sliver of a zone, 1 mm wide, across the teeth's way between two 10 ms rows: neither row is
  // in it, the motion between them is.
  const exmo::Plan coarse = exmo::plan(program(""));
  const exmo::Plan fine = exmo::plan(program("", "1 ms"));
  ASSERT_NEAR(coarse.table.duration(), fine.table.duration(), 0.01);
  std::size_t row = 0;
  double fastest = 0.0;
  for (std::size_t i = 0; i + 1 < coarse.table.rows.size(); ++i) {
    const auto& a = coarse.table.rows[i].tool;
    const auto& b = coarse.table.rows[i + 1].tool;
    const double step = std::hypot(b.x - a.x, b.y - a.y);
    if (step > fastest) fastest = step, row = i;
  }
  ASSERT_GT(fastest, 0.004) << "the teeth move too slowly for a sliver to fit between rows";
  const double t_mid = coarse.table.rows[row].t + 0.5 * coarse.table.sample_time;
  const auto at = std::min_element(
      fine.table.rows.begin(), fine.table.rows.end(),
      [&](const auto& a, const auto& b) { return std::abs(a.t - t_mid) < std::abs(b.t - t_mid); });
  const Vec2 middle(at->tool.x, at->tool.y);
  const Vec2 a(coarse.table.rows[row].tool.x, coarse.table.rows[row].tool.y);
  const Vec2 b(coarse.table.rows[row + 1].tool.x, coarse.table.rows[row + 1].tool.y);
  const Vec2 along = (b - a).normalized(), across(-along.y(), along.x());
  const auto corner = [&](double u, double w) {
    return middle + u * 0.0005 * along + w * 0.02 * across;
  };
  const std::string sliver =
      fmt::format("{{type: zone, polygon: [[{}, {}], [{}, {}], [{}, {}], [{}, {}]]}}",
                  corner(-1, -1).x(), corner(-1, -1).y(), corner(1, -1).x(), corner(1, -1).y(),
                  corner(1, 1).x(), corner(1, 1).y(), corner(-1, 1).x(), corner(-1, 1).y());
  // Neither row is inside the sliver.
  for (const Vec2& point : {a, b}) EXPECT_GT(std::abs((point - middle).dot(along)), 0.0005);
  try {
    exmo::plan(program(fenced(sliver, "teeth")));
    ADD_FAILURE() << "a crossing between rows was not found";
  } catch (const exmo::PlanError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("the teeth goes"), std::string::npos) << message;
    EXPECT_NE(message.find(fmt::format("at {:.3f} s", at->t).substr(0, 7)), std::string::npos)
        << message;
  }
}

TEST(Fences, ACeilingCrossedOnlyBetweenRowsIsRefused) {
  // The highest the teeth reach at 1 ms is above every 10 ms row; a ceiling between the two is
  // crossed only between rows.
  const exmo::Plan coarse = exmo::plan(program(""));
  const exmo::Plan fine = exmo::plan(program("", "1 ms"));
  double rows_top = -1e9, top = -1e9;
  for (const auto& row : coarse.table.rows) rows_top = std::max(rows_top, row.tool.y);
  for (const auto& row : fine.table.rows) top = std::max(top, row.tool.y);
  ASSERT_GT(top - rows_top, 2e-6) << "the rows already hold the highest point";
  const double level = 0.5 * (top + rows_top);
  EXPECT_THROW(
      exmo::plan(program(fenced(fmt::format("{{type: ceiling, y: {:.9f}}}", level), "teeth"))),
      exmo::PlanError);
}

TEST(Fences, TheBreakIsPlacedInTheProgramsNodes) {
  const exmo::Plan fine = exmo::plan(program("", "1 ms"));
  const Extreme e = extreme(fine, "ceiling", "teeth");
  try {
    exmo::plan(program(fenced(half_plane("ceiling", e.value - 0.01), "teeth")));
    ADD_FAILURE() << "not refused";
  } catch (const exmo::PlanError& error) {
    const std::string message = error.what();
    EXPECT_TRUE(message.find(", at node ") != std::string::npos ||
                message.find(", between node ") != std::string::npos)
        << message;
    EXPECT_EQ(message.rfind("ptp2: fences[0]", 0), 0u) << message;
  }
}

TEST(Fences, EveryBrokenFenceIsNamedTheWorstFirst) {
  const exmo::Plan fine = exmo::plan(program("", "1 ms"));
  const double top = extreme(fine, "ceiling", "teeth").value;
  const double front = extreme(fine, "front_wall", "teeth").value;
  try {
    exmo::plan(program(fmt::format("fences: [{}, {}]\nguard: [teeth]\n",
                                   half_plane("ceiling", top - 0.003),
                                   half_plane("front_wall", front - 0.03))));
    ADD_FAILURE() << "not refused";
  } catch (const exmo::PlanError& error) {
    const std::string message = error.what();
    EXPECT_NE(message.find("ptp2: fences[1] (front_wall"), std::string::npos) << message;
    EXPECT_NE(message.find("it also crosses fences[0] (ceiling"), std::string::npos) << message;
  }
}

TEST(Fences, ByDefaultEveryPartIsGuarded) {
  // A ceiling just below the boom–arm pin's highest reach, above the teeth's: only the arm pin,
  // the arm and the boom cross it.
  const exmo::Plan fine = exmo::plan(program("", "1 ms"));
  const Extreme pin = extreme(fine, "ceiling", "arm_pin");
  ASSERT_GT(pin.value, extreme(fine, "ceiling", "teeth").value + 0.01);
  EXPECT_THROW(
      exmo::plan(program(fmt::format("fences: [{}]\n", half_plane("ceiling", pin.value - 0.001)))),
      exmo::PlanError);
  EXPECT_NO_THROW(exmo::plan(program(fmt::format("fences: [{}]\nguard: [teeth, bucket]\n",
                                                 half_plane("ceiling", pin.value - 0.001)))));
}

TEST(Fences, ACabWallInFrontOfTheBoomFootGuardsTheBoomByItsArmPin) {
  const exmo::Plan fine = exmo::plan(program("", "1 ms"));
  const double nearest = -extreme(fine, "cab_wall", "arm_pin").value;  // the arm pin's least x
  ASSERT_GT(nearest, 0.1);
  EXPECT_NO_THROW(exmo::plan(program(
      fmt::format("fences: [{{type: cab_wall, x: {}}}]\nguard: [boom]\n", nearest - 0.002))));
  EXPECT_THROW(exmo::plan(program(fmt::format(
                   "fences: [{{type: cab_wall, x: {}}}]\nguard: [boom]\n", nearest + 0.002))),
               exmo::PlanError);
}

TEST(Fences, AMachinesBucketOutlineIsGuarded) {
  // The outline given in the machine file, in the bucket frame, with a point 0.3 m off the
  // bucket's x axis that the default triangle (pin, link pin, teeth) does not reach.
  const std::filesystem::path folder =
      std::filesystem::temp_directory_path() / fmt::format("exmo-fences-{}", ::getpid());
  std::filesystem::create_directories(folder);
  std::ifstream in(std::string(EXMO_SOURCE_DIR) + "/machines/exact.yaml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string teeth_angle = "teeth_angle: 0.0}";
  const std::size_t at = text.find(teeth_angle);
  ASSERT_NE(at, std::string::npos);
  const Vec2 bulge(0.2, -0.3);
  text.replace(at, teeth_angle.size(),
               "teeth_angle: 0.0, outline: [[0, 0], [0.2, -0.3], [0.567, 0], [-0.014, 0.164]]}");
  std::ofstream(folder / "outlined.yaml") << text;
  const exmo::Machine outlined = exmo::load_machine((folder / "outlined.yaml").string());
  std::filesystem::remove_all(folder);
  ASSERT_EQ(outlined.bucket_outline.size(), 4u);

  // Where the bulge reaches furthest beyond the triangle, at 1 ms.
  const exmo::Plan fine = exmo::plan(program("", "1 ms"));
  std::string type;
  double triangle = 0.0, gain = 0.0;
  for (const std::string& candidate : half_planes) {
    const Extreme e = extreme(fine, candidate, "bucket");
    double reach = e.value;
    for (const exmo::SetPoint& row : fine.table.rows) {
      const double a3 = row.joints.sum();
      const Pose p = pose(fine.machine, row.joints);
      const Vec2 point = p.bucket_pin + Vec2(std::cos(a3) * bulge.x() - std::sin(a3) * bulge.y(),
                                             std::sin(a3) * bulge.x() + std::cos(a3) * bulge.y());
      reach = std::max(reach, outward(candidate, point));
    }
    if (reach - e.value > gain) gain = reach - e.value, triangle = e.value, type = candidate;
  }
  ASSERT_GT(gain, 0.01);
  const std::string fence = fenced(half_plane(type, triangle + 0.002), "bucket");
  EXPECT_NO_THROW(exmo::plan(program(fence)));
  exmo::Program with_outline = program(fence);
  with_outline.machine = outlined;
  try {
    exmo::plan(with_outline);
    ADD_FAILURE() << "the outline's bulge was not guarded";
  } catch (const exmo::PlanError& error) {
    const std::string message = error.what(), goes = "the bucket's outline goes ";
    const std::size_t depth = message.find(goes);
    ASSERT_NE(depth, std::string::npos) << message;
    EXPECT_NEAR(std::stod(message.substr(depth + goes.size())), gain - 0.002, 0.0015) << message;
  }
}

struct Refusal {
  std::string text;
  std::string expected;
};

TEST(Fences, BadFencesAreRefusedNamingTheKeyAndTheReason) {
  const std::vector<Refusal> refusals{
      {"fences: [{type: roof, y: 1}]\n", "fences[0].type: unknown fence type 'roof'"},
      {"fences: [{type: cieling, y: 1}]\n", "did you mean 'ceiling'?"},
      {"fences: [{type: ceiling, x: 1}]\n", "fences[0]"},
      {"fences: [{type: front_wall, x: \"3 kg\"}]\n", "fences[0].x"},
      {"fences: [{type: zone, polygon: [[0, 0], [1, 0]]}]\n",
       "fences[0].polygon: expected a polygon of at least 3 points"},
      {"fences: [{type: zone, polygon: [[0, 0], [1, 0], [2, 0]]}]\n", "encloses no area"},
      {"fences: [{type: zone, polygon: [[0, 0], [1, 1], [1, 0], [0, 1]]}]\n",
       "edge 0–1 crosses edge 2–3: a zone is a simple polygon"},
      {"fences: []\n", "fences: expected a list of fences, or the name of a fences file"},
      {"fences: [{type: floor, y: -2}]\nfence_margin: 2 m\n",
       "fence_margin: 2 m is outside [0, 1] m"},
      {"fence_margin: 0.1 m\n", "fence_margin: there are no fences to keep it from"},
      {"guard: [teeth]\n", "guard: there are no fences to guard against"},
      {"fences: [{type: floor, y: -2}]\nguard: [teth]\n",
       "guard[0]: unknown guarded part 'teth': did you mean 'teeth'?"},
      {"fences: [{type: floor, y: -2}]\nguard: []\n", "guard: expected a list of guarded parts"},
      {"fences: no-such-fences.yaml\n", "no-such-fences.yaml"},
  };
  for (const Refusal& refusal : refusals) {
    SCOPED_TRACE(refusal.text);
    try {
      program(refusal.text);
      ADD_FAILURE() << "accepted";
    } catch (const exmo::Error& error) {
      EXPECT_NE(std::string(error.what()).find(refusal.expected), std::string::npos)
          << error.what();
    }
  }
}

TEST(Fences, AFencesFileServesAProgramAndItsMarginGivesWayToTheProgramsOwn) {
  const std::filesystem::path folder =
      std::filesystem::temp_directory_path() / fmt::format("exmo-fences-file-{}", ::getpid());
  std::filesystem::create_directories(folder);
  std::ofstream(folder / "site.yaml") << "fences:\n  - {type: floor, y: \"-1300 mm\"}\n  - {type: "
                                         "ceiling, y: 4 m}\nfence_margin: 5 cm\n";
  const auto load = [&](const std::string& extra) {
    return exmo::parse_program(fmt::format("{}sample_time: 10 ms\n{}", motion, extra), folder,
                               "f.yaml");
  };
  // `machine: exact` names a bundled machine, found wherever the program is.
  const exmo::Program from_file = load("fences: site.yaml\n");
  ASSERT_EQ(from_file.fences.fences.size(), 2u);
  EXPECT_DOUBLE_EQ(from_file.fences.fences[0].level, -1.3);
  EXPECT_DOUBLE_EQ(from_file.fences.margin, 0.05);
  EXPECT_DOUBLE_EQ(load("fences: site.yaml\nfence_margin: 0.2 m\n").fences.margin, 0.2);
  std::ofstream(folder / "bad.yaml") << "fences:\n  - {type: floor}\n";
  try {
    load("fences: bad.yaml\n");
    ADD_FAILURE() << "accepted";
  } catch (const exmo::Error& error) {
    EXPECT_NE(std::string(error.what()).find("bad.yaml"), std::string::npos) << error.what();
  }
  std::filesystem::remove_all(folder);
}

}  // namespace
