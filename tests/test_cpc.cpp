#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <iostream>
#include <numbers>
#include <optional>
#include <random>

#include "exmo/exmo.hpp"

namespace {

exmo::Program cpc_program(const exmo::ToolPath& path, double speed, double delta, double step,
                          double low, double high, bool close = false) {
  exmo::Program program;
  program.method = exmo::CpcProgram{};
  program.machine = exmo::load_machine("exact");
  program.limits = program.machine.hydraulics;
  program.cpc().path = path;
  program.cpc().speed = speed;
  program.cpc().cutting_angle = delta;
  program.cpc().cutting_angle_step = step;
  program.cpc().min_cutting_angle = low;
  program.cpc().max_cutting_angle = high;
  program.cpc().close_cycle = close;
  return program;
}

std::string load_error(const std::string& body) {
  try {
    exmo::parse_program("machine: exact\nmethod: cpc\n" + body, EXMO_SOURCE_DIR, "c.yaml");
  } catch (const exmo::ProgramError& error) {
    return error.what();
  }
  return "(no error)";
}

TEST(Cpc, HoldsTheCuttingAngleAtTheSetSpeedWhereItCan) {
  // 0.5 m from x = 2.0 to 1.5 at y = −1.157 holding 0.3 rad, which the bucket takes all along.
  // Ramps of 0.05 m at constant acceleration take 2·0.05/v each, so the cut takes
  // (0.5 − 0.1)/v + 2·(2·0.05/v) = 0.6/v = 4 s at v = 0.15 m/s.
  const auto program =
      cpc_program(exmo::ToolPath::line({2.0, -1.157}, {1.5, -1.157}), 0.15, 0.3, 0.05, 0.0, 1.2);
  const auto plan = exmo::plan(program);
  EXPECT_TRUE(plan.summary.warnings.empty());
  EXPECT_NEAR(plan.summary.duration, 4.0, 0.011);
  EXPECT_EQ(plan.summary.path, "work-space path of 0.500 m at 0.150 m/s, cutting angle 0.300 rad");
  for (const auto& row : plan.table.rows) {
    if (row.t > 0.05 && row.t < plan.summary.duration - 0.05) {
      ASSERT_NEAR(row.cutting_angle, 0.3, 1e-9) << row.t;
    }
    ASSERT_NEAR(row.tool.y, -1.157, 1e-9);
  }
  const auto& cruise = plan.table.rows[200];
  const auto& next = plan.table.rows[201];
  EXPECT_NEAR(std::hypot(next.tool.x - cruise.tool.x, next.tool.y - cruise.tool.y) / 0.01, 0.15,
              1e-9);
}

TEST(Cpc, Equation7RelaxesTheAngleInStepsWhereTheBucketCannotHoldIt) {
  const auto program = exmo::load_program(std::string(EXMO_SOURCE_DIR) + "/examples/cpc-fig7.yaml");
  const exmo::Kinematics kinematics(program.machine);
  const auto angles = exmo::plan_cutting_angle(program.cpc(), kinematics);
  ASSERT_EQ(angles.changes.size(), 1u);
  const auto& change = angles.changes.front();
  EXPECT_EQ(change.from_length, 0.0);
  // The held angle is one of eq. (7)'s levels δ₀ − n·Δδ, inside the range.
  EXPECT_NEAR(change.held_angle, 0.3 - change.steps * 0.05, 1e-12);
  EXPECT_LT(change.steps, 0);
  EXPECT_LE(change.held_angle, 1.2);
  // Beyond the change δ₀ is held again, and every planned angle is within the range.
  EXPECT_NEAR(angles.angles.back(), 0.3, 1e-12);
  for (const double delta : angles.angles) {
    EXPECT_GE(delta, 0.0 - 1e-12);
    EXPECT_LE(delta, 1.2 + 1e-12);
  }
  // δ₀ itself is not reachable where it was changed (the reason for the change).
  const auto start = program.cpc().path->at(0.0);
  exmo::Vec3 joints;
  EXPECT_FALSE(kinematics
                   .joints_from_tool({start.position.x(), start.position.y(),
                                      std::atan2(start.tangent.y(), start.tangent.x()) + 0.3},
                                     joints)
                   .ok());
  const auto plan = exmo::plan(program);
  EXPECT_NE(plan.summary.warnings.front().find("cutting angle changed by eq. (7) from 0.300 to"),
            std::string::npos);
}

TEST(Cpc, TheRangeLimitIsReachedNotOvershot) {
  // Steps of 0.5 rad from 0.3 would jump to 0.8 and then 1.3; the range stops at 1.0, so the
  // far end of this cut, which needs more than 0.8 rad, holds exactly 1.0.
  const auto program =
      cpc_program(exmo::ToolPath::line({2.6, -1.157}, {1.5, -1.157}), 0.15, 0.3, 0.5, 0.0, 1.0);
  const exmo::Kinematics kinematics(program.machine);
  const auto angles = exmo::plan_cutting_angle(program.cpc(), kinematics);
  EXPECT_NEAR(*std::max_element(angles.angles.begin(), angles.angles.end()), 1.0, 1e-12);
  EXPECT_NO_THROW(exmo::plan(program));
}

//! The cut's height at x, the highest where the path passes over x; nothing where it does not.
std::optional<double> cut_height(const exmo::ToolPath& path, double x) {
  std::optional<double> height;
  const int points = 2000;
  for (int j = 0; j < points; ++j) {
    const exmo::Vec2 a = path.at(path.length() * j / points).position;
    const exmo::Vec2 b = path.at(path.length() * (j + 1) / points).position;
    if (x < std::min(a.x(), b.x()) || x > std::max(a.x(), b.x())) continue;
    const double y = a.x() == b.x() ? std::max(a.y(), b.y())
                                    : a.y() + (b.y() - a.y()) * (x - a.x()) / (b.x() - a.x());
    height = std::max(height.value_or(y), y);
  }
  return height;
}

//! The rows of the return, after the cut's last row.
std::size_t cut_rows(const exmo::Plan& plan, double path_length) {
  std::size_t k = 0;
  while (k < plan.table.rows.size() && plan.table.rows[k].s <= path_length + 1e-12) ++k;
  return k;
}

//! How far the return's tip goes below the cut anywhere over it (≤ 0: never below).
double deepest_below_the_cut(const exmo::Plan& plan, const exmo::ToolPath& path) {
  double deepest = -1.0;
  for (std::size_t k = cut_rows(plan, path.length()); k < plan.table.rows.size(); ++k) {
    const exmo::ToolPose& tip = plan.table.rows[k].tool;
    if (const auto height = cut_height(path, tip.x)) deepest = std::max(deepest, *height - tip.y);
  }
  return deepest;
}

TEST(Cpc, CloseCycleLiftsOutOfTheCutAndReturnsAboveIt) {
  auto program = cpc_program(exmo::ToolPath::line({2.0, -1.157}, {1.5, -1.157}), 0.15, 0.3, 0.05,
                             0.0, 1.2, true);
  const auto plan = exmo::plan(program);
  const auto& first = plan.table.rows.front();
  const auto& last = plan.table.rows.back();
  EXPECT_LT((last.cylinders - first.cylinders).norm(), 1e-9);
  EXPECT_LT(last.cylinder_rates.norm(), 1e-9);
  EXPECT_NO_THROW(exmo::validate(plan.table, program.machine, exmo::limits_of(program)));
  // Up from the end, across 0.1 m over the cut, down to the start.
  const std::size_t cut = cut_rows(plan, 0.5);
  ASSERT_EQ(cut, 401u);
  double highest = -10.0;
  for (std::size_t k = cut; k < plan.table.rows.size(); ++k) {
    const exmo::ToolPose& tip = plan.table.rows[k].tool;
    highest = std::max(highest, tip.y);
    ASSERT_GE(tip.y, -1.157 - 1e-9) << "row " << k;
    ASSERT_GE(tip.x, 1.5 - 1e-9) << "row " << k;
    ASSERT_LE(tip.x, 2.0 + 1e-9) << "row " << k;
  }
  EXPECT_NEAR(highest, -1.057, 1e-9);
  EXPECT_NE(plan.summary.notes.back().find("to y = -1.057 m (0.10 m over the cut's highest"),
            std::string::npos)
      << plan.summary.notes.back();
}

TEST(Cpc, TheFig7ReturnStaysOutOfTheSoil) {
  const auto program = exmo::load_program(std::string(EXMO_SOURCE_DIR) + "/examples/cpc-fig7.yaml");
  const auto plan = exmo::plan(program);
  EXPECT_LE(deepest_below_the_cut(plan, *program.cpc().path), 1e-9);
}

TEST(Cpc, RandomLinesAndArcsReturnAtOrAboveTheCut) {
  std::mt19937 random(11);
  std::uniform_real_distribution<double> x(1.4, 2.6), y(-1.4, -0.6), unit(0.0, 1.0);
  int planned = 0, refused = 0;
  for (int trial = 0; trial < 40; ++trial) {
    exmo::ToolPath path = exmo::ToolPath::line({0, 0}, {1, 0});
    if (trial % 2 == 0) {
      const exmo::Vec2 from(x(random), y(random)), to(x(random), y(random));
      if ((to - from).norm() < 0.2) continue;
      path = exmo::ToolPath::line(from, to);
    } else {
      // A bowl under its centre, from the far side towards the machine or back.
      const exmo::Vec2 centre(x(random), y(random) + 0.6);
      const double radius = 0.3 + 0.5 * unit(random);
      const double a = -std::numbers::pi * (0.15 + 0.3 * unit(random));
      const double b = -std::numbers::pi * (0.55 + 0.3 * unit(random));
      path = unit(random) < 0.5 ? exmo::ToolPath::arc(centre, radius, a, b)
                                : exmo::ToolPath::arc(centre, radius, b, a);
    }
    const auto program = cpc_program(path, 0.1, 0.3, 0.05, -0.6, 1.2, true);
    try {
      const auto plan = exmo::plan(program);
      ++planned;
      EXPECT_LE(deepest_below_the_cut(plan, path), 1e-9) << "trial " << trial;
    } catch (const exmo::PlanError& error) {
      ++refused;
      EXPECT_FALSE(std::string(error.what()).empty());
    }
  }
  EXPECT_GE(planned, 10) << "refused " << refused;
}

TEST(CpcErrors, NoAngleInTheRangeNamesThePlace) {
  const auto program =
      cpc_program(exmo::ToolPath::line({2.7, -1.157}, {1.5, -1.157}), 0.15, 0.3, 0.05, 0.0, 0.6);
  try {
    exmo::plan(program);
    FAIL();
  } catch (const exmo::PlanError& error) {
    EXPECT_EQ(std::string(error.what())
                  .rfind("cpc: at 0.000 m along the path, (2.700, -1.157) m, "
                         "no cutting angle in [0, 0.6] rad can be held",
                         0),
              0u)
        << error.what();
  }
}

// A speed too fast for the cylinders is no error: the stretch where a limit binds is slowed, and
// a warning says where, by which limit, and what it costs.
TEST(Cpc, TooFastIsSlowedWhereTheLimitBindsAndSaysSo) {
  auto program =
      cpc_program(exmo::ToolPath::line({2.0, -1.157}, {1.5, -1.157}), 2.0, 0.3, 0.05, 0.0, 1.2);
  const exmo::Plan plan = exmo::plan(program);
  EXPECT_NO_THROW(exmo::validate(plan.table, program.machine, exmo::limits_of(program)));
  ASSERT_FALSE(plan.summary.slowed.empty());
  const bool warned = std::any_of(plan.summary.warnings.begin(), plan.summary.warnings.end(),
                                  [](const std::string& warning) {
                                    return warning.rfind("slowed from ", 0) == 0 &&
                                           warning.find(" limit: ") != std::string::npos;
                                  });
  EXPECT_TRUE(warned);
}

TEST(CpcErrors, ProgramFileErrors) {
  EXPECT_EQ(load_error("path: {type: polyline, points: [[2.5, -1.2], [2.0, -1.2], [1.8, -1.0]]}\n"
                       "speed: 0.1\ncutting_angle: 0.3\nnode_tolerance: 0\n"),
            "c.yaml:3: path.points[1]: the path turns here: a cutting angle to the direction of "
            "motion cannot be held through a sharp corner; give node_tolerance > 0 to round it, "
            "use an arc, or one program per straight part");
  EXPECT_EQ(load_error("path: {type: line, from: [2.0, -1.157], to: [1.5, -1.157]}\nspeed: 0.1\n"
                       "cutting_angle: 0.3\nnode_tolerance: 1 mm\n"),
            "c.yaml:6: node_tolerance: only a polyline has corners to round; a line has none");
  EXPECT_EQ(load_error("path: {type: polyline, points: [[2.5, -1.2], [2.0, -1.2], [1.8, -1.0]]}\n"
                       "speed: 0.1\ncutting_angle: 0.3\nnode_tolerance: -1 mm\n"),
            "c.yaml:6: node_tolerance: must be ≥ 0, got -0.001 m");
  EXPECT_EQ(load_error("path: {type: spiral}\nspeed: 0.1\ncutting_angle: 0.3\n"),
            "c.yaml:3: path.type: expected line, polyline or arc, got 'spiral'");
  EXPECT_EQ(load_error("path: {type: line, from: [2.0, -1.157], to: [1.5, -1.157]}\nspeed: 0\n"
                       "cutting_angle: 0.3\n"),
            "c.yaml:4: speed: must be positive, got 0");
  EXPECT_EQ(load_error("path: {type: line, from: [2.0, -1.157], to: [1.5, -1.157]}\nspeed: 0.1\n"
                       "cutting_angle: 0.3\ncutting_angle_range: [0.5, 1.0]\n"),
            "c.yaml:6: cutting_angle_range: [0.5, 1] rad must contain the cutting angle 0.3 rad");
  EXPECT_NE(load_error("path: {type: line, from: [5.0, 0.0], to: [4.0, 0.0]}\nspeed: 0.1\n"
                       "cutting_angle: 0.3\n")
                .find("c.yaml:3: path: its start (5, 0) m is out of reach at every cutting angle"),
            std::string::npos);
}

TEST(Cpc, RandomCutsGiveValidTablesOrNamedErrors) {
  std::mt19937_64 random(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int planned = 0;
  for (int n = 0; n < 100; ++n) {
    const double y = -1.4 + 0.8 * unit(random), x0 = 1.6 + 1.2 * unit(random);
    const double x1 = 1.2 + 1.2 * unit(random);
    if (std::abs(x1 - x0) < 0.1) continue;
    const auto path = unit(random) < 0.7 ? exmo::ToolPath::line({x0, y}, {x1, y})
                                         : exmo::ToolPath::arc({x0, y + 0.4}, 0.4, -2.0, -1.0);
    const auto program =
        cpc_program(path, 0.05 + 0.2 * unit(random), 0.3, 0.05, -0.5, 1.5, unit(random) < 0.5);
    try {
      const auto plan = exmo::plan(program);
      EXPECT_NO_THROW(exmo::validate(plan.table, program.machine, exmo::limits_of(program)));
      ++planned;
    } catch (const exmo::PlanError& error) {
      EXPECT_FALSE(std::string(error.what()).empty());
    }
  }
  EXPECT_GT(planned, 10);
}

}  // namespace

namespace {

//! Why the tip cannot be at a point with the teeth held at a cutting angle, as docs/methods.md
//! counts the lost cells: out of reach, or the drive whose cylinder would leave its stroke (the
//! bucket's at its maximum or its minimum).
enum class Loss { OutOfReach, Boom, Arm, BucketMax, BucketMin, Other };

Loss loss_of(const exmo::KinematicsResult& result) {
  if (result.status == exmo::KinematicsStatus::OutOfReach) return Loss::OutOfReach;
  // A joint angle outside the range its cylinder's stroke allows is that cylinder's loss.
  if (result.status == exmo::KinematicsStatus::JointOutOfRange) {
    if (result.drive == exmo::Drive::Boom) return Loss::Boom;
    if (result.drive == exmo::Drive::Arm) return Loss::Arm;
  }
  if (result.status != exmo::KinematicsStatus::CylinderOutOfRange) return Loss::Other;
  if (result.drive == exmo::Drive::Boom) return Loss::Boom;
  if (result.drive == exmo::Drive::Arm) return Loss::Arm;
  return result.value > result.high ? Loss::BucketMax : Loss::BucketMin;
}

TEST(CpcWorkspace, HoldingAConstantCuttingAngleShrinksTheWorkspace) {
  // The paper's finding (4.3): keeping a constant cutting angle reduces the working space. For a
  // horizontal drag towards the machine (heading π), count the 4 cm cells of the machine frame
  // where the tip can be with the teeth at δ to the motion, against those it can reach at all;
  // and the lost cells by what the inverse kinematics gives as the reason.
  const exmo::Kinematics kinematics(exmo::load_machine("exact"));
  constexpr double cell = 0.04;
  const auto summary = kinematics.summarize_workspace();
  double free_area = 0.0;
  const std::vector<double> deltas{-0.6, -0.3, 0.0, 0.3, 0.6, 0.9, 1.2};
  std::vector<double> counts(deltas.size(), 0.0);
  std::vector<std::array<int, 6>> lost(deltas.size(), std::array<int, 6>{});
  for (double x = 0.0; x <= summary.max_x; x += cell) {
    for (double y = summary.min_y; y <= summary.max_y; y += cell) {
      if (kinematics.bucket_angle_intervals(x, y).empty()) continue;
      free_area += cell * cell;
      for (std::size_t k = 0; k < deltas.size(); ++k) {
        exmo::Vec3 joints;
        const exmo::KinematicsResult result =
            kinematics.joints_from_tool({x, y, M_PI + deltas[k]}, joints);
        if (result.ok()) {
          counts[k] += cell * cell;
        } else {
          ++lost[k][static_cast<int>(loss_of(result))];
        }
      }
    }
  }
  std::cout << "reachable area " << free_area << " m²; with the cutting angle held at\n";
  for (std::size_t k = 0; k < deltas.size(); ++k) {
    std::cout << "  δ = " << deltas[k] << " rad: " << counts[k] << " m² ("
              << 100.0 * counts[k] / free_area << "%); cells lost: out of reach " << lost[k][0]
              << ", boom " << lost[k][1] << ", arm " << lost[k][2] << ", bucket at max "
              << lost[k][3] << ", at min " << lost[k][4] << ", other " << lost[k][5] << "\n";
    EXPECT_LT(counts[k], 0.5 * free_area) << deltas[k];
    EXPECT_GT(counts[k], 0.0) << deltas[k];
  }
  EXPECT_GT(free_area, 5.0);
  // At δ = 0.3 (cpc-fig7's) the bucket cylinder's minimum loses no cell, and the lost cells are
  // mostly out of reach: not, as the paper has it, the bucket cylinder's minimum length.
  const std::array<int, 6>& at_fig7 = lost[3];
  EXPECT_EQ(at_fig7[static_cast<int>(Loss::BucketMin)], 0);
  EXPECT_GT(at_fig7[static_cast<int>(Loss::OutOfReach)],
            at_fig7[static_cast<int>(Loss::Boom)] + at_fig7[static_cast<int>(Loss::Arm)] +
                at_fig7[static_cast<int>(Loss::BucketMax)]);
  EXPECT_EQ(at_fig7[static_cast<int>(Loss::Other)], 0);
}

TEST(CpcWorkspace, WhyFig7sCutCannotHoldItsAngleFarOut) {
  // Along cpc-fig7's cut (y = −1.157 m, x from 2.7 m in) with δ = 0.3 held: from the far end
  // the point is out of reach, then the arm cylinder is below its minimum, then it holds. The
  // bucket cylinder never is the reason.
  const exmo::Machine machine = exmo::load_machine("exact");
  const exmo::Kinematics kinematics(machine);
  // The arm's joint angle at its cylinder's minimum and maximum length (the rest at mid-stroke).
  const auto arm_angle_at = [&](double length) {
    exmo::Vec3 lengths = (machine.min_lengths() + machine.max_lengths()) / 2, joints;
    lengths[1] = length;
    EXPECT_TRUE(kinematics.joints_from_cylinders(lengths, joints).ok()) << length;
    return joints[1];
  };
  const double at_min = arm_angle_at(machine.min_lengths()[1]);
  const double at_max = arm_angle_at(machine.max_lengths()[1]);
  double reach_ends = 0.0, arm_ends = 0.0;
  for (int mm = 2700; mm >= 1500; --mm) {
    const double x = mm * 1e-3;
    exmo::Vec3 joints;
    const exmo::KinematicsResult result =
        kinematics.joints_from_tool({x, -1.157, M_PI + 0.3}, joints);
    const Loss loss = result.ok() ? Loss::Other : loss_of(result);
    if (loss == Loss::Arm) {
      // Beyond the end of the range where the arm cylinder is at its minimum length.
      ASSERT_LT(std::abs(result.value - at_min), std::abs(result.value - at_max))
          << "x = " << x << ": " << exmo::describe(result);
    } else if (!result.ok()) {
      ASSERT_EQ(loss, Loss::OutOfReach) << "x = " << x << ": " << exmo::describe(result);
    }
    if (loss == Loss::OutOfReach) {
      ASSERT_EQ(arm_ends, 0.0) << "out of reach again at x = " << x;
      reach_ends = x;
    }
    if (loss == Loss::Arm) arm_ends = x;
    if (result.ok()) {
      ASSERT_GT(arm_ends, 0.0) << "held before the arm's stretch, at x = " << x;
    }
  }
  std::cout << "out of reach down to x = " << reach_ends << " m, arm cylinder at its minimum "
            << "down to x = " << arm_ends << " m\n";
  EXPECT_GT(reach_ends, arm_ends);
  EXPECT_GT(arm_ends, 1.5);
}

}  // namespace
