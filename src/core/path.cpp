#include "exmo/core/path.hpp"

#include <fmt/format.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "exmo/core/error.hpp"

namespace exmo {

std::string_view name(Interpolation interpolation) {
  switch (interpolation) {
    case Interpolation::Blend:
      return "blend";
    case Interpolation::Cubic:
      return "cubic";
    case Interpolation::Linear:
      break;
  }
  return "linear";
}

CubicCoefficients cubic_coefficients(double q_start, double q_end, double dq_start, double dq_end,
                                     double segment_length) {
  // Eq. (3) of the paper.
  const double l = segment_length;
  const double rise = q_end - q_start;
  return {q_start, dq_start, 3.0 / (l * l) * rise - 2.0 / l * dq_start - 1.0 / l * dq_end,
          -2.0 / (l * l * l) * rise + 1.0 / (l * l) * (dq_end + dq_start)};
}

ConfigurationPath::ConfigurationPath(Interpolation interpolation, std::vector<Vec3> nodes,
                                     bool nodes_may_repeat)
    : interpolation_(interpolation), nodes_(std::move(nodes)) {
  if (nodes_.size() < 2) {
    throw Error(ErrorKind::Value,
                fmt::format("a path needs at least 2 nodal points, got {}", nodes_.size()));
  }
  for (std::size_t k = 0; k < nodes_.size(); ++k) {
    if (!nodes_[k].allFinite()) {
      throw Error(ErrorKind::Value, fmt::format("nodal point {} is not finite", k));
    }
    if (!nodes_may_repeat && k > 0 && nodes_[k] == nodes_[k - 1]) {
      throw Error(
          ErrorKind::Value,
          fmt::format("nodal points {} and {} coincide: a segment needs a length", k - 1, k));
    }
  }
}

ConfigurationPath ConfigurationPath::linear(std::vector<Vec3> nodes) {
  return ConfigurationPath(Interpolation::Linear, std::move(nodes));
}

double corner_half_width(const Vec3& incoming, const Vec3& outgoing, double node_tolerance,
                         double max_half_width) {
  const double turn = (outgoing - incoming).norm();
  if (!(turn * max_half_width > 4.0 * node_tolerance)) return max_half_width;
  return 4.0 * node_tolerance / turn;
}

ConfigurationPath ConfigurationPath::blend(std::vector<Vec3> nodes, double half_width,
                                           double node_tolerance) {
  if (!(half_width > 0.0 && half_width <= 0.5)) {
    throw Error(ErrorKind::Value,
                fmt::format("blend half-width {} is outside (0, 0.5] of a segment", half_width));
  }
  if (!(node_tolerance > 0.0)) {
    throw Error(ErrorKind::Value,
                fmt::format("a blend's node tolerance must be > 0, got {}", node_tolerance));
  }
  ConfigurationPath path(Interpolation::Blend, std::move(nodes));
  const std::vector<Vec3>& q = path.nodes_;
  path.half_widths_.assign(q.size(), 0.0);
  for (std::size_t k = 1; k + 1 < q.size(); ++k) {
    path.half_widths_[k] =
        corner_half_width(q[k] - q[k - 1], q[k + 1] - q[k], node_tolerance, half_width);
  }
  return path;
}

ConfigurationPath ConfigurationPath::rounded(std::vector<Vec3> nodes, double node_tolerance) {
  if (node_tolerance == 0.0 || nodes.size() < 3) return linear(std::move(nodes));
  return blend(std::move(nodes), 0.5, node_tolerance);
}

ConfigurationPath ConfigurationPath::cubic(std::vector<Vec3> nodes, std::vector<Vec3> derivatives) {
  ConfigurationPath path(Interpolation::Cubic, std::move(nodes));
  const std::vector<Vec3>& q = path.nodes_;
  const std::size_t n = q.size();
  if (derivatives.empty()) {
    derivatives.assign(n, Vec3::Zero());
    for (std::size_t k = 1; k + 1 < n; ++k) {
      for (int i = 0; i < 3; ++i) {
        const double before = q[k][i] - q[k - 1][i], after = q[k + 1][i] - q[k][i];
        if (before * after <= 0.0) continue;  // the coordinate turns back (or rests): stop it
        const double mean = 0.5 * (before + after);
        const double limit = 3.0 * std::min(std::abs(before), std::abs(after));
        derivatives[k][i] = std::clamp(mean, -limit, limit);
      }
    }
  } else if (derivatives.size() != n) {
    throw Error(ErrorKind::Value,
                fmt::format("derivatives: {} given for {} nodal points; give one per node",
                            derivatives.size(), n));
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (!derivatives[k].allFinite()) {
      throw Error(ErrorKind::Value, fmt::format("derivatives: node {} is not finite", k));
    }
  }
  for (std::size_t k = 0; k + 1 < n; ++k) {
    std::array<CubicCoefficients, 3> segment;
    for (int i = 0; i < 3; ++i) {
      segment[i] =
          cubic_coefficients(q[k][i], q[k + 1][i], derivatives[k][i], derivatives[k + 1][i], 1.0);
    }
    path.cubics_.push_back(segment);
  }
  path.derivatives_ = std::move(derivatives);
  return path;
}

ConfigurationPath ConfigurationPath::cubic_on_grid(std::vector<Vec3> nodes,
                                                   std::vector<Vec3> derivatives,
                                                   const std::vector<int>& grid_indices,
                                                   double grid_step) {
  // Time passes between knots, so a node may repeat: the fixture rests there.
  ConfigurationPath path(Interpolation::Cubic, std::move(nodes), true);
  const std::vector<Vec3>& q = path.nodes_;
  const std::size_t n = q.size();
  if (derivatives.size() != n || grid_indices.size() != n) {
    throw Error(ErrorKind::Value,
                fmt::format("a cubic on a grid needs one derivative and one knot per nodal point "
                            "({}), got {} and {}",
                            n, derivatives.size(), grid_indices.size()));
  }
  if (!(grid_step > 0.0)) {
    throw Error(ErrorKind::Value, fmt::format("grid step {} must be positive", grid_step));
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (k > 0 && grid_indices[k] <= grid_indices[k - 1]) {
      throw Error(ErrorKind::Value, fmt::format("knot {} does not come after knot {}", k, k - 1));
    }
    if (!derivatives[k].allFinite()) {
      throw Error(ErrorKind::Value, fmt::format("derivatives: node {} is not finite", k));
    }
    path.knots_.push_back(grid_indices[k] * grid_step);
  }
  for (std::size_t k = 0; k + 1 < n; ++k) {
    // The segment's length from the indices, not the knots' difference, so that it is exact.
    const double length = (grid_indices[k + 1] - grid_indices[k]) * grid_step;
    std::array<CubicCoefficients, 3> segment;
    for (int i = 0; i < 3; ++i) {
      segment[i] = cubic_coefficients(q[k][i], q[k + 1][i], derivatives[k][i],
                                      derivatives[k + 1][i], length);
    }
    path.cubics_.push_back(segment);
  }
  path.derivatives_ = std::move(derivatives);
  return path;
}

ConfigurationPath ConfigurationPath::blend_on_knots(std::vector<Vec3> nodes,
                                                    std::vector<double> knots,
                                                    std::vector<double> half_widths) {
  ConfigurationPath path(Interpolation::Blend, std::move(nodes), true);
  const std::size_t n = path.nodes_.size();
  if (knots.size() != n || half_widths.size() != n) {
    throw Error(ErrorKind::Value,
                fmt::format("a blend on knots needs one knot and one half-width per nodal point "
                            "({}), got {} and {}",
                            n, knots.size(), half_widths.size()));
  }
  half_widths.front() = half_widths.back() = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(knots[k]) || (k > 0 && !(knots[k] > knots[k - 1]))) {
      throw Error(ErrorKind::Value, fmt::format("knot {} does not come after knot {}", k, k - 1));
    }
    if (!(half_widths[k] >= 0.0)) {
      throw Error(ErrorKind::Value,
                  fmt::format("blend half-width {} at node {} is negative", half_widths[k], k));
    }
    if (k == 0) continue;
    // Rounding allowance: two blends that fill a segment meet where its knots' difference is.
    const double length = knots[k] - knots[k - 1];
    if (half_widths[k - 1] + half_widths[k] > length + 1e-9 * std::abs(knots[k])) {
      throw Error(ErrorKind::Value,
                  fmt::format("the blends at nodes {} and {} overlap: {} + {} > {}", k - 1, k,
                              half_widths[k - 1], half_widths[k], length));
    }
  }
  path.knots_ = std::move(knots);
  path.half_widths_ = std::move(half_widths);
  return path;
}

