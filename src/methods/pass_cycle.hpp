// What work cycles and grading share (not installed): CPC passes along given paths, between them
// a move that lifts the bucket out over the end of one pass, carries it over the start of the
// next and lowers it in, at one or more stations with the machine travelling between them.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "exmo/methods/cycle.hpp"

namespace exmo::detail {

//! The passes of one station and how they are joined.
struct PassCycleSpec {
  std::string method;              //!< "cycle", "grade": what errors begin with
  CpcProgram cut;                  //!< speed and cutting angle of every pass (path unset)
  std::vector<ToolPath> paths;     //!< each pass's path, from from_x to to_x
  std::vector<double> depths;      //!< m, each pass's depth, for the parts and the notes
  std::vector<std::string> names;  //!< "pass 2 of 4, 0.300 m below the ground", for errors
  //! y at x of the bottom dug by the first `done` passes (0: the untouched surface). The moves
  //! are lifted `clearance` over the surface, and must not run below the bottom between the ends.
  std::function<double(std::size_t done, double x)> bottom;
  double from_x{0.0}, to_x{0.0};
  double clearance{0.2};
  int stations{1};
  double travel_time{0.0};  //!< s the fixture rests between stations
  double node_tolerance{default_node_tolerance};
  //! The key whose growth makes the table too long: per pass, and over the stations.
  std::string rows_key{"depth_per_pass"};
};

//! The passes and moves planned and put into one table, not yet validated.
struct PassCycleRun {
  std::vector<Plan> cuts;  //!< one CPC plan per pass
  SetPointTable table;
  std::vector<CyclePart> parts;
  std::vector<std::string> dips;  //!< warnings: a move that runs below the bottom dug so far
};

//! Plans every pass by CPC and every move time-optimally, and assembles the stations. Throws
//! PlanError naming the pass or the move that cannot be planned.
PassCycleRun run_pass_cycle(const Program& program, const PassCycleSpec& spec);

//! Each cut's warnings and notes, and its slowed stretches at their times in the table.
void note_cuts(const std::vector<Plan>& cuts, const std::vector<double>& depths,
               const std::vector<CyclePart>& parts, PlanSummary& summary);

}  // namespace exmo::detail
