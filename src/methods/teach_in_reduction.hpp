// Teach-in's reduction (the paper's 4.2), private to the methods: a recording reduced to the
// nodal points that decimation or a tolerance keeps, and reproduced between them: by the cubics
// at the recording's derivatives, limited so that no segment overshoots, or by the paper's
// linear PTP2 procedure with its corners rounded; the reproduction at every recorded sample.
#pragma once

#include <optional>
#include <vector>

#include "exmo/core/kinematics.hpp"
#include "exmo/methods/program.hpp"
#include "exmo/methods/teach_in.hpp"

namespace exmo::detail {

//! The recorded positions as cylinder lengths, and their joint angles.
struct RecordedDrives {
  std::vector<Vec3> cylinders;  //!< m
  std::vector<Vec3> joints;     //!< rad
};

//! A reproduction and what it was made from.
struct Reproduced {
  std::vector<Vec3> samples;  //!< the recording on the sampling grid, in the program's space
  bool resampled{false};      //!< whether the recording was off the grid and resampled onto it
  int clamped{0};             //!< readings within end_stop_noise past a stroke end, clamped
  TeachInReproduction result;
  std::optional<ConfigurationPath> path;  //!< the reproduction, s the time from the first row
  RecordedDrives recorded;                //!< of `samples`
};

//! Checks the program's recording (at least 2 finite samples, time increasing with no gap),
//! resamples it to the sample time if it is off that grid, and reduces and reproduces it.
//! Throws PlanError.
Reproduced reproduce(const Program& program, const Kinematics& kinematics);

}  // namespace exmo::detail