int ConfigurationPath::segment_at(double s) const {
  const int last = segments() - 1;
  if (!(s > 0.0)) return 0;
  if (knots_.empty()) return std::min(static_cast<int>(std::floor(s)), last);
  const auto after = std::upper_bound(knots_.begin(), knots_.end(), s);
  return std::min(static_cast<int>(after - knots_.begin()) - 1, last);
}

PathPoint ConfigurationPath::at(double s, Side side) const {
  s = std::clamp(s, 0.0, length());
  int k = segment_at(s);
  // Arriving at an interior knot is the end of the segment before it.
  if (side == Side::Before && k > 0 && s == knot(k)) --k;
  const double l = s - knot(k);
  const Vec3 chord = nodes_[k + 1] - nodes_[k];
  PathPoint point;
  switch (interpolation_) {
    case Interpolation::Linear:
      point.q = nodes_[k] + l * chord;
      point.dq = chord;
      return point;
    case Interpolation::Blend: {
      // Near interior node j, u = s − s_j ∈ [−b, b] runs on the parabola that leaves the
      // incoming chord at u = −b and joins the outgoing one at u = b; at u = ±b `side` picks the
      // piece. The parabola's ends are compared as breaks() computes them, s_j ± b, so that a
      // grid point at a break gets the side it asks for whatever the rounding of s − s_j.
      const bool after = side == Side::After;
      int node = -1;
      for (const int j : {k, k + 1}) {
        if (j < 1 || j >= segments()) continue;
        const double from = knot(j) - half_widths_[j], to = knot(j) + half_widths_[j];
        if (after ? (s >= from && s < to) : (s > from && s <= to)) {
          node = j;
          break;
        }
      }
      const auto slope = [this](int segment) {
        const Vec3 rise = nodes_[segment + 1] - nodes_[segment];
        return knots_.empty() ? rise : Vec3(rise / (knots_[segment + 1] - knots_[segment]));
      };
      if (node < 0) {
        point.dq = slope(k);
        point.q = nodes_[k] + l * point.dq;
        return point;
      }
      const BlendPoint<Vec3> blend = parabolic_blend(nodes_[node], slope(node - 1), slope(node),
                                                     half_widths_[node], s - knot(node));
      point.q = blend.position;
      point.dq = blend.rate;
      point.ddq = blend.bend;
      return point;
    }
    case Interpolation::Cubic:
      for (int i = 0; i < 3; ++i) {
        const CubicCoefficients& c = cubics_[k][i];
        point.q[i] = c.a0 + l * (c.a1 + l * (c.a2 + l * c.a3));
        point.dq[i] = c.a1 + l * (2.0 * c.a2 + 3.0 * l * c.a3);
        point.ddq[i] = 2.0 * c.a2 + 6.0 * l * c.a3;
      }
      if (!knots_.empty() && s == length()) {
        // A cubic on a grid reproduces recorded samples: it ends on the last one exactly, not
        // on the polynomial's rounding of it.
        point.q = nodes_.back();
        point.dq = derivatives_.back();
      }
      return point;
  }
  return point;
}

