// Linkage kinematics in closed form: cylinder lengths <-> joint angles (with the bucket's
// four-bar) <-> tool pose, their Jacobians, and workspace queries. Nothing here allocates
// except the workspace queries at the end, so the solves can run inside a 10 ms control loop.
// On a machine driven in joint angles (Machine::coordinates Joints) the "cylinder lengths" are
// the joint angles themselves: the maps between them are the identity, dL/dθ = 1, d²L/dθ² = 0,
// and the limits checked are the joint limits.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "exmo/core/machine.hpp"

namespace exmo {

using Mat3 = Eigen::Matrix3d;

//! The tip of the bucket teeth and the bucket angle φ = θ_boom + θ_arm + θ_bucket.
struct ToolPose {
  double x{0.0};    //!< m, machine frame
  double y{0.0};    //!< m, machine frame
  double phi{0.0};  //!< rad, direction of the line from the bucket pin to the tip
};

//! Why a solve failed. Ok means it did not.
enum class KinematicsStatus {
  Ok,
  OutOfReach,          //!< the bucket pin is farther or nearer than boom and arm can place it
  CylinderOutOfRange,  //!< a cylinder would leave [min_length, max_length]
  JointOutOfRange,     //!< a joint angle lies on the mirror side of the linkage's assembly
  LinkageOpen,         //!< the bucket four-bar cannot close at this position
  JointLimit           //!< a joint machine's joint angle would leave its [min, max]
};

//! A typed result: on failure it names the drive, the value and the range it broke.
struct KinematicsResult {
  KinematicsStatus status{KinematicsStatus::Ok};
  Drive drive{Drive::Boom};  //!< the drive whose limit broke
  double value{0.0};         //!< m or rad, the offending value
  double low{0.0};           //!< the allowed range of `value`
  double high{0.0};
  bool ok() const { return status == KinematicsStatus::Ok; }
};

//! One line for a user: what broke, by name and value, and the limit.
std::string describe(const KinematicsResult& result);

//! Every pin of the fixture in the machine frame, for drawing.
struct FixturePoints {
  Vec2 boom_foot{Vec2::Zero()};
  Vec2 arm_pin{Vec2::Zero()};
  Vec2 bucket_pin{Vec2::Zero()};
  Vec2 tip{Vec2::Zero()};
  Vec2 boom_cylinder_base{Vec2::Zero()}, boom_cylinder_rod{Vec2::Zero()};
  Vec2 arm_cylinder_base{Vec2::Zero()}, arm_cylinder_rod{Vec2::Zero()};
  Vec2 bucket_cylinder_base{Vec2::Zero()};
  Vec2 rocker_pivot{Vec2::Zero()};
  Vec2 rod_eye{Vec2::Zero()};   //!< H: bucket cylinder rod, rocker and link meet here
  Vec2 link_pin{Vec2::Zero()};  //!< K, on the bucket
};

//! An interval of bucket angles [low, high], rad; `high` may exceed π when it wraps.
struct AngleInterval {
  double low{0.0};
  double high{0.0};
};

//! What the machine can reach, sampled over its cylinder strokes.
struct WorkspaceSummary {
  double max_reach{0.0};  //!< m, largest distance from the boom foot to the tip
  double max_x{0.0};      //!< m
  double min_y{0.0};      //!< m, deepest tip position
  double max_y{0.0};      //!< m, highest tip position
  double min_phi{0.0};    //!< rad, bucket angle range over the strokes
  double max_phi{0.0};
};

//! One configuration with everything a sampler needs, from a single solve.
struct LinkageState {
  Vec3 joints{Vec3::Zero()};   //!< rad
  Vec3 lengths{Vec3::Zero()};  //!< m
  ToolPose tool{};
  Vec3 length_rates{Vec3::Zero()};       //!< dL_i/dθ_i, the diagonal of cylinder_jacobian
  Vec3 length_curvatures{Vec3::Zero()};  //!< d²L_i/dθ_i², cylinder_second_derivatives
  Mat3 tool_jacobian{Mat3::Zero()};      //!< d(x, y, φ)/dθ
};

class Kinematics {
 public:
  explicit Kinematics(Machine machine);

  const Machine& machine() const { return machine_; }

  //! Joint angles θ from cylinder lengths L (the four-bar for the bucket).
  KinematicsResult joints_from_cylinders(const Vec3& lengths, Vec3& joints) const;
  //! Cylinder lengths L from joint angles θ; fails outside the strokes.
  KinematicsResult cylinders_from_joints(const Vec3& joints, Vec3& lengths) const;
  //! The tool pose of joint angles θ. Always defined.
  ToolPose tool_from_joints(const Vec3& joints) const;
  //! Forward kinematics all the way from cylinder lengths: joints and tool pose in one solve.
  KinematicsResult tool_from_cylinders(const Vec3& lengths, Vec3& joints, ToolPose& pose) const;
  //! Inverse kinematics: a tool pose to joint angles that the cylinders can reach.
  KinematicsResult joints_from_tool(const ToolPose& pose, Vec3& joints) const;
  //! Inverse kinematics all the way to cylinder lengths.
  KinematicsResult cylinders_from_tool(const ToolPose& pose, Vec3& lengths) const;

  //! dL/dθ. Diagonal: each cylinder moves one joint.
  Mat3 cylinder_jacobian(const Vec3& joints) const;
  //! d²L_i/dθ_i², the curvature of each cylinder length in its joint angle.
  Vec3 cylinder_second_derivatives(const Vec3& joints) const;
  //! dθ/dL, the inverse of cylinder_jacobian.
  Mat3 joint_jacobian(const Vec3& joints) const;
  //! d(x, y, φ)/dθ.
  Mat3 tool_jacobian(const Vec3& joints) const;
  //! The velocity-product part of the tool's acceleration, Σᵢⱼ ∂²(x, y, φ)/∂θᵢ∂θⱼ·θ̇ᵢθ̇ⱼ, so
  //! that (ẍ, ÿ, φ̈) = tool_jacobian·θ̈ + this. It is the links' centripetal terms.
  Vec3 tool_acceleration_bias(const Vec3& joints, const Vec3& joint_rates) const;

