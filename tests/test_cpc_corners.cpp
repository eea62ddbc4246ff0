// CPC along a polyline that turns: its corners rounded within node_tolerance (m of tip), the
// bucket turning from one direction to the next through each by a smoothstep (its rate stays
// continuous), the cutting angle held exactly outside the corners and departing from it by a
// bounded amount inside, at 10 ms and at 1 ms, and the tip within the tolerance of the polyline.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "exmo/exmo.hpp"

namespace {

using exmo::Vec2;

//! A drag along the cut's floor that turns up toward the machine by 27.6° at (1.9, −1.157) m.
const std::vector<Vec2> drag_and_lift{{2.2, -1.157}, {1.9, -1.157}, {1.6, -1.0}};
const Vec2 corner = drag_and_lift[1];
const double turn = std::atan2(0.157, 0.3);

exmo::Program corner_program(double node_tolerance, double sample_time) {
  exmo::Program program;
  program.method = exmo::CpcProgram{};
  program.machine = exmo::load_machine("exact");
  program.limits = program.machine.hydraulics;
  program.sample_time = sample_time;
  exmo::CpcProgram& cpc = program.cpc();
  cpc.path = exmo::ToolPath::rounded_polyline(drag_and_lift, node_tolerance);
  cpc.timing = exmo::CpcTiming::TimeOptimal;
  cpc.cutting_angle = 0.3;
  cpc.min_cutting_angle = cpc.max_cutting_angle = 0.3;
  return program;
}

//! The tip's distance from the polyline's two segments.
double distance_from_polyline(const exmo::ToolPose& tool) {
  const Vec2 p(tool.x, tool.y);
  double nearest = 1e9;
  for (std::size_t k = 0; k + 1 < drag_and_lift.size(); ++k) {
    const Vec2 a = drag_and_lift[k], d = drag_and_lift[k + 1] - a;
    const double along = std::clamp((p - a).dot(d) / d.squaredNorm(), 0.0, 1.0);
    nearest = std::min(nearest, (p - a - along * d).norm());
  }
  return nearest;
}

TEST(CpcCorners, ARoundedCornerHoldsTheCuttingAngleAndStaysWithinTheTolerance) {
  for (const double tolerance : {0.005, 0.02}) {
    for (const double ts : {0.01, 0.001}) {
      const std::string where = fmt::format("node_tolerance {} m, Ts {} s", tolerance, ts);
      const exmo::Program program = corner_program(tolerance, ts);
      const exmo::Plan plan = exmo::plan(program);
      EXPECT_NO_THROW(exmo::validate(plan.table, program.machine, exmo::limits_of(program)))
          << where;
      const double half_length = program.cpc().path->corner_half_length(1);
      double nearest_to_corner = 1e9, farthest = 0.0, departure = 0.0;
      for (const exmo::SetPoint& row : plan.table.rows) {
        farthest = std::max(farthest, distance_from_polyline(row.tool));
        const double from_corner = std::hypot(row.tool.x - corner.x(), row.tool.y - corner.y());
        nearest_to_corner = std::min(nearest_to_corner, from_corner);
        // At rest, at the ends, the motion has no direction to measure the angle to.
        if (row.t < 0.05 || row.t > plan.table.duration() - 0.05) continue;
        if (from_corner > half_length * 1.01) {
          ASSERT_NEAR(row.cutting_angle, 0.3, 1e-6) << where << " at " << row.t << " s";
        } else {
          departure = std::max(departure, std::abs(row.cutting_angle - 0.3));
        }
      }
      EXPECT_LE(farthest, tolerance * (1.0 + 1e-6)) << where;
      EXPECT_LE(nearest_to_corner, tolerance + 0.003) << where << ": within a row's step";
      // Inside the corner the teeth turn from one direction to the next: the departure is a
      // part of the turn, never the whole of it.
      EXPECT_LT(departure, 0.25 * turn) << where;
      std::cout << where << ": the cutting angle departs by " << departure
                << " rad in the corner (the turn is " << turn << " rad)\n";
      std::cout << where << ": " << plan.summary.duration << " s, the tip " << farthest * 1e3
                << " mm at most from the polyline\n";
    }
  }
}

TEST(CpcCorners, AWiderToleranceTurnsTheBucketMoreGentlyAndFaster) {
  const exmo::Plan tight = exmo::plan(corner_program(0.005, 0.01));
  const exmo::Plan wide = exmo::plan(corner_program(0.02, 0.01));
  EXPECT_LT(wide.summary.duration, tight.summary.duration);
}

TEST(CpcCorners, TheProgramFileRoundsByDefaultAndNamesTheKey) {
  const std::string head =
      "machine: exact\nmethod: cpc\npath: {type: polyline, points: [[2.2, -1.157], [1.9, -1.157], "
      "[1.6, -1.0]]}\ntiming: {mode: time_optimal}\ncutting_angle: 0.3\n";
  const exmo::Program program = exmo::parse_program(head, EXMO_SOURCE_DIR, "c.yaml");
  EXPECT_GT(program.cpc().path->corner_half_length(1), 0.0) << "rounded at the 1 mm default";
  const exmo::Program wide =
      exmo::parse_program(head + "node_tolerance: 20 mm\n", EXMO_SOURCE_DIR, "c.yaml");
  EXPECT_GT(wide.cpc().path->corner_half_length(1),
            10.0 * program.cpc().path->corner_half_length(1));
  try {
    exmo::parse_program(head + "node_tolerance: 0.3 m\n", EXMO_SOURCE_DIR, "c.yaml");
    FAIL() << "a tolerance over half the shortest segment was accepted";
  } catch (const exmo::ProgramError& error) {
    EXPECT_NE(std::string(error.what())
                  .find("node_tolerance: 0.3 m is more than half the shortest segment, "
                        "points[0] to points[1]"),
              std::string::npos)
        << error.what();
  }
}

}  // namespace