std::vector<double> ConfigurationPath::breaks() const {
  std::vector<double> values;
  for (int k = 1; k < segments(); ++k) {
    if (interpolation_ != Interpolation::Blend) {
      values.push_back(knot(k));
      continue;
    }
    // A blend ends where the next begins when they fill a segment: one break there; a sharp
    // corner (half-width 0) is one break too.
    const double half_width = half_widths_[k];
    if (values.empty() || values.back() < knot(k) - half_width) {
      values.push_back(knot(k) - half_width);
    }
    if (half_width > 0.0) values.push_back(knot(k) + half_width);
  }
  return values;
}

ToolPath ToolPath::polyline(std::vector<Vec2> points) {
  if (points.size() < 2) {
    throw Error(ErrorKind::Value,
                fmt::format("a polyline needs at least 2 points, got {}", points.size()));
  }
  ToolPath path;
  path.cumulative_.push_back(0.0);
  for (std::size_t k = 0; k + 1 < points.size(); ++k) {
    const double length = (points[k + 1] - points[k]).norm();
    if (!(length > 0.0)) {
      throw Error(
          ErrorKind::Value,
          fmt::format("path points {} and {} coincide: a segment needs a length", k, k + 1));
    }
    path.cumulative_.push_back(path.cumulative_.back() + length);
  }
  path.vertices_ = std::move(points);
  return path;
}

