// Paths: curves in configuration space through nodal points (the paper's section 2), and the
// tool's curves in the work space (eq. 4) mapped to configuration space through IK (eq. 5).
#pragma once

#include <array>
#include <limits>
#include <string_view>
#include <vector>

#include "exmo/core/kinematics.hpp"

namespace exmo {

//! How a configuration-space path runs between its nodal points.
enum class Interpolation {
  Linear,  //!< straight segments; dq/ds jumps at interior nodes, so motion stops there
  Blend,   //!< straight segments glued by parabolic blends at interior nodes (C¹)
  Cubic    //!< the paper's third-degree polynomials, eq. (1)–(3) (C¹)
};

//! "linear", "blend" or "cubic", as in program files.
std::string_view name(Interpolation interpolation);

//! The coefficients a0…a3 of eq. (1), Q(l) = a0 + a1·l + a2·l² + a3·l³ on l ∈ [0, l_k].
struct CubicCoefficients {
  double a0{0.0}, a1{0.0}, a2{0.0}, a3{0.0};
};

//! Eq. (3): the cubic with Q(0) = q_start, Q(l_k) = q_end, Q'(0) = dq_start, Q'(l_k) = dq_end.
CubicCoefficients cubic_coefficients(double q_start, double q_end, double dq_start, double dq_end,
                                     double segment_length);

//! Which one-sided derivatives a path gives at a point where they jump (a node of a cubic, the
//! ends of a blend, a corner): those of the segment leaving it, or of the one arriving at it.
enum class Side { After, Before };

//! A point of a path: the coordinates and their first and second derivatives along s.
struct PathPoint {
  Vec3 q{Vec3::Zero()};
  Vec3 dq{Vec3::Zero()};   //!< dq/ds
  Vec3 ddq{Vec3::Zero()};  //!< d²q/ds²
};

//! A path q(s) through nodal points q₀…qₙ. Node k sits at its knot s_k: s_k = k for the paths
//! of PTP2, so each segment's parameter is the paper's normalized l ∈ [0, 1]; a cubic or a blend
//! may have its knots elsewhere (cubic_on_grid, blend_on_knots), as teach-in's reproduction has
//! them at the recorded times.
//! Every drive reaches a node at the same s, and so at the same time.
class ConfigurationPath {
 public:
  //! Default half-width of a parabolic blend, in units of s (segments are 1 long).
  constexpr static double default_blend{0.2};

  //! Throws std::invalid_argument for fewer than two nodes or a blend outside (0, 0.5].
  static ConfigurationPath linear(std::vector<Vec3> nodes);
  //! Each interior node's blend is `half_width` wide, or narrower where that is needed for the
  //! blend to pass within `node_tolerance` of the node (corner_half_width()).
  static ConfigurationPath blend(std::vector<Vec3> nodes, double half_width = default_blend,
                                 double node_tolerance = std::numeric_limits<double>::infinity());
  //! A linear path whose corners are rounded within `node_tolerance` (in the nodes' own units):
  //! blends as wide as corner_half_width() allows, so that the motion need not stop at a node.
  //! `node_tolerance` 0 is the linear path, which stops at every interior node.
  static ConfigurationPath rounded(std::vector<Vec3> nodes, double node_tolerance);
  //! `derivatives` are dq/dl at the nodes; empty chooses them: zero at the ends (rest), and at
  //! an interior node the mean of the adjacent chords, limited (Fritsch–Carlson) so that no
  //! coordinate overshoots its nodes' range; zero where the coordinate turns back.
  static ConfigurationPath cubic(std::vector<Vec3> nodes, std::vector<Vec3> derivatives = {});
  //! Eq. (1)–(3) with node k at s_k = grid_indices[k]·grid_step (ascending indices), so that
  //! segment k's l runs over (grid_indices[k+1] − grid_indices[k])·grid_step; `derivatives` are
  //! dq/ds at the nodes, one per node. Teach-in's kept samples: s is the recording's time.
  static ConfigurationPath cubic_on_grid(std::vector<Vec3> nodes, std::vector<Vec3> derivatives,
                                         const std::vector<int>& grid_indices, double grid_step);
  //! Straight segments between node k at s = knots[k] (ascending), each interior corner rounded
  //! by a parabolic blend over [knot − b, knot + b], b = half_widths[k] (0: a sharp corner; 0 at
  //! the ends; two blends never overlap). A node may repeat, where the fixture rests. Teach-in's
  //! linear reproduction: s is the recording's time.
  static ConfigurationPath blend_on_knots(std::vector<Vec3> nodes, std::vector<double> knots,
                                          std::vector<double> half_widths);

