// The program-file readers of each method, called by load_program once the common keys
// (machine, method, sample_time, limits, faults, simulation) are read. Each checks the root's
// keys: those and its method's own.
#pragma once

#include <filesystem>
#include <iosfwd>
#include <string>

#include "exmo/core/kinematics.hpp"
#include "exmo/core/recording.hpp"
#include "exmo/io/program_file.hpp"
#include "io/yaml_reader.hpp"

namespace exmo {

//! The program's `space`; without one, the machine's own coordinates. A joint machine refuses
//! `space: cylinders`.
Space read_space(const YamlReader& reader, const YAML::Node& root, const Machine& machine);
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

}  // namespace exmo