ToolPath ToolPath::rounded_polyline(std::vector<Vec2> points, double node_tolerance) {
  ToolPath path = polyline(std::move(points));
  if (!(node_tolerance > 0.0)) return path;
  const std::vector<Vec2>& v = path.vertices_;
  const std::vector<double>& l = path.cumulative_;
  path.half_lengths_.assign(v.size(), 0.0);
  for (std::size_t k = 1; k + 1 < v.size(); ++k) {
    const Vec2 incoming = (v[k] - v[k - 1]) / (l[k] - l[k - 1]);
    const Vec2 outgoing = (v[k + 1] - v[k]) / (l[k + 1] - l[k]);
    const double turn = (outgoing - incoming).norm();
    const double room = 0.5 * std::min(l[k] - l[k - 1], l[k + 1] - l[k]);
    if (turn > 1e-12) path.half_lengths_[k] = std::min(room, 4.0 * node_tolerance / turn);
  }
  return path;
}

ToolPath ToolPath::with_heading_turns(const std::vector<double>& half_lengths) const {
  ToolPath path = *this;
  const std::vector<double>& l = cumulative_;
  path.turn_half_lengths_.assign(vertices_.size(), 0.0);
  for (std::size_t k = 1; k + 1 < vertices_.size() && k < half_lengths.size(); ++k) {
    const double room = 0.5 * std::min(l[k] - l[k - 1], l[k + 1] - l[k]);
    path.turn_half_lengths_[k] = std::min(room, std::max(half_lengths[k], corner_half_length(k)));
  }
  return path;
}

ToolPath ToolPath::line(const Vec2& from, const Vec2& to) { return polyline({from, to}); }

ToolPath ToolPath::arc(const Vec2& center, double radius, double from_angle, double to_angle) {
  if (!(radius > 0.0) || !std::isfinite(radius)) {
    throw Error(ErrorKind::Value, fmt::format("arc radius {} must be positive", radius));
  }
  if (!(std::abs(to_angle - from_angle) > 0.0)) {
    throw Error(ErrorKind::Value, "arc from_angle and to_angle are equal: the arc has no length");
  }
  ToolPath path;
  path.is_arc_ = true;
  path.center_ = center;
  path.radius_ = radius;
  path.from_angle_ = from_angle;
  path.direction_ = to_angle > from_angle ? 1.0 : -1.0;
  path.cumulative_ = {0.0, radius * std::abs(to_angle - from_angle)};
  return path;
}

