// The machine: the fixture's geometry, its cylinders and its hydraulic limits (docs/formats.md
// "Machine file").
#pragma once

#include <Eigen/Core>
#include <array>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "exmo/core/error.hpp"

namespace exmo {

using Vec2 = Eigen::Vector2d;
//! A triple ordered (boom, arm, bucket): cylinder lengths, joint angles or their rates.
using Vec3 = Eigen::Vector3d;

//! The fixture's three drives, in the order of every triple.
enum class Drive { Boom = 0, Arm = 1, Bucket = 2 };
constexpr std::array<Drive, 3> drives{Drive::Boom, Drive::Arm, Drive::Bucket};
constexpr std::string_view name(Drive drive) {
  constexpr std::array<std::string_view, 3> names{"boom", "arm", "bucket"};
  return names[static_cast<int>(drive)];
}
constexpr int index(Drive drive) { return static_cast<int>(drive); }

//! What a machine's generalized coordinates are, and so what a path's or a table's are.
enum class Space { Cylinders, Joints };

//! Which of the two mirror solutions of a circle intersection the machine is built in.
enum class Assembly { Ccw, Cw };

//! A hydraulic cylinder, pin to pin.
struct Cylinder {
  double min_length{0.0};  //!< m, fully retracted, pin to pin
  double max_length{0.0};  //!< m, fully extended, pin to pin
  double bore{0.0};        //!< m, piston diameter; 0 when not given
  double rod{0.0};         //!< m, rod diameter; 0 when not given
  int count{1};            //!< cylinders acting in parallel on this drive

  //! m², the area that oil pushes on when the cylinder extends (all `count` cylinders).
  double piston_area() const;
  //! m², the annulus area that oil pushes on when the cylinder retracts.
  double annulus_area() const;
};

//! A joint of a machine whose generalized coordinates are joint angles (one imported from URDF).
struct JointLimits {
  double min{0.0};               //!< rad, exmo's joint angle θ (docs/formats.md)
  double max{0.0};               //!< rad
  double max_speed{0.0};         //!< rad/s
  double max_acceleration{0.0};  //!< rad/s²; 0 when not given (URDF has none)
  std::string urdf_joint;        //!< the URDF joint it was imported from; empty when none
  double urdf_sign{1.0};         //!< θ = urdf_sign·q_urdf + urdf_offset, ±1
  double urdf_offset{0.0};       //!< rad
};

//! Where an imported machine's plane lies in the URDF's root link, with every joint above the boom
//! at zero: the plane's point (x, y) is the root link's point origin + R(rpy)·(x, 0, y).
struct UrdfFrame {
  std::string root_link;                            //!< empty: not imported from URDF
  Eigen::Vector3d origin{Eigen::Vector3d::Zero()};  //!< m, the boom joint in the root link
  //! rad, the boom's parent link's orientation in the root link as URDF writes it: roll about
  //! x, then pitch about y, then yaw about z, fixed axes.
  Eigen::Vector3d rpy{Eigen::Vector3d::Zero()};
};

//! The speed, acceleration and pump limits that a trajectory has to respect.
struct Hydraulics {
  bool given{false};                    //!< false when the machine file has no `hydraulics`
  double pump_flow_m3s{0.0};            //!< m³/s, the pump's maximum output
  Vec3 max_speed{Vec3::Zero()};         //!< m/s per cylinder (rad/s per joint, joint machine)
  Vec3 max_acceleration{Vec3::Zero()};  //!< m/s² per cylinder (rad/s², joint machine)

