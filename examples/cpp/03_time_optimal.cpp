// 03: the shortest time law along a cubic path in cylinder space, under the cylinders' speed
// and acceleration limits and the pump flow; sampled every 10 ms and validated
// (docs/api/path.md, timing.md, setpoints.md).
#include <cstdio>

#include "exmo/core/setpoints.hpp"
#include "exmo/io/machine_file.hpp"

int main() {
  const exmo::Kinematics kinematics(exmo::load_machine("exact"));
  const exmo::CylinderLimits limits = exmo::CylinderLimits::from(kinematics.machine());
  const exmo::ConfigurationDrivePath path(
      kinematics,
      exmo::ConfigurationPath::cubic({{1.00, 1.20, 1.00}, {1.20, 1.40, 1.10}, {1.10, 1.50, 0.90}}),
      exmo::Space::Cylinders);
  const exmo::TimeLaw law = exmo::time_optimal_law(path, limits, 1000);
  const exmo::SetPointTable table = exmo::sample_table(kinematics, path, law, 0.01);
  exmo::validate(table, kinematics.machine(), limits);  // throws ValidationError on any breach

  double peak_flow = 0.0;
  for (const exmo::SetPoint& row : table.rows) peak_flow = std::max(peak_flow, row.pump_flow);
  std::printf("time optimal: %.3f s, %zu set points, peak pump flow %.1f of %.1f l/min\n",
              law.duration(), table.rows.size(), peak_flow * 60e3, limits.pump_flow_m3s * 60e3);
  const exmo::SetPoint& last = table.rows.back();
  std::printf("ends at %.6f, %.6f, %.6f m\n", last.cylinders[0], last.cylinders[1],
              last.cylinders[2]);
  return law.duration() > 0.0 && (last.cylinders - exmo::Vec3(1.10, 1.50, 0.90)).norm() < 1e-9 ? 0
                                                                                               : 1;
}
