// The kinematic and machine queries that `exmo fk|ik|machine show --json` print and the server's
// /api/fk, /api/ik and /api/machines/{name} answer: one JSON form and one set of messages for both.
#pragma once

#include <nlohmann/json.hpp>
#include <string_view>

#include "exmo/core/kinematics.hpp"

namespace exmo::app {

//! {"joints": [..], "tip": [x, y], "bucket_angle": phi, "cylinders": [..]} (docs/formats.md
//! "Pose JSON"); a joint machine's pose has no "cylinders".
nlohmann::json pose_json(const Machine& machine, const Vec3& joints, const ToolPose& pose,
                         const Vec3& lengths);

//! Forward kinematics from cylinder lengths or joint angles. A failure throws UsageError naming
//! `input` (how the user gave the values: "--cylinders", "cylinders") and the limit broken.
nlohmann::json forward_from_cylinders(const Kinematics& kinematics, const Vec3& lengths,
                                      std::string_view input);
nlohmann::json forward_from_joints(const Kinematics& kinematics, const Vec3& joints,
                                   std::string_view input);
//! Inverse kinematics of a tool pose, the same way.
nlohmann::json inverse(const Kinematics& kinematics, const ToolPose& pose, std::string_view input);

//! Joint values as the user gives them, as exmo's angles θ: on a machine imported from URDF they
//! are the URDF's joint positions q, checked against the URDF's limits (a UsageError naming
//! `input` and the joint), elsewhere θ themselves.
Vec3 angles_of_joint_values(const Machine& machine, const Vec3& values, std::string_view input);
//! A pose (pose_json) in the user's terms: `joint_values` says what its joints are, "urdf" (the
//! URDF's joint positions q, named by `joint_names`, on a machine imported from URDF) or
//! "angles" (θ); with `urdf_frame` its tip is [x, z] in the URDF's root link (`tip_frame`, with
//! its `tip_y`).
nlohmann::json users_pose(const Machine& machine, nlohmann::json pose, bool urdf_frame = false);

//! Geometry, cylinder and joint ranges, reach and bucket-angle range, and the hydraulics.
nlohmann::json machine_json(const Kinematics& kinematics);

}  // namespace exmo::app
