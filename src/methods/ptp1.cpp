#include "exmo/methods/ptp1.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "methods/planning.hpp"

namespace exmo {
namespace {

//! Share of the first and last segments (at most ptp1_max_ramp) over which the tool gathers
//! speed from rest and comes back to rest: the fixture starts and stops at rest.
constexpr double ptp1_ramp_share{0.1};
constexpr double ptp1_max_ramp{0.1};  //!< m

constexpr double two_pi = 2.0 * std::numbers::pi;

}  // namespace

double bucket_angle_of(const Ptp1Node& node, const Machine& machine) {
  return node.heading + node.cutting_angle - machine.teeth_angle;
}

Plan plan_ptp1(const Program& program) {
  const Ptp1Program& ptp1 = program.ptp1();
  const Kinematics kinematics(program.machine);
  const CylinderLimits limits = planning_limits_of(program);
  const std::size_t n = ptp1.points.size();

  std::vector<Vec2> positions;
  for (const Ptp1Node& node : ptp1.points) positions.emplace_back(node.x, node.y);
  ToolPath path = ToolPath::polyline(positions);
  // Node lengths along the path, and φ at each node unwrapped so that it turns the short way.
  std::vector<double> knots{0.0}, offsets{bucket_angle_of(ptp1.points[0], program.machine)};
  for (std::size_t k = 1; k < n; ++k) {
    knots.push_back(knots.back() + (positions[k] - positions[k - 1]).norm());
    const double phi = bucket_angle_of(ptp1.points[k], program.machine);
    offsets.push_back(offsets.back() + std::remainder(phi - offsets.back(), two_pi));
  }
  const ToolDrivePath drive(kinematics, path, knots, offsets, false);

  Plan plan = detail::begin_plan(program, limits, "conventional speeds");
  PlanSummary& summary = plan.summary;
  summary.path =
      fmt::format("work-space polyline through {} nodal points, {:.3f} m", n, path.length());
  summary.nodal_points = static_cast<int>(n);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    const Vec2 chord = positions[k + 1] - positions[k];
    const double direction = std::atan2(chord.y(), chord.x());
    const double off = std::remainder(ptp1.points[k].heading - direction, two_pi);
    if (std::abs(off) > 10.0 * std::numbers::pi / 180.0) {
      summary.warnings.push_back(fmt::format(
          "node {}: heading {:.3f} rad is {:.1f}° off the direction to node {} ({:.3f} rad); the "
          "cutting angle is held to the heading",
          k, ptp1.points[k].heading, off * 180.0 / std::numbers::pi, k + 1, direction));
    }
  }

  // Speeds: rest, a ramp to the first node's speed, the node speeds, a ramp back to rest.
  const double first = knots[1], last = knots.back() - knots[n - 2];
  const double ramp_in = std::min(ptp1_ramp_share * first, ptp1_max_ramp);
  const double ramp_out = std::min(ptp1_ramp_share * last, ptp1_max_ramp);
  std::vector<double> grid{0.0}, speeds{0.0};
  for (std::size_t k = 0; k < n; ++k) {
    double at = knots[k];
    if (k == 0) at = ramp_in;
    if (k == n - 1) at = knots.back() - ramp_out;
    grid.push_back(at);
    speeds.push_back(ptp1.points[k].speed);
  }
  grid.push_back(knots.back());
  speeds.push_back(0.0);
  try {
    const TimeLaw law = paced_law(grid, speeds, ptp1.total_time);
    detail::require_feasible_total_time(law, drive, limits, ptp1.total_time, "total_time",
                                        "the programmed conventional speeds");
    detail::require_table_rows(detail::table_rows(law.duration(), program.sample_time), program,
                               "total_time");
    plan.table = sample_table(kinematics, drive, law, program.sample_time);
  } catch (const std::invalid_argument& error) {
    throw PlanError(error.what(), error);
  }
  detail::finish_plan(
      plan, limits_of(program),
      [&](const ValidationError& error) {
        std::string hint;
        if (error.quantity == "acceleration") {
          hint =
              " (the velocity jumps where the path turns or the bucket angle's rate changes at a "
              "node: slow the tool there with a lower speed at that node, as the paper's extra "
              "nodes do)";
        }
        // Say where along the path, and which node is nearest.
        const std::size_t row = std::min<std::size_t>(error.sample, plan.table.rows.size() - 1);
        const double along = plan.table.rows[row].s;
        std::size_t nearest = 0;
        for (std::size_t k = 1; k < n; ++k) {
          if (std::abs(knots[k] - along) < std::abs(knots[nearest] - along)) nearest = k;
        }
        // Placed at the nearest node, with the validator's value and limit.
        ErrorContext context = error.context();
        context.key = fmt::format("points[{}]", nearest);
        return PlanError(
            fmt::format("ptp1 breaks a limit: {} at {:.3f} m along the path, nearest node {}{}",
                        error.what(), along, nearest, hint),
            ErrorKind::Limit, std::move(context));
      },
      positions);
  for (const Ptp1Node& node : ptp1.points) {
    plan.marks.node_velocities.emplace_back(node.speed * std::cos(node.heading),
                                            node.speed * std::sin(node.heading));
  }
  return plan;
}

}  // namespace exmo
