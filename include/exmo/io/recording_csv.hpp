// Recordings as CSV (the teach-in method's input, manual control's output): a header
// t,boom,arm,bucket, then one row per sampling instant.
#pragma once

#include <iosfwd>
#include <string>

#include "exmo/core/kinematics.hpp"
#include "exmo/core/recording.hpp"

namespace exmo {

//! Reads a teach-in CSV: a header naming the columns `t,boom,arm,bucket` (in SI: s, and m or
//! rad; further columns are ignored, so exmo's own setpoints.csv can be replayed), then one row
//! per sample. Time must increase uniformly at `sample_time` (each t within 1e-6 s of
//! t₀ + k·sample_time) and every position must lie inside the strokes. Throws ProgramError
//! naming `origin`, the line (the header is line 1) and the column: "taught.csv:14: bucket:
//! 1.300000 m is outside its stroke [0.840000, 1.260000] m".
Recording read_recording_csv(std::istream& in, const std::string& origin, Space space,
                             double sample_time, const Kinematics& kinematics);

//! Writes a recording as the teach-in method reads it: header t,boom,arm,bucket.
void write_recording_csv(const Recording& recording, std::ostream& out);

}  // namespace exmo
