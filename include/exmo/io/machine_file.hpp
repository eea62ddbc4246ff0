// Machine files (docs/formats.md "Machine file") and the bundled presets: reading a machine's YAML
// strictly, with the file, line and key of every fault.
#pragma once

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "exmo/core/machine.hpp"

namespace exmo {

//! Loads a machine YAML file and checks it strictly, including that the linkage assembles over
//! every cylinder's whole stroke. Throws MachineError.
Machine load_machine_file(const std::filesystem::path& file);

//! Whether a machine argument names a file (it has a directory or ends in .yaml or .yml)
//! rather than a preset.
bool names_a_file(std::string_view name_or_path);

//! Loads a preset by name (`exact`) or, when the argument names a file, that file.
Machine load_machine(std::string_view name_or_path);

//! The names of the bundled presets, sorted.
std::vector<std::string> preset_names();

//! Where presets are looked for: $EXMO_MACHINES_DIR, then the source tree, then the install tree.
std::vector<std::filesystem::path> preset_directories();

}  // namespace exmo
