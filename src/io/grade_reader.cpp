#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "exmo/io/site_file.hpp"
#include "exmo/methods/cpc.hpp"
#include "exmo/methods/grade.hpp"
#include "io/method_readers.hpp"
#include "io/site_reader.hpp"

namespace exmo {
namespace {

//! Passes a grade may take.
constexpr double max_grade_passes{1000};
//! m; the stations of the design whose reach is checked.
constexpr double reach_step{0.01};
//! m; the largest grade_tolerance: beyond it a grade is no longer to the design.
constexpr double max_grade_tolerance{0.1};

//! The first stretch of the last pass, along the design, that no allowed cutting angle reaches:
//! refused at site.surface, naming its stations.
void require_reachable_design(const YamlReader& reader, const YAML::Node& node,
                              const GradeProgram& grade, const GradePasses& passes,
                              const Kinematics& kinematics) {
  const ToolPath path = grade_pass_path(passes, passes.passes.size() - 1, grade.grade_tolerance);
  const int steps = static_cast<int>(std::ceil(path.length() / reach_step));
  bool outside = false;
  double first = 0.0, last = 0.0;
  for (int k = 0; k <= steps; ++k) {
    const ToolPath::Point point = path.at(path.length() * k / steps);
    const bool reached =
        holdable_cutting_angle(grade.cut, kinematics, point.position, point.tangent).has_value();
    if (!reached) {
      if (!outside) first = point.position.x();
      last = point.position.x();
      outside = true;
    } else if (outside) {
      break;
    }
  }
  if (outside) {
    reader.fail(node, "site.surface",
                fmt::format("the design from x = {:.3f} to {:.3f} m is out of reach at every "
                            "cutting angle in [{:.6g}, {:.6g}] rad",
                            std::min(first, last), std::max(first, last),
                            grade.cut.min_cutting_angle, grade.cut.max_cutting_angle),
                ErrorKind::Unreachable);
  }
}

}  // namespace

GradeProgram read_grade(const YamlReader& reader, const YAML::Node& root,
                        const Kinematics& kinematics, const std::filesystem::path& base_directory) {
  reader.expect_keys(
      root, "",
      {"machine", "method", "site", "depth_per_pass", "from_x", "to_x", "speed", "cutting_angle"},
      {"sample_time", "limits", "utilization", "faults", "simulation", "control", "fences",
       "fence_margin", "guard", "cutting_angle_step", "cutting_angle_range", "clearance",
       "grade_tolerance", "node_tolerance"});
  GradeProgram grade;
  const YAML::Node site = root["site"];
  grade.site = read_site(reader, site, base_directory);
  grade.depth_per_pass =
      reader.positive(root["depth_per_pass"], "depth_per_pass", Dimension::Length);
  grade.from_x = reader.quantity(root["from_x"], "from_x", Dimension::Length);
  grade.to_x = reader.quantity(root["to_x"], "to_x", Dimension::Length);
  if (!(grade.to_x < grade.from_x)) {
    reader.fail(root["to_x"], "to_x",
                fmt::format("{} m must be nearer the machine than from_x {} m: a pass is dragged "
                            "towards the machine",
                            grade.to_x, grade.from_x));
  }
  if (root["clearance"]) {
    grade.clearance = reader.positive(root["clearance"], "clearance", Dimension::Length);
  }
  if (root["grade_tolerance"]) {
    grade.grade_tolerance =
        reader.positive(root["grade_tolerance"], "grade_tolerance", Dimension::Length);
    if (grade.grade_tolerance > max_grade_tolerance) {
      reader.fail(
          root["grade_tolerance"], "grade_tolerance",
          fmt::format("{} m is more than {} m", grade.grade_tolerance, max_grade_tolerance));
    }
  }
  grade.cut = read_pass_cut(reader, root);

  try {
    SiteProfiles profiles = cut_site_profiles(grade.site);
    grade.design = std::move(profiles.design);
    grade.existing = std::move(profiles.existing);
  } catch (const Error& error) {
    reader.fail(site["design"], "site.design", error.what(), error.kind());
  }
  const GradePasses passes = [&] {
    try {
      return grade_passes(grade, kinematics.machine().ground_y);
    } catch (const PlanError& error) {
      const bool existing = error.key() == "site.existing";
      reader.fail(existing ? site["existing"] : site["surface"], error.key(), error.what(),
                  error.kind());
    }
  }();
  if (static_cast<double>(passes.passes.size()) > max_grade_passes) {
    reader.fail(root["depth_per_pass"], "depth_per_pass",
                fmt::format("{} m would cut the deepest {:.3f} m in more than {} passes",
                            grade.depth_per_pass, passes.deepest_cut, max_grade_passes));
  }
  require_reachable_design(reader, site["surface"], grade, passes, kinematics);
  grade.node_tolerance = read_node_tolerance(reader, root, {}, Dimension::Length);
  return grade;
}

}  // namespace exmo
