// A recorded table (the paper's 4.2): the fixture's positions read at every sampling instant,
// as an operator drove it. Teach-in reproduces one; manual control at the desk makes one.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "exmo/core/kinematics.hpp"

namespace exmo {

//! A recorded table: one row of positions per recorded instant.
struct Recording {
  std::vector<double> times;    //!< s, increasing; any rate, not necessarily uniform
  std::vector<Vec3> positions;  //!< m (cylinders) or rad (joints), one per row
};

//! s; how far a recorded time may lie from a sampling instant and still be on the grid.
constexpr double recording_time_tolerance{1e-6};

//! An interval longer than this many times the recording's median interval is a gap: the rows
//! around it are too far apart to be one recording interpolated across.
constexpr double recording_gap_ratio{4.0};

//! m; a cylinder reading this far outside a stroke end is the sensors' noise at an end stop, not a
//! position outside the stroke: it is clamped to the end (exmo's own sensors read 0.01 mm of
//! noise; recordings at a hard stop were seen 0.02–0.04 mm past it).
constexpr double end_stop_noise{1e-4};

//! Clamps each cylinder reading within end_stop_noise outside its stroke to the stroke's end, in
//! a recording of cylinder lengths (a joint-space one is left as it is); the number of samples
//! it clamped a reading of.
int clamp_to_strokes(std::vector<Vec3>& positions, Space space, const Machine& machine);

//! What is wrong with a recorded sample: the column at fault (`t`, `boom`, …) and why.
struct RecordingFault {
  std::string column;
  std::string message;
};

//! Why a recorded position cannot be reached (a failed kinematics solve of it).
RecordingFault stroke_failure(const KinematicsResult& result, Space space, const Vec3& position);

//! What is wrong with the sample (t, position) recorded next after `recording`'s, or nothing.
//! Time must go forward; the position must lie inside the strokes, or within end_stop_noise of
//! them (teach-in clamps it).
std::optional<RecordingFault> next_sample_fault(const Recording& recording, double t,
                                                const Vec3& position, Space space,
                                                const Kinematics& kinematics);

//! A gap in a recording's times: the row after it and why.
struct RecordingGap {
  std::size_t row{0};
  std::string message;
};

//! The first interval longer than recording_gap_ratio × the median interval, or nothing.
//! `times` must be increasing.
std::optional<RecordingGap> recording_gap(const std::vector<double>& times);

//! Whether every time lies within recording_time_tolerance of times[0] + k·sample_time.
bool on_sampling_grid(const std::vector<double>& times, double sample_time);

//! The recording at t₀ + k·sample_time up to its last time: a natural cubic spline through
//! every recorded sample (continuous in acceleration), so any rate and non-uniform times become
//! the sampling period's. A recording already on the grid comes back unchanged. `times` must be
//! increasing, with at least 2 rows.
Recording resample(const Recording& recording, double sample_time);

}  // namespace exmo