  // The drives as a plant, for simulation (hydraulics.hpp); unset ones take its defaults.
  std::optional<double> max_pressure;         //!< Pa, relief setting
  std::optional<double> valve_time_constant;  //!< s
  std::optional<double> valve_dead_band;      //!< share of the full command
  std::optional<Vec3> valve_flow;             //!< m³/s per drive at full opening
  std::optional<double> sensor_resolution;    //!< m
  std::optional<double> sensor_noise;         //!< m, standard deviation
  std::optional<double> transport_delay;      //!< s
};

//! One drive's position-controller parameters, the paper's Kreg, Tireg and Tdreg, where a machine
//! file or a program sets them; an unset one keeps exmo's default (sim's default_gains).
struct ControlSetting {
  std::optional<double> gain;             //!< Kreg, > 0
  std::optional<double> integral_time;    //!< s, Tireg ≥ 0; 0 = no integral action
  std::optional<double> derivative_time;  //!< s, Tdreg ≥ 0; 0 = PI
};

//! Geometry in the frames of docs/formats.md: machine frame at the boom foot pin, and one frame
//! per body with its origin at the body's proximal pin and x towards the next pin. A joint
//! machine (coordinates Joints) has only the link lengths, the teeth angle and `joints`: no
//! cylinder pins, no four-bar, no cylinders.
struct Machine {
  std::string name;
  Space coordinates{Space::Cylinders};  //!< the generalized coordinates it is driven in
  std::string source;                   //!< where the numbers come from; empty when not given
  std::filesystem::path file;           //!< the file it was loaded from
  double ground_y{0.0};                 //!< m, ground height in the machine frame

  Vec2 boom_cylinder_base{Vec2::Zero()};    //!< machine frame
  double boom_length{0.0};                  //!< m, boom foot pin to arm pin
  Vec2 boom_cylinder_rod{Vec2::Zero()};     //!< boom frame
  Vec2 arm_cylinder_base{Vec2::Zero()};     //!< boom frame
  double arm_length{0.0};                   //!< m, arm pin to bucket pin
  Vec2 arm_cylinder_rod{Vec2::Zero()};      //!< arm frame
  Vec2 bucket_cylinder_base{Vec2::Zero()};  //!< arm frame, G
  Vec2 rocker_pivot{Vec2::Zero()};          //!< arm frame, J
  double bucket_length{0.0};                //!< m, bucket pin to teeth tip
  Vec2 link_pin{Vec2::Zero()};              //!< bucket frame, K
  double teeth_angle{0.0};    //!< rad, teeth direction relative to the bucket's x axis
  //! m, bucket frame: the outline the fences guard (`bucket.outline`); empty: the pins and teeth
  std::vector<Vec2> bucket_outline;
  double rocker_length{0.0};  //!< m, J to H
  double link_length{0.0};    //!< m, H to K

  std::array<Assembly, 4> assembly{Assembly::Ccw, Assembly::Cw, Assembly::Cw, Assembly::Cw};
  //!< boom, arm, rocker, link
  std::array<Cylinder, 3> cylinders{};  //!< boom, arm, bucket
  std::array<JointLimits, 3> joints{};  //!< boom, arm, bucket; joint machines only
  UrdfFrame urdf_frame{};               //!< joint machines imported from URDF only
  //! Cylinder machine: from the file's `hydraulics`; joint machine: from `joints`, no pump.
  Hydraulics hydraulics{};
  Vec3 masses{Vec3::Zero()};  //!< kg of boom, arm and bucket; zero when the file gives none
  std::array<ControlSetting, 3> control{};  //!< the file's `control`: boom, arm, bucket

  const Cylinder& cylinder(Drive drive) const { return cylinders[index(drive)]; }
  Vec3 min_lengths() const;
  Vec3 max_lengths() const;
  //! The range of each generalized coordinate: the cylinder strokes (m) or the joint limits (rad).
  Vec3 min_coordinates() const;
  Vec3 max_coordinates() const;
};

//! A joint machine's speed and acceleration limits, from its joints (rad/s, rad/s²; no pump).
//! Given only when every joint has an acceleration limit.
Hydraulics joint_hydraulics(const std::array<JointLimits, 3>& joints);

//! A machine file that breaks the contract. The message names the file, the line and the key.
class MachineError : public Error {
 public:
  explicit MachineError(const std::string& message, ErrorKind kind = ErrorKind::Value,
                        ErrorContext context = {})
      : Error(kind, message, std::move(context)) {}
  //! `key` is the dotted key at fault (`cylinders.bucket.min_length`), for a loader to locate.
  MachineError(std::string key, const std::string& message)
      : Error(ErrorKind::Value, message, ErrorContext::at_key(std::move(key))) {}
};

}  // namespace exmo
