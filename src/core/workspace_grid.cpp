#include "exmo/core/workspace_grid.hpp"

#include <cmath>
#include <cstddef>

namespace exmo {

bool WorkspaceGrid::reached(double x, double y) const {
  const int column = static_cast<int>(std::floor((x - x0) / cell));
  const int row = static_cast<int>(std::floor((y - y0) / cell));
  for (const WorkspaceRun& run : runs) {
    if (run.row == row && run.first <= column && column <= run.last) return true;
  }
  return false;
}

WorkspaceGrid rasterize_workspace(const Kinematics& kinematics,
                                  const WorkspaceGridOptions& options) {
  const Machine& machine = kinematics.machine();
  const WorkspaceSummary summary = kinematics.summarize_workspace();
  WorkspaceGrid grid;
  grid.cell = summary.max_reach / options.cells_per_reach;
  grid.x0 = -summary.max_reach;
  grid.y0 = summary.min_y - grid.cell;
  grid.columns = static_cast<int>(std::ceil((summary.max_x + grid.cell - grid.x0) / grid.cell));
  grid.rows = static_cast<int>(std::ceil((summary.max_y + grid.cell - grid.y0) / grid.cell));
  const auto at = [&](int row, int column) {
    return static_cast<std::size_t>(row) * static_cast<std::size_t>(grid.columns) +
           static_cast<std::size_t>(column);
  };
  std::vector<char> reached(at(grid.rows, 0), 0);
  // Over the generalized coordinates: the strokes of a cylinder machine, the joint limits of a
  // joint machine (one imported from URDF, which has no cylinders).
  const Vec3 low = machine.min_coordinates(), high = machine.max_coordinates();
  const bool joint_machine = machine.coordinates == Space::Joints;
  const auto& samples = options.samples;
  Vec3 lengths, joints;  // lengths: the coordinates, m or rad
  ToolPose pose;
  for (int i = 0; i < samples[0]; ++i) {
    lengths[0] = low[0] + (high[0] - low[0]) * i / (samples[0] - 1);
    for (int j = 0; j < samples[1]; ++j) {
      lengths[1] = low[1] + (high[1] - low[1]) * j / (samples[1] - 1);
      for (int k = 0; k < samples[2]; ++k) {
        lengths[2] = low[2] + (high[2] - low[2]) * k / (samples[2] - 1);
        if (joint_machine) {
          pose = kinematics.tool_from_joints(lengths);
        } else if (!kinematics.tool_from_cylinders(lengths, joints, pose).ok()) {
          continue;
        }
        const int column = static_cast<int>(std::floor((pose.x - grid.x0) / grid.cell));
        const int row = static_cast<int>(std::floor((pose.y - grid.y0) / grid.cell));
        if (column >= 0 && column < grid.columns && row >= 0 && row < grid.rows) {
          reached[at(row, column)] = 1;
        }
      }
    }
  }
  for (int row = 0; row < grid.rows; ++row) {
    for (int column = 0; column < grid.columns;) {
      if (!reached[at(row, column)]) {
        ++column;
        continue;
      }
      const int first = column;
      while (column < grid.columns && reached[at(row, column)]) ++column;
      grid.runs.push_back({row, first, column - 1});
    }
  }
  return grid;
}

}  // namespace exmo
