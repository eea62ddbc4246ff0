#include "io/control_reader.hpp"

#include <fmt/format.h>

#include <string>

namespace exmo {

void read_control(const YamlReader& reader, const YAML::Node& node,
                  std::array<ControlSetting, 3>& settings) {
  reader.expect_keys(node, "control", {}, {"boom", "arm", "bucket"});
  for (const Drive drive : drives) {
    const std::string key = fmt::format("control.{}", name(drive));
    const YAML::Node gains = node[std::string(name(drive))];
    if (!gains) continue;
    reader.expect_keys(gains, key, {}, {"Kreg", "Tireg", "Tdreg"});
    ControlSetting& setting = settings[index(drive)];
    if (gains["Kreg"]) {
      const double gain = reader.quantity(gains["Kreg"], key + ".Kreg", Dimension::Dimensionless);
      if (!(gain > 0.0 && gain <= max_control_gain)) {
        reader.fail(gains["Kreg"], key + ".Kreg",
                    fmt::format("must be in (0, {}], got {}", max_control_gain, gain));
      }
      setting.gain = gain;
    }
    const auto time = [&](const char* name, std::optional<double>& value) {
      if (!gains[name]) return;
      const std::string dotted = fmt::format("{}.{}", key, name);
      value = reader.quantity(gains[name], dotted, Dimension::Time);
      if (!(*value >= 0.0)) {
        reader.fail(gains[name], dotted,
                    fmt::format("must be >= 0 s (0: none of that action), got {} s", *value));
      }
    };
    time("Tireg", setting.integral_time);
    time("Tdreg", setting.derivative_time);
  }
}

}  // namespace exmo