ToolPath::Point ToolPath::at(double l, Side side) const {
  l = std::clamp(l, 0.0, length());
  Point point;
  if (is_arc_) {
    const double angle = from_angle_ + direction_ * l / radius_;
    const Vec2 radial(std::cos(angle), std::sin(angle));
    point.position = center_ + radius_ * radial;
    point.tangent = direction_ * Vec2(-radial.y(), radial.x());
    point.curvature = direction_ / radius_;
    point.bend = -radial / radius_;
    return point;
  }
  const auto after = std::upper_bound(cumulative_.begin() + 1, cumulative_.end() - 1, l);
  std::size_t k = static_cast<std::size_t>(after - cumulative_.begin()) - 1;
  if (side == Side::Before && k > 0 && l == cumulative_[k]) --k;  // arriving at vertex k
  // Within the blend around vertex j, u = l − l_j ∈ [−w, w] runs on the parabola that leaves
  // the incoming direction at u = −w and joins the outgoing one at u = w.
  const bool leaving = side == Side::After;
  for (const std::size_t j : {k, k + 1}) {
    const double w = corner_half_length(j);
    if (w == 0.0 || j == 0 || j + 1 >= vertices_.size()) continue;
    const double u = l - cumulative_[j];
    if (leaving ? (u >= -w && u < w) : (u > -w && u <= w)) {
      const Vec2 incoming =
          (vertices_[j] - vertices_[j - 1]) / (cumulative_[j] - cumulative_[j - 1]);
      const Vec2 outgoing =
          (vertices_[j + 1] - vertices_[j]) / (cumulative_[j + 1] - cumulative_[j]);
      const BlendPoint<Vec2> blend = parabolic_blend(vertices_[j], incoming, outgoing, w, u);
      point.bend = blend.bend;
      point.tangent = blend.rate;
      point.position = blend.position;
      const double speed_squared = point.tangent.squaredNorm();
      // A full reversal stops the tip at the blend's middle, where the heading has no rate.
      if (speed_squared > 1e-18) {
        point.curvature =
            (point.tangent.x() * point.bend.y() - point.tangent.y() * point.bend.x()) /
            speed_squared;
      }
      return point;
    }
  }
  const Vec2 chord = vertices_[k + 1] - vertices_[k];
  const double segment_length = cumulative_[k + 1] - cumulative_[k];
  point.tangent = chord / segment_length;
  point.position = vertices_[k] + (l - cumulative_[k]) * point.tangent;
  return point;
}

std::vector<double> ToolPath::blend_ends() const {
  std::vector<double> lengths;
  for (std::size_t k = 1; k + 1 < vertices_.size(); ++k) {
    const double w = corner_half_length(k);
    if (w == 0.0) continue;
    if (lengths.empty() || lengths.back() < cumulative_[k] - w) {
      lengths.push_back(cumulative_[k] - w);
    }
    lengths.push_back(cumulative_[k] + w);
  }
  return lengths;
}

Vec3 ToolPath::held_heading(double l, Side side) const {
  const Point point = at(l, side);
  const Vec3 own(std::atan2(point.tangent.y(), point.tangent.x()), point.curvature, 0.0);
  if (is_arc_ || (half_lengths_.empty() && turn_half_lengths_.empty())) return own;
  l = std::clamp(l, 0.0, length());
  const auto after = std::upper_bound(cumulative_.begin() + 1, cumulative_.end() - 1, l);
  std::size_t k = static_cast<std::size_t>(after - cumulative_.begin()) - 1;
  if (side == Side::Before && k > 0 && l == cumulative_[k]) --k;
  const bool leaving = side == Side::After;
  for (const std::size_t j : {k, k + 1}) {
    const double w = heading_turn_half_length(j);
    if (w == 0.0 || j == 0 || j + 1 >= vertices_.size()) continue;
    const double u = l - cumulative_[j];
    if (!(leaving ? (u >= -w && u < w) : (u > -w && u <= w))) continue;
    const Vec2 incoming = vertices_[j] - vertices_[j - 1],
               outgoing = vertices_[j + 1] - vertices_[j];
    const double from = std::atan2(incoming.y(), incoming.x());
    const double turn =
        std::remainder(std::atan2(outgoing.y(), outgoing.x()) - from, 2.0 * std::numbers::pi);
    // Smoothstep 3τ² − 2τ³ over the blend: its slope is 0 at both ends, as the segments' is.
    const double tau = (u + w) / (2.0 * w);
    return {from + turn * tau * tau * (3.0 - 2.0 * tau), turn * 6.0 * tau * (1.0 - tau) / (2.0 * w),
            turn * (6.0 - 12.0 * tau) / (4.0 * w * w)};
  }
  return own;
}

std::vector<double> ToolPath::corners() const {
  std::vector<double> lengths;
  for (std::size_t k = 1; k + 1 < vertices_.size(); ++k) {
    const Vec2 before = vertices_[k] - vertices_[k - 1], after = vertices_[k + 1] - vertices_[k];
    const double turn = before.x() * after.y() - before.y() * after.x();
    if (corner_half_length(k) > 0.0) continue;
    if (std::abs(turn) > 1e-12 * before.norm() * after.norm() || before.dot(after) < 0.0) {
      lengths.push_back(cumulative_[k]);
    }
  }
  return lengths;
}

