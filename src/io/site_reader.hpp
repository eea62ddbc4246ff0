// Reading a program's `site` block, for the program reader and parse_site.
#pragma once

#include <filesystem>

#include "exmo/core/site.hpp"
#include "io/yaml_reader.hpp"

namespace exmo {

//! `node`, the `site` block, as a Site; a relative design path is relative to `base_directory`.
Site read_site(const YamlReader& reader, const YAML::Node& node,
               const std::filesystem::path& base_directory);

}  // namespace exmo
