// Recordings as CSV (the teach-in method's input, manual control's output): a header
// t,boom,arm,bucket, then one row per sampling instant.
#pragma once

#include <array>
#include <iosfwd>
#include <string>
#include <string_view>

#include "exmo/core/kinematics.hpp"
#include "exmo/core/recording.hpp"

namespace exmo {

//! The columns a recording must have, in the order of its triples (time first).
constexpr std::array<std::string_view, 4> recording_columns{"t", "boom", "arm", "bucket"};

//! Reads a teach-in CSV: a header naming the columns `t,boom,arm,bucket` (in SI: s, and m or
//! rad; further columns are ignored, so exmo's own setpoints.csv can be replayed), then one row
//! per sample. Time must increase, at any rate and not necessarily uniformly (teach-in resamples
//! it), with no gap (recording_gap), and every position must lie inside the strokes. Throws
//! ProgramError naming `origin`, the line (the header is line 1) and the column:
//! "taught.csv:14: bucket: 1.300000 m is outside its stroke [0.840000, 1.260000] m".
Recording read_recording_csv(std::istream& in, const std::string& origin, Space space,
                             const Kinematics& kinematics);

//! Writes a recording as the teach-in method reads it: header t,boom,arm,bucket.
void write_recording_csv(const Recording& recording, std::ostream& out);

//! The teach-in program that reproduces a recording file (decimated, the cycle closed), as
//! `exmo teach` writes it beside the recording: `machine` is a preset name or an absolute path,
//! `recorded_from` says in the comment what drove the valves; a `fences_file` (an absolute
//! path) is kept as the program's `fences`.
std::string teach_in_program_yaml(const std::string& machine, const std::string& recording_file,
                                  int decimate, const std::string& recorded_from,
                                  const std::string& fences_file = "");

}  // namespace exmo
