// The reader of a program's fences (`fences`, `fence_margin`, `guard`; docs/fences.md), called by
// load_program with the common keys.
#pragma once

#include <filesystem>

#include "exmo/core/fences.hpp"
#include "io/yaml_reader.hpp"

namespace exmo {

//! The root's fences: a list, or the name of a fences file relative to `base_directory`; its
//! `fence_margin` (which wins over the file's) and `guard`. None without a `fences` key.
Fences read_fences(const YamlReader& reader, const YAML::Node& root,
                   const std::filesystem::path& base_directory);

}  // namespace exmo