namespace {

// With s-derivatives θ' and θ'', L' = (dL/dθ)·θ' and L'' = (dL/dθ)·θ'' + (d²L/dθ²)·θ'²; the
// inverse solves the same for θ.
void cylinders_from_state(const LinkageState& state, const PathPoint& joints,
                          PathPoint& cylinders) {
  cylinders.q = state.lengths;
  cylinders.dq = state.length_rates.cwiseProduct(joints.dq);
  cylinders.ddq = state.length_rates.cwiseProduct(joints.ddq) +
                  state.length_curvatures.cwiseProduct(joints.dq.cwiseAbs2());
}

void joints_from_state(const LinkageState& state, const PathPoint& cylinders, PathPoint& joints) {
  joints.q = state.joints;
  joints.dq = cylinders.dq.cwiseQuotient(state.length_rates);
  joints.ddq = (cylinders.ddq - state.length_curvatures.cwiseProduct(joints.dq.cwiseAbs2()))
                   .cwiseQuotient(state.length_rates);
}

}  // namespace

KinematicsResult drive_point_from_configuration(const Kinematics& kinematics, Space space,
                                                const PathPoint& q, DrivePoint& point) {
  LinkageState state;
  if (space == Space::Cylinders) {
    point.cylinders = q;
    if (const KinematicsResult result = kinematics.state_from_cylinders(q.q, state); !result.ok()) {
      return result;
    }
    joints_from_state(state, point.cylinders, point.joints);
  } else {
    point.joints = q;
    if (const KinematicsResult result = kinematics.state_from_joints(q.q, state); !result.ok()) {
      return result;
    }
    cylinders_from_state(state, point.joints, point.cylinders);
  }
  point.tool = state.tool;
  point.tool_rate = state.tool_jacobian * point.joints.dq;
  return {};
}

KinematicsResult drive_point_from_tool_motion(const Kinematics& kinematics,
                                              const ToolMotion& motion, DrivePoint& point) {
  Vec3 joints;
  if (const KinematicsResult result = kinematics.joints_from_tool(motion.pose, joints);
      !result.ok()) {
    return result;
  }
  LinkageState state;
  if (const KinematicsResult result = kinematics.state_from_joints(joints, state); !result.ok()) {
    return result;
  }
  // θ' = J⁻¹·p' and θ'' = J⁻¹·(p'' − bias(θ, θ')), J = d(x, y, φ)/dθ, regular inside the strokes
  // (its determinant is l_boom·l_arm·sin θ_arm).
  const Eigen::PartialPivLU<Mat3> tool_jacobian(state.tool_jacobian);
  point.joints.q = joints;
  point.joints.dq = tool_jacobian.solve(motion.rate);
  point.joints.ddq = tool_jacobian.solve(
      motion.acceleration - kinematics.tool_acceleration_bias(joints, point.joints.dq));
  cylinders_from_state(state, point.joints, point.cylinders);
  point.tool = state.tool;
  point.tool_rate = motion.rate;
  return {};
}

KinematicsResult cylinders_from_tool_motion(const Kinematics& kinematics, const ToolMotion& motion,
                                            PathPoint& cylinders, PathPoint& joints) {
  DrivePoint point;
  const KinematicsResult result = drive_point_from_tool_motion(kinematics, motion, point);
  cylinders = point.cylinders;
  joints = point.joints;
  return result;
}

ConfigurationDrivePath::ConfigurationDrivePath(const Kinematics& kinematics, ConfigurationPath path,
                                               Space space)
    : kinematics_(kinematics), path_(std::move(path)), space_(space) {}

KinematicsResult ConfigurationDrivePath::evaluate(double s, DrivePoint& point, Side side) const {
  return drive_point_from_configuration(kinematics_, space_, path_.at(s, side), point);
}

std::vector<double> ConfigurationDrivePath::breaks() const {
  return path_.stops_at_nodes() ? std::vector<double>{} : path_.breaks();
}

std::vector<double> ConfigurationDrivePath::stops() const {
  std::vector<double> stops;
  if (path_.stops_at_nodes()) {
    for (int k = 1; k < path_.segments(); ++k) stops.push_back(path_.knot(k));
  }
  return stops;
}

