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

//! Geometry, cylinder and joint ranges, reach and bucket-angle range, and the hydraulics.
nlohmann::json machine_json(const Kinematics& kinematics);

}  // namespace exmo::app