  Interpolation interpolation() const { return interpolation_; }
  const std::vector<Vec3>& nodes() const { return nodes_; }
  int segments() const { return static_cast<int>(nodes_.size()) - 1; }
  //! s at node k: k, or its grid knot.
  double knot(int k) const { return knots_.empty() ? k : knots_[k]; }
  //! s at the end of the path (the number of segments, or the last knot).
  double length() const { return knot(segments()); }

  //! q and its exact derivatives at s ∈ [0, length()] (clamped); a cubic on a grid ends on its
  //! last node exactly. Where the derivatives jump (breaks(), or a linear path's nodes) `side`
  //! chooses the outgoing or the incoming segment's. No allocation.
  PathPoint at(double s, Side side = Side::After) const;
  //! Interior s where d²q/ds² (or, at a linear path's nodes, dq/ds) jumps: the interior knots of a
  //! cubic and of a linear path, the ends s = k ± half-width of each blend. Ascending.
  std::vector<double> breaks() const;
  //! The segment containing s (the last one for s = length()).
  int segment_at(double s) const;
  //! Whether the motion must stop at interior nodes (dq/ds is discontinuous there).
  bool stops_at_nodes() const { return interpolation_ == Interpolation::Linear; }
  //! The node derivatives a cubic path uses (empty for other interpolations).
  const std::vector<Vec3>& node_derivatives() const { return derivatives_; }
  //! A blend path's half-width at node k (0 at the ends and on other paths).
  double half_width(int k) const { return half_widths_.empty() ? 0.0 : half_widths_[k]; }

 private:
  ConfigurationPath(Interpolation interpolation, std::vector<Vec3> nodes,
                    bool nodes_may_repeat = false);
  Interpolation interpolation_;
  std::vector<Vec3> nodes_;
  std::vector<Vec3> derivatives_;                         //!< cubic only
  std::vector<std::array<CubicCoefficients, 3>> cubics_;  //!< cubic only, per segment and drive
  std::vector<double> knots_;        //!< s at each node; empty when node k is at s = k
  std::vector<double> half_widths_;  //!< blend only: per node, 0 at the ends
};

//! The widest half-width b ≤ max_half_width of the parabolic blend that turns from chord
//! `incoming` to chord `outgoing` (per unit s) at a node and passes within `node_tolerance` of
//! it. The blend's nearest point to the node is node + (outgoing − incoming)·b/4, so
//! b = 4·tolerance / |outgoing − incoming|. No allocation: the online stepper calls it.
double corner_half_width(const Vec3& incoming, const Vec3& outgoing, double node_tolerance,
                         double max_half_width = 0.5);

//! A point of a parabolic blend: position, its rate and its (constant) second derivative.
template <typename Vector>
struct BlendPoint {
  Vector position;
  Vector rate;
  Vector bend;
};

//! The parabolic blend that rounds the corner at `node` between the chords `incoming` and
//! `outgoing` (per unit of the parameter), at u ∈ [−b, b] from the node: it leaves the
//! incoming chord at u = −b and joins the outgoing one at u = b. PTP2's blend, the online
//! stepper's and the tool path's rounded corners all run on it. No allocation.
template <typename Vector>
BlendPoint<Vector> parabolic_blend(const Vector& node, const Vector& incoming,
                                   const Vector& outgoing, double half_width, double u) {
  const Vector bend = (outgoing - incoming) / (2.0 * half_width);
  const double from_start = u + half_width;
  return {node + u * incoming + 0.5 * bend * from_start * from_start, incoming + bend * from_start,
          bend};
}

//! The tool tip's path in the work space, parametrized by its length l from the start (eq. 4).
class ToolPath {
 public:
  //! A point of the tool path.
  struct Point {
    Vec2 position{Vec2::Zero()};
    //! d position / dl: unit, except within a rounded corner, where l stays the polyline's
    //! length and |tangent| dips to the cosine of half the turn.
    Vec2 tangent{1.0, 0.0};
    Vec2 bend{Vec2::Zero()};  //!< d² position / dl²
    double curvature{0.0};    //!< 1/m, d(heading)/dl, counter-clockwise positive
  };

