// A recorded table (the paper's 4.2): the fixture's positions read at every sampling instant,
// as an operator drove it. Teach-in reproduces one; manual control at the desk makes one.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "exmo/core/kinematics.hpp"

namespace exmo {

//! A recorded table: one row of positions per sampling instant.
struct Recording {
  std::vector<double> times;    //!< s, uniform at the sample time
  std::vector<Vec3> positions;  //!< m (cylinders) or rad (joints), one per row
};

//! s; how far a recorded time may lie from its sampling instant.
constexpr double recording_time_tolerance{1e-6};

//! What is wrong with a recorded sample: the column at fault (`t`, `boom`, …) and why.
struct RecordingFault {
  std::string column;
  std::string message;
};

//! Why a recorded position cannot be reached (a failed kinematics solve of it).
RecordingFault stroke_failure(const KinematicsResult& result, Space space, const Vec3& position);

//! What is wrong with the sample (t, position) recorded next after `recording`'s, or nothing.
//! Time must go on uniformly at the sample time; the position must lie inside the strokes.
std::optional<RecordingFault> next_sample_fault(const Recording& recording, double t,
                                                const Vec3& position, Space space,
                                                double sample_time, const Kinematics& kinematics);

}  // namespace exmo
