// The hydraulic drives of the fixture (the paper's stand, Fig. 6): one proportional valve per
// cylinder fed by one variable-output pump, the cylinders with hard stops at their stroke ends,
// and the position sensors the controllers read. A plant model for simulation, stepped at a
// fixed integration step independent of the controller's sampling period.
#pragma once

#include <array>
#include <optional>
#include <random>
#include <string_view>

#include "exmo/core/machine.hpp"

namespace exmo {

//! The plant's parameters (docs/simulation.md gives the defaults and why). Read from the machine
//! file's `hydraulics` section; every one has a default except what the planning limits give.
struct PlantParameters {
  double pump_flow{0.0};             //!< m³/s, the pump's maximum output
  double max_pressure{20e6};         //!< Pa, the relief setting; a load costs flow as it nears it
  double valve_time_constant{0.03};  //!< s, first-order spool dynamics
  double valve_dead_band{0.05};      //!< share of the full command that opens nothing
  Vec3 valve_flow{Vec3::Zero()};     //!< m³/s per drive at full opening
  Vec3 extend_area{Vec3::Zero()};    //!< m², piston side
  Vec3 retract_area{Vec3::Zero()};   //!< m², annulus side
  Vec3 min_length{Vec3::Zero()};     //!< m, the hard stops
  Vec3 max_length{Vec3::Zero()};
  double sensor_resolution{0.02e-3};  //!< m, quantization of the position sensors
  double sensor_noise{0.01e-3};       //!< m, standard deviation of their white noise
  double transport_delay{0.0};        //!< s, from controller output to spool command
  double integration_step{1e-3};      //!< s
  Vec3 masses{Vec3::Zero()};          //!< kg of boom, arm and bucket, for the gravity load
};

//! The valve oversizing the default `valve_flow` assumes: at full opening a cylinder extends this
//! many times faster than its planning `max_speed`, so the controller keeps authority in reserve.
constexpr double default_valve_reserve{1.25};

//! The plant of `machine`. Throws MachineError naming the key when the machine lacks what a
//! simulation needs (bores and rods, hydraulics) or a parameter is out of range.
PlantParameters plant_parameters(const Machine& machine);

//! A load-independent flow-sharing system (LUDV): when the valves together ask for more than the
//! pump gives, every valve's flow is cut by the same ratio, so the motion slows but keeps its
//! direction in configuration space. Returns that ratio, 1 when the pump suffices.
double flow_sharing_ratio(const Vec3& demanded_flows, double available_flow);

//! What the fixture carries, as the force each cylinder must push with (N, + extends). The
//! simulation sets it from the fixture's pose; it costs flow through the pressure it takes.
using CylinderForces = Vec3;

//! The share of drive i's valve flow that a load of `force` (N, + extends) lets through when the
//! cylinder moves `extending` or not: against the load √(1 − p_load/p_max), the orifice law at
//! the relief pressure (0 past it); with it 1, as the counterbalance valve holds an overrunning
//! load and it does not speed the cylinder.
double load_flow_share(const PlantParameters& plant, int i, double force, bool extending);

//! The proportional valves: each command through the transport delay into its spool's
//! first-order lag, and the flow the spool opens past its dead band. The plant steps one set for
//! its valves; the supervision steps a set of its own as the model of what the commands should
//! give (FixtureController). step() is O(1) and allocates nothing.
class Valves {
 public:
  //! Transport delays up to this many integration steps can be held.
  constexpr static int max_delay_steps{512};

  //! Throws std::invalid_argument for a delay longer than max_delay_steps integration steps.
  explicit Valves(const PlantParameters& parameters);

  //! One integration step with `commands` in [-1, 1]; a stuck spool stays where it is.
  void step(const Vec3& commands);
  const Vec3& spools() const { return spools_; }
  //! m³/s each valve lets through at full pressure and pump, + extends: opening·Q_valve.
  Vec3 flows() const;
  //! m/s each cylinder moves at flows(), over the piston area extending, the annulus retracting.
  Vec3 velocities() const;
  void stick(Drive drive) { stuck_[index(drive)] = true; }

 private:
  PlantParameters parameters_;
  double spool_blend_{0.0};  //!< share of the command reached per step, 1 − exp(−dt/τ)
  int delay_steps_{0};
  std::array<Vec3, max_delay_steps> delayed_{};  //!< ring buffer of commands in flight
  int delay_head_{0};
  Vec3 spools_{Vec3::Zero()};
  std::array<bool, 3> stuck_{false, false, false};
};

//! The valves, the pump and the cylinders. step() is O(1) and allocates nothing.
class HydraulicPlant {
 public:
  constexpr static int max_delay_steps{Valves::max_delay_steps};