  //! Throws std::invalid_argument for a zero-length segment or a zero radius.
  static ToolPath line(const Vec2& from, const Vec2& to);
  static ToolPath polyline(std::vector<Vec2> points);
  //! A polyline whose corners are rounded by parabolic blends that pass within `node_tolerance`
  //! (m) of each vertex: the blend at vertex k spans lengths [l_k − w, l_k + w], w = 4·tolerance
  //! / |u₂ − u₁| for the unit directions u₁, u₂ around it, at most half of either segment. l
  //! stays the polyline's length, so vertex k keeps its length l_k. 0 is the polyline itself.
  static ToolPath rounded_polyline(std::vector<Vec2> points, double node_tolerance);
  //! Counter-clockwise when to_angle > from_angle; angles of the radius from the x axis.
  static ToolPath arc(const Vec2& center, double radius, double from_angle, double to_angle);

  double length() const { return cumulative_.back(); }
  //! The point at length l ∈ [0, length()] (clamped); at a vertex, the tangent of `side`'s
  //! segment. No allocation.
  Point at(double l, Side side = Side::After) const;
  //! Lengths at which the heading jumps (the interior vertices of a polyline, unless rounded).
  std::vector<double> corners() const;
  //! The lengths where a rounded corner's blend starts or ends, l_k ± w, where the bend jumps.
  std::vector<double> blend_ends() const;
  //! The direction of motion the bucket can hold an angle to, and its first two derivatives
  //! along l: the tangent's angle, except within a rounded corner, where it turns from the
  //! incoming direction to the outgoing one by a smoothstep over the blend, so that its rate
  //! stays continuous (the parabola's own heading rate jumps at the blend's ends).
  Vec3 held_heading(double l, Side side = Side::After) const;
  //! The half-length w of the blend that rounds vertex k (0 at the ends and at sharp corners).
  double corner_half_length(std::size_t k) const {
    return k < half_lengths_.size() ? half_lengths_[k] : 0.0;
  }
  //! The same path with held_heading() turning at each interior vertex k over
  //! [l_k − w_k, l_k + w_k], w_k = max(half_lengths[k], the corner's own half-length), at most
  //! half of either segment: so that the bucket turns through a sharp corner too, where the tip
  //! comes to rest (PTP1), rather than its angle jumping there.
  ToolPath with_heading_turns(const std::vector<double>& half_lengths) const;
  //! The half-length over which held_heading() turns at vertex k.
  double heading_turn_half_length(std::size_t k) const {
    return k < turn_half_lengths_.size() ? turn_half_lengths_[k] : corner_half_length(k);
  }

