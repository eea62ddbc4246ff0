// URDF import (docs/urdf.md): an excavator described in URDF, parsed by urdfdom, becomes a
// machine driven in joint angles. The boom, arm and bucket joints and the tip are projected onto
// the fixture's plane, the x-z plane of the boom joint's parent link (x forward, z up).
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "exmo/core/error.hpp"
#include "exmo/core/machine.hpp"
#include "exmo/core/setpoints.hpp"

namespace exmo {

//! Which parts of the URDF are the fixture. An empty joint name is found by walking the chain.
struct UrdfImportOptions {
  std::string boom_joint;    //!< empty: the third movable joint above the tip link
  std::string arm_joint;     //!< empty: the second
  std::string bucket_joint;  //!< empty: the first
  std::string tip_link;      //!< the link whose origin is the teeth tip; empty: the leaf link
                             //!< with the most movable joints above it
  //! rad/s² per joint, over those of `joint_limits`; URDF has no acceleration limits, so
  //! without either a program must give them.
  std::optional<Vec3> max_acceleration;
  //! MoveIt's joint_limits.yaml (docs/urdf.md): the velocity, acceleration and position limits
  //! it switches on replace the URDF's; empty: none.
  std::filesystem::path joint_limits;
};

//! A URDF that is malformed or does not describe a planar boom-arm-bucket fixture; the message
//! names the file and the joint or link at fault.
class UrdfError : public Error {
 public:
  explicit UrdfError(const std::string& message, ErrorKind kind = ErrorKind::Value,
                     ErrorContext context = {})
      : Error(kind, message, std::move(context)) {}
};

//! How deep a URDF's XML elements may nest: its reader recurses once per level, so deeper files
//! are refused before it reads them.
inline constexpr std::size_t max_urdf_depth{64};
//! The most joints a URDF may have: a whole excavator with its tracks and cab has a few dozen.
inline constexpr std::size_t max_urdf_joints{256};

//! A URDF import: the machine, and what the user should know about it.
struct UrdfImport {
  Machine machine;
  //! The chain's movable joints that are not the fixture's (a swing joint, a dummy tip joint),
  //! held at 0, from the root down.
  std::vector<std::string> held_joints;
  //! One line each: the held joints, and each joint without an acceleration limit with what to
  //! add.
  std::vector<std::string> notes;
};

//! Imports a URDF file as a machine driven in joint angles: link lengths and the tip projected
//! onto the plane, joint and velocity limits, and per joint θ = urdf_sign·q_urdf + urdf_offset.
//! The machine's ground is the URDF root link's z = 0 (base_footprint, say), with every joint
//! above the boom at zero. Throws UrdfError, also for a file that is not UTF-8 or holds a NUL
//! byte (naming the first such byte), XML nested deeper than max_urdf_depth, XML that does not
//! parse (naming its line and column), more than max_urdf_joints joints, a joint whose parent is
//! its child, and joints that close a loop.
//! Of the movable joints above the tip, the boom, arm and bucket are the named ones, else the
//! three that turn about one axis (more than three, or none, is an error asking to name them);
//! every other is held at 0.
UrdfImport import_urdf_report(const std::filesystem::path& file,
                              const UrdfImportOptions& options = {});
//! import_urdf_report's machine.
Machine import_urdf(const std::filesystem::path& file, const UrdfImportOptions& options = {});

//! True when every joint of `machine` was imported from a URDF joint: then its joint values on the
//! command line, in programs and in setpoints.csv are the URDF's joint positions q, the numbers
//! `/joint_states` shows, and exmo's angles θ stay internal.
bool in_urdf_positions(const Machine& machine);
//! q = (θ − urdf_offset)/urdf_sign per joint; θ itself for a joint without a URDF joint.
Vec3 urdf_positions(const Machine& machine, const Vec3& angles);
//! θ = urdf_sign·q + urdf_offset, the inverse of urdf_positions.
Vec3 angles_from_urdf(const Machine& machine, const Vec3& positions);
//! Empty when URDF joint positions q lie within the joints' limits, else which one does not, as
//! "boom_joint -0.05 rad is outside its limits [-1.137, -0.1] rad".
std::string urdf_position_fault(const Machine& machine, const Vec3& positions);
//! The table with its generalized coordinates (q, q_rate, q_acceleration) in URDF joint
//! positions, as setpoints.csv writes them for a machine in_urdf_positions.
SetPointTable urdf_position_table(const SetPointTable& table, const Machine& machine);
//! A joint rate or acceleration either way between θ and q: times urdf_sign, its own inverse.
Vec3 urdf_rates(const Machine& machine, const Vec3& rates);
//! The plane's point (x, y) in the URDF's root link (Machine::urdf_frame). Throws UrdfError for
//! a machine without one.
Eigen::Vector3d root_point(const Machine& machine, const Vec2& point);
//! The plane's point at the root link's (x, z); throws UrdfError for a machine without a
//! urdf_frame, or one whose plane stands edge-on to the root's x-z plane.
Vec2 plane_point(const Machine& machine, const Vec2& root_xz);

//! The machine file of a machine driven in joint angles (docs/formats.md "Joint machine"), which
//! load_machine_file reads back to the same machine. Throws std::invalid_argument for a
//! cylinder machine.
std::string joint_machine_yaml(const Machine& machine);

}  // namespace exmo
