// The workspace as a picture shows it: the cells of a grid over the machine frame that the teeth
// tip reaches at some bucket angle, found by sampling the three strokes, as runs of cells per row.
#pragma once

#include <array>
#include <vector>

#include "exmo/core/kinematics.hpp"

namespace exmo {

struct WorkspaceGridOptions {
  int cells_per_reach{100};                  //!< cells across the maximum reach
  std::array<int, 3> samples{121, 121, 41};  //!< cylinder positions per stroke (boom, arm, bucket)
};

//! One row's reached cells from `first` to `last` column, both included.
struct WorkspaceRun {
  int row{0}, first{0}, last{0};
};

//! Square cells of `cell` m; column c, row r covers x0 + c·cell … x0 + (c+1)·cell, and so in y.
struct WorkspaceGrid {
  double cell{0.0};         //!< m
  double x0{0.0}, y0{0.0};  //!< m, the grid's lower left corner in the machine frame
  int columns{0}, rows{0};
  std::vector<WorkspaceRun> runs;  //!< by row, then column

  //! Whether the cell holding (x, y) is reached.
  bool reached(double x, double y) const;
};

//! Samples every combination of the strokes (a cylinder machine's), each tip position marking
//! its cell. The grid spans −max_reach … max_x + a cell in x and min_y − a cell … max_y + a cell
//! in y.
WorkspaceGrid rasterize_workspace(const Kinematics& kinematics,
                                  const WorkspaceGridOptions& options = {});

}  // namespace exmo
