// The program-file readers of each method, called by load_program once the common keys
// (machine, method, sample_time, limits, faults, simulation) are read. Each checks the root's
// keys: those and its method's own.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <string>
#include <vector>

#include "exmo/core/kinematics.hpp"
#include "exmo/core/recording.hpp"
#include "exmo/io/program_file.hpp"
#include "io/yaml_reader.hpp"

namespace exmo {

//! The program's `space`; without one, the machine's own coordinates. A joint machine refuses
//! `space: cylinders`.
Space read_space(const YamlReader& reader, const YAML::Node& root, const Machine& machine);
//! `node_tolerance` for a path whose segments have `segment_lengths` (in the unit of
//! `dimension`, Euclidean in the program's own space): an explicit value in [0, half the shortest
//! segment], named in the error; without one, the default, no more than that half.
double read_node_tolerance(const YamlReader& reader, const YAML::Node& root,
                           const std::vector<double>& segment_lengths, Dimension dimension);
//! `timing: {mode: trapezoid, speed, acceleration}` of a work-space path (PTP1, CPC): checks its
//! keys and reads both, positive, into `speed` (m/s) and `acceleration` (m/s²).
void read_trapezoid(const YamlReader& reader, const YAML::Node& timing, double& speed,
                    double& acceleration);
Ptp2Program read_ptp2(const YamlReader& reader, const YAML::Node& root,
                      const Kinematics& kinematics);
Ptp1Program read_ptp1(const YamlReader& reader, const YAML::Node& root,
                      const Kinematics& kinematics);
//! `base_directory` resolves the recording's path.
TeachInProgram read_teach_in(const YamlReader& reader, const YAML::Node& root,
                             const Kinematics& kinematics,
                             const std::filesystem::path& base_directory);
CpcProgram read_cpc(const YamlReader& reader, const YAML::Node& root, const Kinematics& kinematics);
CycleProgram read_cycle(const YamlReader& reader, const YAML::Node& root,
                        const Kinematics& kinematics);
//! The cut of every pass of a cycle or a grade: `speed`, `cutting_angle` and eq. (7)'s
//! `cutting_angle_step` and `cutting_angle_range`.
CpcProgram read_pass_cut(const YamlReader& reader, const YAML::Node& root);
//! `base_directory` resolves the site's design file.
GradeProgram read_grade(const YamlReader& reader, const YAML::Node& root,
                        const Kinematics& kinematics, const std::filesystem::path& base_directory);

}  // namespace exmo