  //! Throws std::invalid_argument for a delay longer than max_delay_steps integration steps.
  HydraulicPlant(const PlantParameters& parameters, const Vec3& lengths);

  //! Advances one integration step with `commands` (valve commands in [-1, 1], + extends).
  void step(const Vec3& commands);

  const Vec3& lengths() const { return lengths_; }
  const Vec3& velocities() const { return velocities_; }
  const Vec3& spools() const { return valves_.spools(); }
  const Valves& valves() const { return valves_; }
  //! m³/s the valves drew in the last step (after sharing).
  double pump_flow() const { return pump_flow_; }
  //! The sharing ratio of the last step; below 1 when the pump limited the motion.
  double sharing_ratio() const { return sharing_ratio_; }
  const PlantParameters& parameters() const { return parameters_; }

  //! Faults and safety actions.
  void set_pump_fraction(double fraction) { pump_fraction_ = fraction; }
  //! m³/s the pump can give now: its flow, less what a pump_drop took; 0 when unloaded.
  double available_flow() const {
    return pump_unloaded_ ? 0.0 : parameters_.pump_flow * pump_fraction_;
  }
  //! A pump unloaded (the pilot cut-off of a stop) gives no flow: nothing moves.
  void unload_pump() { pump_unloaded_ = true; }
  bool pump_unloaded() const { return pump_unloaded_; }
  //! The spool of `drive` stays where it is, whatever it is commanded.
  void stick_valve(Drive drive) { valves_.stick(drive); }
  void set_loads(const CylinderForces& forces) { loads_ = forces; }
  const CylinderForces& loads() const { return loads_; }

 private:
  PlantParameters parameters_;
  Valves valves_;
  Vec3 lengths_;
  Vec3 velocities_{Vec3::Zero()};
  Vec3 loads_{Vec3::Zero()};
  double pump_fraction_{1.0};
  bool pump_unloaded_{false};
  double pump_flow_{0.0};
  double sharing_ratio_{1.0};
};

//! The fixture's position sensors: quantized to the resolution, with white noise, and the faults
//! a sensor can have. read() allocates nothing.
class PositionSensors {
 public:
  PositionSensors(const PlantParameters& parameters, unsigned seed);
  //! What the controllers see of the true lengths.
  Vec3 read(const Vec3& lengths);
  //! The sensor of `drive` repeats its last reading from now on.
  void freeze(Drive drive) { frozen_[index(drive)] = true; }
  //! The sensor of `drive` reads `offset` more from now on.
  void jump(Drive drive, double offset) { offsets_[index(drive)] += offset; }

 private:
  double resolution_;
  double noise_sigma_;                         //!< m
  std::normal_distribution<double> standard_;  //!< N(0, 1), scaled by noise_sigma_
  std::mt19937 random_;
  std::array<bool, 3> frozen_{false, false, false};
  Vec3 offsets_{Vec3::Zero()};
  Vec3 last_{Vec3::Zero()};
  bool started_{false};
};

//! A fault injected into a simulation (docs/formats.md "faults", docs/simulation.md).
enum class FaultKind { PumpDrop, SensorFreeze, SensorJump, ValveStuck, EmergencyStop };
std::string_view name(FaultKind kind);
std::optional<FaultKind> fault_kind(std::string_view name);

struct Fault {
  FaultKind kind{FaultKind::EmergencyStop};
  double at{0.0};            //!< s from the start of the motion
  Drive drive{Drive::Boom};  //!< sensor and valve faults
  double fraction{0.5};      //!< pump_drop: the share of the pump's flow that is left
  double offset{0.05};       //!< m, sensor_jump: how far the reading jumps
};

//! The loads a simulation puts on the cylinders. Off by default, as on the paper's stand ("the
//! bucket without loading").
struct LoadModel {
  bool gravity{false};
  double cutting_resistance{0.0};  //!< N per m of tip depth below the ground, against the motion
};

//! How many integration steps the plant takes per sampling period: a whole number, or
//! std::invalid_argument naming the sample time.
int integration_steps_per_sample(const PlantParameters& plant, double sample_time);

}  // namespace exmo
