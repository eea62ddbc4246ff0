// The workspace grid the desk shades (exmo/core/workspace_grid.hpp): the cells the tip reaches.
#include <gtest/gtest.h>

#include <filesystem>

#include "exmo/exmo.hpp"

namespace {

TEST(WorkspaceGrid, HoldsTheTipsTheStrokesReachAndNothingBeyond) {
  const exmo::Kinematics kinematics(exmo::load_machine("exact"));
  const exmo::WorkspaceGrid grid = exmo::rasterize_workspace(kinematics);
  const exmo::WorkspaceSummary summary = kinematics.summarize_workspace();
  EXPECT_DOUBLE_EQ(grid.cell, summary.max_reach / 100);
  ASSERT_FALSE(grid.runs.empty());
  // fk of 1.2, 1.2, 1.2 (x 2.208, y 0.127) and the strokes' ends are reached.
  EXPECT_TRUE(grid.reached(2.2078793862674506, 0.12708969689433042));
  for (const exmo::Vec3& lengths :
       {kinematics.machine().min_lengths(), kinematics.machine().max_lengths()}) {
    exmo::Vec3 joints;
    exmo::ToolPose pose;
    ASSERT_TRUE(kinematics.tool_from_cylinders(lengths, joints, pose).ok());
    EXPECT_TRUE(grid.reached(pose.x, pose.y)) << pose.x << ", " << pose.y;
  }
  EXPECT_FALSE(grid.reached(summary.max_reach + 0.1, 0.0));
  EXPECT_FALSE(grid.reached(0.0, summary.min_y - 0.5));
  // Runs by row, then column, inside the grid, never touching one another.
  for (std::size_t k = 0; k < grid.runs.size(); ++k) {
    const exmo::WorkspaceRun& run = grid.runs[k];
    EXPECT_LE(0, run.first);
    EXPECT_LE(run.first, run.last);
    EXPECT_LT(run.last, grid.columns);
    EXPECT_LT(run.row, grid.rows);
    if (k > 0) {
      const exmo::WorkspaceRun& before = grid.runs[k - 1];
      EXPECT_TRUE(before.row < run.row || before.last + 1 < run.first) << k;
    }
  }
}

TEST(WorkspaceGrid, FinerSamplingReachesAtLeastTheSameCells) {
  const exmo::Kinematics kinematics(exmo::load_machine("exact"));
  exmo::WorkspaceGridOptions coarse;
  coarse.samples = {21, 21, 11};
  const exmo::WorkspaceGrid few = exmo::rasterize_workspace(kinematics, coarse);
  const exmo::WorkspaceGrid many = exmo::rasterize_workspace(kinematics);
  for (const exmo::WorkspaceRun& run : few.runs) {
    for (int column = run.first; column <= run.last; ++column) {
      const double x = few.x0 + (column + 0.5) * few.cell, y = few.y0 + (run.row + 0.5) * few.cell;
      EXPECT_TRUE(many.reached(x, y)) << x << ", " << y;
    }
  }
}

TEST(WorkspaceGrid, AJointMachineIsShadedOverItsJointLimits) {
  // An imported machine has no cylinders: its workspace is what its joint limits reach.
  const auto file = std::filesystem::path(EXMO_SOURCE_DIR) / "examples" / "urdf" / "excavator.yaml";
  const exmo::Kinematics kinematics(exmo::load_machine(file.string()));
  ASSERT_EQ(kinematics.machine().coordinates, exmo::Space::Joints);
  const exmo::WorkspaceGrid grid = exmo::rasterize_workspace(kinematics);
  ASSERT_FALSE(grid.runs.empty());
  const exmo::Machine& machine = kinematics.machine();
  const exmo::Vec3 middle = 0.5 * (machine.min_coordinates() + machine.max_coordinates());
  for (const exmo::Vec3& joints : {machine.min_coordinates(), machine.max_coordinates(), middle}) {
    const exmo::ToolPose pose = kinematics.tool_from_joints(joints);
    EXPECT_TRUE(grid.reached(pose.x, pose.y)) << pose.x << ", " << pose.y;
  }
  EXPECT_FALSE(grid.reached(kinematics.summarize_workspace().max_reach + 0.1, 0.0));
}

}  // namespace