ToolDrivePath::ToolDrivePath(const Kinematics& kinematics, ToolPath path, std::vector<double> knots,
                             std::vector<double> offsets, bool holds_heading,
                             std::vector<double> knot_blends)
    : kinematics_(kinematics),
      path_(std::move(path)),
      knots_(std::move(knots)),
      offsets_(std::move(offsets)),
      knot_blends_(std::move(knot_blends)),
      holds_heading_(holds_heading) {
  if (knots_.size() < 2 || knots_.size() != offsets_.size() ||
      !std::is_sorted(knots_.begin(), knots_.end()) ||
      !(knot_blends_.empty() || knot_blends_.size() == knots_.size())) {
    throw Error(ErrorKind::Value,
                "bucket-angle knots must be ascending, at least 2, one offset (and blend) each");
  }
  if (knot_blends_.empty()) knot_blends_.assign(knots_.size(), 0.0);
}

ToolMotion ToolDrivePath::motion(double s, Side side) const {
  s = std::clamp(s, 0.0, path_.length());
  const ToolPath::Point point = path_.at(s, side);
  // The knot interval holding s (the last one at the end; arriving at a knot, the one before).
  const auto after = std::upper_bound(knots_.begin() + 1, knots_.end() - 1, s);
  std::size_t k = static_cast<std::size_t>(after - knots_.begin()) - 1;
  if (side == Side::Before && k > 0 && s == knots_[k]) --k;
  const auto slope_of = [&](std::size_t from) {
    const double span = knots_[from + 1] - knots_[from];
    return span > 0.0 ? (offsets_[from + 1] - offsets_[from]) / span : 0.0;
  };
  const double slope = slope_of(k);
  double phi = offsets_[k] + slope * (s - knots_[k]);
  double phi_rate = slope, phi_bend = 0.0;
  // Within a knot's blend, the offset's parabola from the incoming slope to the outgoing one.
  for (const std::size_t j : {k, k + 1}) {
    const double w = knot_blends_[j];
    if (w == 0.0 || j == 0 || j + 1 >= knots_.size()) continue;
    const double u = s - knots_[j];
    const bool after = side == Side::After;
    if (after ? (u >= -w && u < w) : (u > -w && u <= w)) {
      const double incoming = slope_of(j - 1), outgoing = slope_of(j);
      phi_bend = (outgoing - incoming) / (2.0 * w);
      phi = offsets_[j] + u * incoming + 0.5 * phi_bend * (u + w) * (u + w);
      phi_rate = incoming + phi_bend * (u + w);
      break;
    }
  }
  if (holds_heading_) {
    const Vec3 heading = path_.held_heading(s, side);
    phi += heading[0];
    phi_rate += heading[1];
    phi_bend += heading[2];
  }
  return {{point.position.x(), point.position.y(), phi},
          {point.tangent.x(), point.tangent.y(), phi_rate},
          {point.bend.x(), point.bend.y(), phi_bend}};
}

KinematicsResult ToolDrivePath::evaluate(double s, DrivePoint& point, Side side) const {
  return drive_point_from_tool_motion(kinematics_, motion(s, side), point);
}

std::vector<double> ToolDrivePath::breaks() const {
  const std::vector<double> corners = path_.corners();
  std::vector<double> values;
  for (std::size_t k = 1; k + 1 < knots_.size(); ++k) {
    const double s = knots_[k], w = knot_blends_[k];
    if (w > 0.0) {
      // A rounded knot: its blend's ends (one break where two blends meet).
      if (values.empty() || values.back() < s - w) values.push_back(s - w);
      values.push_back(s + w);
      continue;
    }
    const bool new_value = values.empty() || values.back() < s;
    if (s > 0.0 && s < length() && new_value &&
        !std::binary_search(corners.begin(), corners.end(), s)) {
      values.push_back(s);
    }
  }
  const std::vector<double> blend_ends = path_.blend_ends();
  if (blend_ends.empty()) return values;
  // A rounded corner's ends, where the tip's bend jumps (PTP1's knots already hold them).
  values.insert(values.end(), blend_ends.begin(), blend_ends.end());
  std::sort(values.begin(), values.end());
  values.erase(
      std::unique(values.begin(), values.end(), [](double a, double b) { return b - a < 1e-12; }),
      values.end());
  return values;
}

}  // namespace exmo