 private:
  ToolPath() = default;
  std::vector<Vec2> vertices_;             //!< line and polyline
  std::vector<double> cumulative_;         //!< length at each vertex (arc: {0, length})
  std::vector<double> half_lengths_;       //!< rounded polyline: per vertex, 0 at the ends
  std::vector<double> turn_half_lengths_;  //!< with_heading_turns: per vertex, 0 at the ends
  bool is_arc_{false};
  Vec2 center_{Vec2::Zero()};
  double radius_{0.0}, from_angle_{0.0}, direction_{1.0};  //!< arc
};

//! The tool's motion at one instant of a work-space path: pose and its derivatives along l.
struct ToolMotion {
  ToolPose pose{};
  Vec3 rate{Vec3::Zero()};          //!< d(x, y, φ)/dl
  Vec3 acceleration{Vec3::Zero()};  //!< d²(x, y, φ)/dl²
};

//! Eq. (5): a work-space point mapped to cylinder lengths and joint angles with exact first and
//! second derivatives, through the IK and the Jacobians of the kinematics. Fails where IK fails.
KinematicsResult cylinders_from_tool_motion(const Kinematics& kinematics, const ToolMotion& motion,
                                            PathPoint& cylinders, PathPoint& joints);

//! A point of a path seen both ways: in cylinder lengths and in joint angles.
struct DrivePoint {
  PathPoint cylinders;
  PathPoint joints;
  ToolPose tool{};               //!< the tool's pose there
  Vec3 tool_rate{Vec3::Zero()};  //!< d(x, y, φ)/ds
};

//! A configuration-space point (cylinder lengths or joint angles, with its derivatives along
//! s) completed into a DrivePoint: the other coordinates, the tool pose and its rate, from one
//! state solve. What every configuration-space DrivePath's evaluate() returns. Joint to
//! cylinder derivatives: L' = (dL/dθ)·θ', L'' = (dL/dθ)·θ'' + (d²L/dθ²)·θ'², and the inverse.
//! Fails outside the strokes.
KinematicsResult drive_point_from_configuration(const Kinematics& kinematics, Space space,
                                                const PathPoint& q, DrivePoint& point);

//! The same, filling a DrivePoint (tool pose and rate included) from one state solve.
KinematicsResult drive_point_from_tool_motion(const Kinematics& kinematics,
                                              const ToolMotion& motion, DrivePoint& point);

//! Any path as the time parametrization and the sampler see it: cylinder lengths and joint
//! angles with their derivatives along s ∈ [0, length()].
class DrivePath {
 public:
  virtual ~DrivePath() = default;
  virtual double length() const = 0;
  //! The point at s, with the derivatives of `side` where they jump. No allocation.
  virtual KinematicsResult evaluate(double s, DrivePoint& point, Side side) const = 0;
  KinematicsResult evaluate(double s, DrivePoint& point) const {
    return evaluate(s, point, Side::After);
  }
  //! Interior values of s where the motion must come to rest (corners), ascending.
  virtual std::vector<double> stops() const = 0;
  //! Interior values of s where the derivatives along s jump but the motion goes on (a cubic's
  //! nodes, a blend's ends, a bucket-angle knot), ascending; stops are not repeated here.
  virtual std::vector<double> breaks() const = 0;
  //! What the program's generalized coordinates are.
  virtual Space space() const = 0;
  //! Whether every section between stops is a straight line in cylinder lengths (L'' = 0,
  //! L' constant), so that its time law has a closed form.
  virtual bool straight_in_cylinders() const { return false; }
};

//! A configuration-space path in cylinder lengths or joint angles, on a machine.
class ConfigurationDrivePath final : public DrivePath {
 public:
  ConfigurationDrivePath(const Kinematics& kinematics, ConfigurationPath path, Space space);
  double length() const override { return path_.length(); }
  using DrivePath::evaluate;
  KinematicsResult evaluate(double s, DrivePoint& point, Side side) const override;
  std::vector<double> stops() const override;
  std::vector<double> breaks() const override;
  Space space() const override { return space_; }
  //! A linear path in cylinder lengths.
  bool straight_in_cylinders() const override {
    return space_ == Space::Cylinders && path_.interpolation() == Interpolation::Linear;
  }
  const ConfigurationPath& path() const { return path_; }

 private:
  const Kinematics& kinematics_;
  ConfigurationPath path_;
  Space space_;
};

//! The tool's pose along a work-space path, as a DrivePath in cylinder space: the tip on a
//! ToolPath (s is the path's length l) and the bucket angle
//! φ(l) = (holds_heading ? ToolPath::held_heading(l) : 0) + offset(l), offset piecewise linear in l
//! between knots, each knot's corner rounded by its blend. PTP1 and CPC hold the teeth at a
//! cutting angle δ to the direction of motion, φ = heading + δ − teeth_angle (holds_heading);
//! CPC's return out of the cut interpolates φ itself (holds_heading false).
class ToolDrivePath final : public DrivePath {
 public:
  //! `knots` are ascending lengths from 0 to path.length(), `offsets` the offset at each.
  //! `knot_blends`, empty or one per knot, round the offset's corner at a knot by a parabola
  //! over [knot − w, knot + w], as a rounded polyline rounds its vertex (0: a sharp corner).
  ToolDrivePath(const Kinematics& kinematics, ToolPath path, std::vector<double> knots,
                std::vector<double> offsets, bool holds_heading,
                std::vector<double> knot_blends = {});
  double length() const override { return path_.length(); }
  using DrivePath::evaluate;
  KinematicsResult evaluate(double s, DrivePoint& point, Side side) const override;
  //! The polyline's corners, where the direction of motion jumps.
  std::vector<double> stops() const override { return path_.corners(); }
  //! The bucket-angle knots inside the path that are no corner, the ends of their blends and
  //! those of the path's rounded corners. Ascending.
  std::vector<double> breaks() const override;
  Space space() const override { return Space::Cylinders; }
  //! The tool's pose, its rate and its acceleration along l at l = s (at a knot, of `side`).
  ToolMotion motion(double s, Side side = Side::After) const;
  const ToolPath& path() const { return path_; }

 private:
  const Kinematics& kinematics_;
  ToolPath path_;
  std::vector<double> knots_, offsets_, knot_blends_;
  bool holds_heading_;
};

}  // namespace exmo
