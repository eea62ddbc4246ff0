// The `control` key of a machine file or a program: the paper's position-controller parameters
// per drive, `control: {boom: {Kreg, Tireg, Tdreg}, arm: …, bucket: …}`.
#pragma once

#include <array>

#include "exmo/core/machine.hpp"
#include "io/yaml_reader.hpp"

namespace exmo {

//! The largest Kreg a file may set: far above any stable loop (the paper's are 7.3 and 10.3),
//! low enough that the valve command stays a finite share of the error.
constexpr double max_control_gain{1000.0};

//! Reads `node` (the `control` map) over `settings`: each key given replaces that drive's.
//! Kreg must be in (0, max_control_gain], Tireg and Tdreg ≥ 0 s (0: no integral, no derivative
//! action); errors name the key, "control.boom.Kreg: …".
void read_control(const YamlReader& reader, const YAML::Node& node,
                  std::array<ControlSetting, 3>& settings);

}  // namespace exmo
