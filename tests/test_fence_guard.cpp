// The fences under manual control (docs/fences.md, "Manual control"): a full lever driving a
// guarded part into each fence type for 5 s stops it on the allowed side, within the margin;
// the same lever driving away moves at full speed; a drive that does not move toward the fence
// is not slowed. Clearances are computed here from the recorded lengths (fixture_geometry.hpp).
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "exmo/exmo.hpp"
#include "fixture_geometry.hpp"

namespace {

struct Rig {
  exmo::Machine machine = exmo::load_machine("exact");
  exmo::Kinematics kinematics{machine};
  exmo::PlantParameters plant = exmo::recording_plant(machine);
  Vec3 start = exmo::mid_stroke(machine);
  double sample_time = 0.01;

  exmo::LeverScript hold(const Vec3& levers, double seconds) const {
    return {{0.0, seconds}, {levers, levers}};
  }
  exmo::Recording record(const exmo::LeverScript& script, const Vec3& from,
                         const exmo::Fences* fences) const {
    if (!fences) return exmo::record_manual(plant, script, from, sample_time);
    exmo::LeverGuard guard(machine, *fences, plant, sample_time);
    return exmo::record_manual(plant, script, from, sample_time, 1, &guard);
  }
  Vec3 joints(const Vec3& lengths) const {
    Vec3 q;
    kinematics.joints_from_cylinders(lengths, q);
    return q;
  }
  // The least clearance of every guarded part (all of them) from a half-plane `type` at `level`
  // (outward: y for a ceiling, −y for a floor, x for a front wall, −x for a cab wall).
  double clearance(const Vec3& lengths, const std::string& type, double outward_level) const {
    const Pose p = pose(machine, joints(lengths));
    double nearest = std::numeric_limits<double>::infinity();
    for (const std::string part : {"teeth", "bucket", "bucket_pin", "arm_pin", "arm", "boom"}) {
      for (const Vec2& point : points_of(p, part)) {
        nearest = std::min(nearest, outward_level - outward(type, point));
      }
    }
    return nearest;
  }
};

exmo::Fences half_plane(const std::string& type, double outward_level, double margin) {
  exmo::Fences fences;
  exmo::Fence fence;
  fence.type = type == "ceiling"      ? exmo::FenceType::Ceiling
               : type == "floor"      ? exmo::FenceType::Floor
               : type == "front_wall" ? exmo::FenceType::FrontWall
                                      : exmo::FenceType::CabWall;
  fence.level = type == "ceiling" || type == "front_wall" ? outward_level : -outward_level;
  fences.fences.push_back(fence);
  fences.margin = margin;
  return fences;
}

double farthest_out(const Rig& rig, const Vec3& lengths, const std::string& type) {
  return -rig.clearance(lengths, type, 0.0);
}

struct Push {
  int drive;
  double lever;
};

// The boom or arm lever that drives the fixture furthest toward `type` in 1 s from the start.
Push strongest_push(const Rig& rig, const std::string& type) {
  Push best{0, 1.0};
  double gain = -1.0;
  for (int drive = 0; drive < 2; ++drive) {
    for (const double lever : {1.0, -1.0}) {
      Vec3 levers = Vec3::Zero();
      levers[drive] = lever;
      const exmo::Recording run = rig.record(rig.hold(levers, 1.0), rig.start, nullptr);
      const double moved =
          farthest_out(rig, run.positions.back(), type) - farthest_out(rig, rig.start, type);
      if (moved > gain) gain = moved, best = {drive, lever};
    }
  }
  return best;
}

TEST(FenceGuard, AFullLeverIntoEachFenceStopsOnTheAllowedSideWithinTheMargin) {
  const Rig rig;
  const double margin = 0.1;
  for (const std::string type : {"ceiling", "floor", "front_wall", "cab_wall"}) {
    SCOPED_TRACE(type);
    const Push push = strongest_push(rig, type);
    Vec3 levers = Vec3::Zero();
    levers[push.drive] = push.lever;
    // The fence 0.15 m beyond where the fixture starts: the unguarded lever crosses it.
    const double level = farthest_out(rig, rig.start, type) + 0.15;
    const exmo::Recording free = rig.record(rig.hold(levers, 5.0), rig.start, nullptr);
    double deepest = std::numeric_limits<double>::infinity();
    for (const Vec3& lengths : free.positions) {
      deepest = std::min(deepest, rig.clearance(lengths, type, level));
    }
    ASSERT_LT(deepest, -0.02) << "the unguarded lever does not reach the fence";

    const exmo::Fences fences = half_plane(type, level, margin);
    const exmo::Recording guarded = rig.record(rig.hold(levers, 5.0), rig.start, &fences);
    double least = std::numeric_limits<double>::infinity();
    for (const Vec3& lengths : guarded.positions) {
      least = std::min(least, rig.clearance(lengths, type, level));
    }
    EXPECT_GE(least, 0.0) << "a guarded part crossed the fence";
    const double final_clearance = rig.clearance(guarded.positions.back(), type, level);
    EXPECT_LE(final_clearance, margin) << "the guard stopped the fixture short of the margin";

    // Driving away from there: the same motion as without fences, for as long as it moves away
    // (an arc may turn back toward the fence later, where the guard rightly holds it again).
    const Vec3 from = guarded.positions.back();
    const exmo::Recording back_free = rig.record(rig.hold(-levers, 1.0), from, nullptr);
    const exmo::Recording back_guarded = rig.record(rig.hold(-levers, 1.0), from, &fences);
    std::size_t away = 1;
    while (away < back_free.positions.size() &&
           rig.clearance(back_free.positions[away], type, level) >=
               rig.clearance(back_free.positions[away - 1], type, level)) {
      ++away;
    }
    ASSERT_GE(away, 10u) << "the reversed lever does not move away for 0.1 s";
    const double moved = std::abs(back_free.positions[away - 1][push.drive] - from[push.drive]);
    EXPECT_GT(moved, 0.005);
    for (std::size_t k = 0; k < away; ++k) {
      EXPECT_NEAR(back_guarded.positions[k][push.drive], back_free.positions[k][push.drive], 1e-9)
          << "at " << back_free.times[k] << " s";
    }
  }
}

TEST(FenceGuard, OnlyTheDrivesThatMoveTowardTheFenceAreSlowed) {
  const Rig rig;
  const std::string type = "ceiling";
  // A ceiling 2 cm above the highest guarded part, inside the margin: the drive that lifts most
  // is held back, and the levers that lower pass whole.
  const double level = farthest_out(rig, rig.start, type) + 0.02;
  exmo::Fences fences = half_plane(type, level, 0.1);
  exmo::LeverGuard guard(rig.machine, fences, rig.plant, rig.sample_time);
  guard.sense(rig.start);
  const Push lift = strongest_push(rig, type);
  const Vec3 toward = lift.lever * Vec3::Unit(lift.drive);
  EXPECT_LT(std::abs(guard.levers(toward)[lift.drive]), 0.5);
  EXPECT_DOUBLE_EQ(guard.levers(-toward)[lift.drive], -toward[lift.drive]);
  // Beyond the margin nothing is slowed.
  exmo::LeverGuard far(rig.machine, half_plane(type, level + 0.5, 0.1), rig.plant, rig.sample_time);
  far.sense(rig.start);
  EXPECT_EQ(far.levers(Vec3(1.0, -1.0, 1.0)), Vec3(1.0, -1.0, 1.0));
  EXPECT_EQ(far.levers(Vec3(-1.0, 1.0, -1.0)), Vec3(-1.0, 1.0, -1.0));
}

TEST(FenceGuard, SensingAndGuardingAllocateNothing) {
  const Rig rig;
  exmo::LeverGuard guard(rig.machine, half_plane("floor", 2.0, 0.1), rig.plant, rig.sample_time);
  Vec3 passed = Vec3::Zero();
  const std::size_t before = exmo::testing::allocations();
  for (int k = 0; k < 100; ++k) {
    guard.sense(rig.start + Vec3::Constant(1e-4 * k));
    passed += guard.levers(Vec3(1.0, -1.0, 0.5));
  }
  EXPECT_EQ(exmo::testing::allocations(), before);
  EXPECT_TRUE(passed.allFinite());
}

TEST(FenceGuard, TeachWithFencesWritesTheFencesIntoItsProgram) {
  const std::string yaml = exmo::teach_in_program_yaml("exact", "recording.csv", 4, "levers.csv",
                                                       "/site/my fences.yaml");
  EXPECT_NE(yaml.find("fences: \"/site/my fences.yaml\"\n"), std::string::npos) << yaml;
  EXPECT_EQ(exmo::teach_in_program_yaml("exact", "recording.csv", 4, "levers.csv").find("fences"),
            std::string::npos);
}

}  // namespace
