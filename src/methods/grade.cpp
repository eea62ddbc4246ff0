#include "exmo/methods/grade.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <utility>

#include "methods/pass_cycle.hpp"
#include "methods/planning.hpp"

namespace exmo {
namespace {

//! m; stations closer than this are one.
constexpr double station_tolerance{1e-9};

//! The first stretch of [from, to] that `profile` leaves without a height, if any.
std::optional<std::pair<double, double>> first_gap(const DesignProfile& profile, double from,
                                                   double to) {
  double covered = from;
  for (const ProfileRun& run : profile.runs) {
    if (run.points.back().x() < covered) continue;
    if (run.points.front().x() > covered + station_tolerance) {
      return std::pair{covered, std::min(run.points.front().x(), to)};
    }
    covered = run.points.back().x();
    if (covered >= to - station_tolerance) return std::nullopt;
  }
  return std::pair{covered, to};
}

void require_no_gap(const DesignProfile& profile, const GradeProgram& grade,
                    const std::string& surface, const char* what, const char* key) {
  if (const auto gap = first_gap(profile, grade.to_x, grade.from_x)) {
    throw PlanError(fmt::format("surface '{}' has no {} from x = {:.3f} to {:.3f} m, "
                                "within the cut from x = {:.3f} to {:.3f} m",
                                surface, what, gap->first, gap->second, grade.to_x, grade.from_x),
                    ErrorKind::Value, ErrorContext::at_key(key));
  }
}

//! y of the polyline through (x[i], y[i]), x rising, at `at` in [x.front(), x.back()].
double interpolate(const std::vector<double>& x, const std::vector<double>& y, double at) {
  const auto after = std::upper_bound(x.begin(), x.end(), at);
  if (after == x.begin()) return y.front();
  if (after == x.end()) return y.back();
  const auto i = static_cast<std::size_t>(after - x.begin());
  return y[i - 1] + (at - x[i - 1]) / (x[i] - x[i - 1]) * (y[i] - y[i - 1]);
}

//! Sorted, with stations within station_tolerance of the one before left out.
void sort_stations(std::vector<double>& x) {
  std::sort(x.begin(), x.end());
  x.erase(
      std::unique(x.begin(), x.end(), [](double a, double b) { return b - a < station_tolerance; }),
      x.end());
}

}  // namespace

GradePasses grade_passes(const GradeProgram& grade, double ground_y) {
  require_no_gap(grade.design, grade, grade.site.surface, "design", "site.surface");
  if (grade.existing) {
    require_no_gap(*grade.existing, grade, *grade.site.existing, "existing ground",
                   "site.existing");
  }
  const auto design_at = [&](double x) { return grade.design.height_at(x).value(); };
  const auto existing_at = [&](double x) {
    return grade.existing ? grade.existing->height_at(x).value() : ground_y;
  };
  // Both surfaces are straight between these stations.
  std::vector<double> x{grade.to_x, grade.from_x};
  const auto add_vertices = [&](const DesignProfile& profile) {
    for (const ProfileRun& run : profile.runs) {
      for (const Vec2& point : run.points) {
        if (point.x() > grade.to_x && point.x() < grade.from_x) x.push_back(point.x());
      }
    }
  };
  add_vertices(grade.design);
  if (grade.existing) add_vertices(*grade.existing);
  sort_stations(x);

  GradePasses out;
  for (const double at : x)
    out.deepest_cut = std::max(out.deepest_cut, existing_at(at) - design_at(at));
  if (!(out.deepest_cut > 0.0)) {
    throw PlanError(fmt::format("the design lies nowhere below the existing ground from "
                                "x = {:.3f} to {:.3f} m: there is nothing to cut",
                                grade.to_x, grade.from_x),
                    ErrorKind::Value, ErrorContext::at_key("site.surface"));
  }
  const auto passes = static_cast<std::size_t>(
      std::max(1.0, std::ceil(out.deepest_cut / grade.depth_per_pass - cycle_depth_tolerance)));
  // Where each level existing − k·depth_per_pass (k = 0: the ground itself) crosses the design,
  // so that every pass, and the soil each cuts, is straight between the stations.
  std::vector<double> crossings;
  for (std::size_t k = 0; k < passes; ++k) {
    const double drop = static_cast<double>(k) * grade.depth_per_pass;
    for (std::size_t i = 0; i + 1 < x.size(); ++i) {
      const double f0 = design_at(x[i]) - existing_at(x[i]) + drop;
      const double f1 = design_at(x[i + 1]) - existing_at(x[i + 1]) + drop;
      if ((f0 < 0.0 && f1 > 0.0) || (f0 > 0.0 && f1 < 0.0)) {
        crossings.push_back(x[i] + f0 / (f0 - f1) * (x[i + 1] - x[i]));
      }
    }
  }
  x.insert(x.end(), crossings.begin(), crossings.end());
  sort_stations(x);
  out.x = x;
  std::vector<double> design;
  for (const double at : x) {
    design.push_back(design_at(at));
    out.existing.push_back(existing_at(at));
  }
  for (std::size_t k = 1; k < passes; ++k) {
    std::vector<double> pass;
    for (std::size_t i = 0; i < x.size(); ++i) {
      pass.push_back(
          std::max(design[i], out.existing[i] - static_cast<double>(k) * grade.depth_per_pass));
    }
    out.passes.push_back(std::move(pass));
  }
  out.passes.push_back(std::move(design));
  return out;
}

ToolPath grade_pass_path(const GradePasses& passes, std::size_t k, double grade_tolerance) {
  const std::vector<double>& y = passes.passes[k];
  // From from_x towards the machine, a point kept where the polyline turns.
  std::vector<Vec2> points{{passes.x.back(), y.back()}};
  for (std::size_t i = passes.x.size() - 1; i-- > 0;) {
    const Vec2 point(passes.x[i], y[i]);
    if (i > 0) {
      const Vec2 next(passes.x[i - 1], y[i - 1]);
      const Vec2 along = next - points.back(), to_point = point - points.back();
      // Within a nanometre of the line from the last kept point to the next: no corner.
      if (std::abs(along.x() * to_point.y() - along.y() * to_point.x()) <=
          station_tolerance * along.norm()) {
        continue;
      }
    }
    points.push_back(point);
  }
  return ToolPath::rounded_polyline(std::move(points), 0.5 * grade_tolerance);
}

namespace {

//! The grade's passes as the shared pass machinery takes them.
detail::PassCycleSpec pass_spec(const Program& program, const GradePasses& passes) {
  const GradeProgram& grade = program.grade();
  detail::PassCycleSpec spec;
  spec.method = "grade";
  spec.cut = grade.cut;
  const std::size_t count = passes.passes.size();
  for (std::size_t k = 0; k < count; ++k) {
    spec.paths.push_back(grade_pass_path(passes, k, grade.grade_tolerance));
    const double depth =
        std::min(static_cast<double>(k + 1) * grade.depth_per_pass, passes.deepest_cut);
    spec.depths.push_back(depth);
    spec.names.push_back(k + 1 == count
                             ? fmt::format("pass {} of {}, along the design", k + 1, count)
                             : fmt::format("pass {} of {}, at most {:.3f} m below the existing "
                                           "ground",
                                           k + 1, count, depth));
  }
  spec.bottom = [passes](std::size_t done, double x) {
    return interpolate(passes.x, done == 0 ? passes.existing : passes.passes[done - 1], x);
  };
  spec.from_x = grade.from_x;
  spec.to_x = grade.to_x;
  spec.clearance = grade.clearance;
  spec.node_tolerance = grade.node_tolerance;
  return spec;
}

//! m²; the area between two of the stations' polylines where `upper` lies over `lower`.
double area_between(const std::vector<double>& x, const std::vector<double>& upper,
                    const std::vector<double>& lower) {
  double area = 0.0;
  for (std::size_t i = 0; i + 1 < x.size(); ++i) {
    // The stations hold every crossing, so the difference keeps its sign between two of them.
    area += 0.5 * (x[i + 1] - x[i]) *
            (std::max(0.0, upper[i] - lower[i]) + std::max(0.0, upper[i + 1] - lower[i + 1]));
  }
  return area;
}

//! The part of the table at time t, in words: "pass 2", "the move into pass 3".
std::string part_at(const std::vector<CyclePart>& parts, double t) {
  for (const CyclePart& part : parts) {
    if (t > part.end_time + 1e-12) continue;
    if (part.kind == CyclePartKind::Pass) return fmt::format("pass {}", part.pass);
    return part.pass == 0 ? std::string("the lift out")
                          : fmt::format("the move into pass {}", part.pass);
  }
  return "the end";
}

//! The deviations from the design: of the last pass, and the overdig of every sample. Throws
//! PlanError at the first sample below the design by more than grade_tolerance.
GradeSummary measure_grade(const GradeProgram& grade, const GradePasses& passes,
                           const SetPointTable& table, const std::vector<CyclePart>& parts) {
  GradeSummary summary;
  summary.tolerance = grade.grade_tolerance;
  for (std::size_t k = 0; k < passes.passes.size(); ++k) {
    summary.pass_areas.push_back(
        area_between(passes.x, k == 0 ? passes.existing : passes.passes[k - 1], passes.passes[k]));
  }
  for (const SetPoint& row : table.rows) {
    const std::optional<double> design = grade.design.height_at(row.tool.x);
    if (!design) continue;
    const double below = *design - row.tool.y;
    if (below > grade.grade_tolerance) {
      throw PlanError(
          fmt::format("grade: at t = {:.2f} s, in {}, the teeth at x = {:.3f} m are "
                      "{:.4f} m below the design, more than grade_tolerance {:.4f} m; "
                      "raise clearance",
                      row.t, part_at(parts, row.t), row.tool.x, below, grade.grade_tolerance),
          ErrorKind::Limit, ErrorContext::at_key("grade_tolerance"));
    }
    summary.max_overdig = std::max(summary.max_overdig, below);
  }
  const int last = static_cast<int>(passes.passes.size());
  double squares = 0.0;
  int samples = 0;
  for (const CyclePart& part : parts) {
    if (part.kind != CyclePartKind::Pass || part.pass != last) continue;
    for (const SetPoint& row : table.rows) {
      if (row.t < part.start_time - 1e-12 || row.t > part.end_time + 1e-12) continue;
      const double deviation = row.tool.y - grade.design.height_at(row.tool.x).value_or(row.tool.y);
      summary.max_deviation = std::max(summary.max_deviation, std::abs(deviation));
      squares += deviation * deviation;
      ++samples;
    }
  }
  summary.rms_deviation = samples > 0 ? std::sqrt(squares / samples) : 0.0;
  return summary;
}

void describe_grade(const GradeProgram& grade, const GradePasses& passes,
                    const detail::PassCycleSpec& spec, const detail::PassCycleRun& run,
                    const GradeSummary& measured, PlanSummary& summary) {
  const std::size_t count = passes.passes.size();
  summary.path = fmt::format("{} pass{} from the existing ground down to design surface '{}'",
                             count, count == 1 ? "" : "es", grade.site.surface);
  summary.nodal_points = 0;
  std::string areas;
  for (const double area : measured.pass_areas)
    areas += fmt::format("{}{:.4f}", areas.empty() ? "" : ", ", area);
  summary.notes.push_back(fmt::format(
      "grade: {} pass{} from x = {:.3f} to {:.3f} m, at most {:.3f} m deeper each, the deepest "
      "cut {:.3f} m; they cut {} m² of the arm plane; the last pass runs along the design within "
      "{:.4f} m (rms {:.4f} m), and no sample goes more than {:.4f} m below it",
      count, count == 1 ? "" : "es", grade.from_x, grade.to_x, grade.depth_per_pass,
      passes.deepest_cut, areas, measured.max_deviation, measured.rms_deviation,
      measured.max_overdig));
  detail::note_cuts(run.cuts, spec.depths, run.parts, summary);
  summary.warnings.insert(summary.warnings.end(), run.dips.begin(), run.dips.end());
}

//! The report's design line and existing ground, over the design's whole profile.
void mark_surfaces(const GradeProgram& grade, double ground_y, PlanMarks& marks) {
  for (const ProfileRun& run : grade.design.runs) marks.design.push_back(run.points);
  if (grade.existing) {
    for (const ProfileRun& run : grade.existing->runs) marks.existing.push_back(run.points);
  } else {
    marks.existing.push_back(
        {{grade.design.start_x(), ground_y}, {grade.design.end_x(), ground_y}});
  }
}

PlanError limit_break(const ValidationError& error) {
  return PlanError(fmt::format("grade breaks a limit: {}", error.what()), error);
}

}  // namespace

CyclePlan plan_grade_parts(const Program& program) {
  const GradeProgram& grade = program.grade();
  const CylinderLimits limits = planning_limits_of(program);
  const GradePasses passes = grade_passes(grade, program.machine.ground_y);
  const detail::PassCycleSpec spec = pass_spec(program, passes);
  detail::PassCycleRun run = detail::run_pass_cycle(program, spec);
  const GradeSummary measured = measure_grade(grade, passes, run.table, run.parts);

  CyclePlan result;
  Plan& plan = result.plan;
  plan = detail::begin_plan(program, limits, "constant speed cuts, time_optimal moves");
  plan.table = std::move(run.table);
  plan.table.space = plan.table.drives = program.machine.coordinates;
  describe_grade(grade, passes, spec, run, measured, plan.summary);
  detail::finish_plan(plan, limits_of(program), limit_break);
  plan.summary.grade = measured;
  mark_surfaces(grade, program.machine.ground_y, plan.marks);
  result.parts = std::move(run.parts);
  return result;
}

Plan plan_grade(const Program& program) { return plan_grade_parts(program).plan; }

}  // namespace exmo
