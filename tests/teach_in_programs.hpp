// Teach-in programs for the tests: a recording played back on exact's own limits, and what a
// plan of one says when it is refused.
#pragma once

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
