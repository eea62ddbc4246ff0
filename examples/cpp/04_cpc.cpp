// 04: continuous path control: a program (the same YAML as a file) plans a horizontal cut at
// 0.15 m/s holding the cutting angle, relaxed by eq. (7) where the bucket cannot hold it
// (docs/api/program.md, plan.md, methods.md).
#include <cstdio>

#include "exmo/io/program_file.hpp"
#include "exmo/methods/planner.hpp"

int main() {
  const exmo::Program program = exmo::parse_program(R"(
machine: exact
method: cpc
path: {type: line, from: [2.7, -1.157], to: [1.5, -1.157]}
speed: 0.15
cutting_angle: 0.3
cutting_angle_step: 0.05
cutting_angle_range: [0.0, 1.2]
)",
                                                    ".");
  const exmo::Plan plan = exmo::plan(program);
  std::printf("%s: %.3f s, %d set points\n", plan.summary.path.c_str(), plan.summary.duration,
              plan.summary.samples);
  for (const std::string& warning : plan.summary.warnings) std::printf("  %s\n", warning.c_str());
  const exmo::SetPoint& middle = plan.table.rows[plan.table.rows.size() / 2];
  std::printf("halfway: tip (%.4f, %.4f) m, cutting angle %.4f rad\n", middle.tool.x, middle.tool.y,
              middle.cutting_angle);
  return std::abs(middle.tool.y + 1.157) < 1e-6 ? 0 : 1;
}