  //! The whole state from cylinder lengths, or from joint angles, in one solve: the same values
  //! as the separate calls, with the directions of the bodies computed once. No allocation.
  KinematicsResult state_from_cylinders(const Vec3& lengths, LinkageState& state) const;
  KinematicsResult state_from_joints(const Vec3& joints, LinkageState& state) const;

  //! Joint angle ranges implied by the cylinder strokes (each joint is monotonic in its length).
  const Vec3& min_joints() const { return min_joints_; }
  const Vec3& max_joints() const { return max_joints_; }

  //! The pins of the fixture at joint angles θ that the cylinders can reach.
  KinematicsResult fixture_points(const Vec3& joints, FixturePoints& points) const;

  //! The bucket angles φ at which the tip can be at (x, y), found by sampling φ at 0.5° and
  //! refining each boundary to 1e-10 rad (from inside). Empty when the point is out of reach.
  std::vector<AngleInterval> bucket_angle_intervals(double x, double y) const;

  //! Reach, depth, height and bucket-angle range, sampled on a grid over the strokes.
  WorkspaceSummary summarize_workspace(int samples_per_cylinder = 41) const;

 private:
  // Internally a rotation by θ is carried as its unit direction (cos θ, sin θ): composing
  // rotations is then a product of directions, and the solves need almost no trigonometry.

  //! One of the two law-of-cosines joints (boom at its foot, arm at the arm pin).
  struct TriangleJoint {
    double base_norm{0.0}, rod_norm{0.0};
    Vec2 base_direction{1.0, 0.0}, rod_direction{1.0, 0.0};
    double sign{1.0};  //!< +1 ccw, −1 cw assembly
  };
  //! The joint's direction (cos θ, sin θ) at a cylinder length inside the stroke.
  static Vec2 direction_from_length(const TriangleJoint& joint, double length);
  //! The cylinder length at a joint direction; false when the rod pin is on the mirror side.
  static bool length_from_direction(const TriangleJoint& joint, const Vec2& direction,
                                    double& length);

  //! The bucket four-bar, forward: rod eye H and link pin K (arm frame) from the cylinder length.
  bool bucket_forward(double length, Vec2& rod_eye, Vec2& link_pin) const;
  //! The bucket four-bar, inverse: H and K (arm frame) from the bucket joint direction.
  bool bucket_inverse(const Vec2& bucket_direction, Vec2& rod_eye, Vec2& link_pin) const;
  //! Cylinder lengths from the three joint directions, with the failure named by `joints`.
  KinematicsResult lengths_from_directions(const Vec3& joints, const Vec2& boom_direction,
                                           const Vec2& arm_direction, const Vec2& bucket_direction,
                                           Vec3& lengths, Vec2& rod_eye, Vec2& link_pin) const;
  //! A generalized coordinate against its range: cylinder stroke or joint limits.
  KinematicsResult check_coordinate(Drive drive, double value) const;
  bool joint_machine() const { return machine_.coordinates == Space::Joints; }
  //! The forward solve from cylinder lengths: each body's turn and the four-bar's pins.
  struct ForwardSolution {
    Vec3 joints{Vec3::Zero()};
    Vec2 boom{1.0, 0.0}, arm{1.0, 0.0}, bucket{1.0, 0.0};  //!< (cos θ, sin θ) of each joint
    Vec2 rod_eye{Vec2::Zero()}, link_pin{Vec2::Zero()};    //!< H and K, arm frame
  };
  KinematicsResult solve_forward(const Vec3& lengths, ForwardSolution& solution) const;
  //! dL/dθ and d²L/dθ² of the bucket cylinder, by the four-bar's velocity and acceleration loops.
  void bucket_rates(const Vec2& rod_eye, const Vec2& link_pin, double& first, double& second) const;
  //! The rates, curvatures, tool pose and Jacobian of a state whose joints and lengths are set.
  void complete_state(const Vec2& boom_direction, const Vec2& arm_direction,
                      const Vec2& bucket_direction, const Vec2& rod_eye, const Vec2& link_pin,
                      LinkageState& state) const;
  //! IK for one elbow (+1 or −1), giving the lengths and, unless `joints` is null, the joint
  //! angles; `heading` is (cos φ, sin φ).
  KinematicsResult solve_elbow(const ToolPose& pose, const Vec2& heading, const Vec2& bucket_pin,
                               double elbow_sign, Vec3* joints, Vec3& lengths) const;
  KinematicsResult solve_tool(const ToolPose& pose, Vec3* joints, Vec3& lengths) const;

  Machine machine_;
  TriangleJoint boom_joint_, arm_joint_;
  Vec2 bucket_pin_in_arm_{Vec2::Zero()};
  double link_pin_norm_{0.0};
  Vec2 link_pin_direction_{1.0, 0.0};  //!< of K in the bucket frame
  //! The rocker pivot J to the bucket cylinder's base G (arm frame): fixed, so found once.
  double rocker_to_base_distance_{0.0};
  Vec2 rocker_to_base_direction_{1.0, 0.0};
  double rocker_side_{-1.0}, link_side_{-1.0};  //!< +1 ccw (left), −1 cw (right)
  Vec3 min_joints_{Vec3::Zero()}, max_joints_{Vec3::Zero()};
  Vec3 mid_joints_{Vec3::Zero()};  //!< solved angles are wrapped to within π of these
};

}  // namespace exmo
