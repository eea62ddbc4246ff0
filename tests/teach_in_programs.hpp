// Teach-in programs for the tests: a recording played back on exact's own limits, what a plan
// of one says when it is refused, and the decimation study as docs/teach_in.md tabulates it.
#pragma once

#include <fmt/format.h>

#include <string>
#include <vector>

#include "exmo/exmo.hpp"

//! A teach-in program on exact whose recording is `positions`, one every `sample_time` from 0.
inline exmo::Program recorded_program(std::vector<exmo::Vec3> positions,
                                      double sample_time = 0.01) {
  exmo::Program program;
  program.method = exmo::TeachInProgram{};
  program.machine = exmo::load_machine("exact");
  program.limits = program.machine.hydraulics;
  program.sample_time = sample_time;
  for (std::size_t k = 0; k < positions.size(); ++k) {
    program.teach_in().times.push_back(k * sample_time);
  }
  program.teach_in().positions = std::move(positions);
  return program;
}

//! The PlanError's message, or "(no error)" when the program plans.
inline std::string teach_in_plan_error(const exmo::Program& program) {
  try {
    exmo::plan_teach_in(program);
  } catch (const exmo::PlanError& error) {
    return error.what();
  }
  return "(no error)";
}

//! The decimation study's results as the Markdown table docs/teach_in.md prints.
inline std::string study_table(const std::vector<exmo::DecimationResult>& results) {
  std::string table =
      "| N | kept samples | boom mm | arm mm | bucket mm | tool tip mm | valid table |\n"
      "|---|---|---|---|---|---|---|\n";
  for (const exmo::DecimationResult& result : results) {
    table += fmt::format("| {} | {} of {} | {:.4f} | {:.4f} | {:.4f} | {:.4f} | {} |\n",
                         result.decimate, result.kept_samples, result.recorded_samples,
                         result.cylinder_deviation[0] * 1e3, result.cylinder_deviation[1] * 1e3,
                         result.cylinder_deviation[2] * 1e3, result.tool_deviation * 1e3,
                         result.valid ? "yes" : "no: " + result.error);
  }
  return table;
}
