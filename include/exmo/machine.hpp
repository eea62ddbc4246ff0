// The machine: the fixture's geometry, its cylinders and its hydraulic limits (DESIGN.md "Machine
// file").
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

//! The speed, acceleration and pump limits that a trajectory has to respect.
struct Hydraulics {
  bool given{false};                    //!< false when the machine file has no `hydraulics`
  double pump_flow_m3s{0.0};            //!< m³/s, the pump's maximum output
  Vec3 max_speed{Vec3::Zero()};         //!< m/s per cylinder
  Vec3 max_acceleration{Vec3::Zero()};  //!< m/s² per cylinder

  // The drives as a plant, for simulation (hydraulics.hpp); unset ones take its defaults.
  std::optional<double> max_pressure;         //!< Pa, relief setting
  std::optional<double> valve_time_constant;  //!< s
  std::optional<double> valve_dead_band;      //!< share of the full command
  std::optional<Vec3> valve_flow;             //!< m³/s per drive at full opening
  std::optional<double> sensor_resolution;    //!< m
  std::optional<double> sensor_noise;         //!< m, standard deviation
  std::optional<double> transport_delay;      //!< s
};

//! Geometry in the frames of DESIGN.md: machine frame at the boom foot pin, and one frame per
//! body with its origin at the body's proximal pin and x towards the next pin.
struct Machine {
  std::string name;
  std::string source;          //!< where the numbers come from; empty when not given
  std::filesystem::path file;  //!< the file it was loaded from
  double ground_y{0.0};        //!< m, ground height in the machine frame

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
  double rocker_length{0.0};  //!< m, J to H
  double link_length{0.0};    //!< m, H to K

  std::array<Assembly, 4> assembly{Assembly::Ccw, Assembly::Cw, Assembly::Cw, Assembly::Cw};
  //!< boom, arm, rocker, link
  std::array<Cylinder, 3> cylinders{};  //!< boom, arm, bucket
  Hydraulics hydraulics{};
  Vec3 masses{Vec3::Zero()};  //!< kg of boom, arm and bucket; zero when the file gives none

  const Cylinder& cylinder(Drive drive) const { return cylinders[index(drive)]; }
  Vec3 min_lengths() const;
  Vec3 max_lengths() const;
};

//! A machine file that breaks the contract. The message names the file, the line and the key.
class MachineError : public std::runtime_error {
 public:
  explicit MachineError(const std::string& message) : std::runtime_error(message) {}
  //! `key` is the dotted key at fault (`cylinders.bucket.min_length`), for a loader to locate.
  MachineError(std::string key, const std::string& message)
      : std::runtime_error(message), key_(std::move(key)) {}
  const std::string& key() const { return key_; }

 private:
  std::string key_;
};

//! Loads a machine YAML file and checks it strictly, including that the linkage assembles over
//! every cylinder's whole stroke. Throws MachineError.
Machine load_machine_file(const std::filesystem::path& file);

//! Whether a machine argument names a file (it has a directory or ends in .yaml or .yml)
//! rather than a preset.
bool names_a_file(std::string_view name_or_path);

//! Loads a preset by name (`exact`) or, when the argument names a file, that file.
Machine load_machine(std::string_view name_or_path);

//! The names of the bundled presets, sorted.
std::vector<std::string> preset_names();

//! Where presets are looked for: $EXMO_MACHINES_DIR, then the source tree, then the install tree.
std::vector<std::filesystem::path> preset_directories();

}  // namespace exmo
