// Closed-loop simulation: a planned set-point table (or PTP2's online stepper) through the
// position controllers into the hydraulic plant, with loads and faults, and what came of it
// (docs/simulation.md; its files are written by io/simulation_files.hpp, docs/formats.md).
#pragma once

#include <array>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "exmo/core/setpoints.hpp"
#include "exmo/sim/control.hpp"
#include "exmo/sim/hydraulics.hpp"
#include "exmo/sim/time_scaling.hpp"

namespace exmo {

//! How to run a simulation. Everything has a default; a program's `faults` and `simulation`
//! sections fill the rest (options_of).
struct SimulationOptions {
  std::vector<Fault> faults;
  LoadModel load;
  //! unset: the machine's `control` over default_gains (gains_with)
  std::optional<std::array<PidGains, 3>> gains;
  std::optional<SupervisionLimits> supervision;  //!< default_supervision when unset
  //! Add the set points' speed to the PI through the valve's inverse law (FixtureController);
  //! false is the paper's PI alone (docs/simulation.md has the measurements behind the default).
  bool velocity_feedforward{true};
  TimeScalingSettings time_scaling;  //!< the set-point clock's rate (time_scaling.hpp)
  double settle_time{2.0};           //!< s simulated after the last set point
  double settle_tolerance{1e-3};     //!< m, every cylinder this close to its last set point
  unsigned seed{1};                  //!< the sensors' noise
};

//! One sampling period of the closed loop.
struct TrackingSample {
  double t{0.0};                 //!< s
  double plan_time{0.0};         //!< s, the set-point clock: where in the plan the set point is
  double rate{1.0};              //!< the clock's rate over the period to the next sample
  Vec3 set_point{Vec3::Zero()};  //!< m, what the controllers were given
  Vec3 actual{Vec3::Zero()};     //!< m, the true cylinder lengths
  Vec3 measured{Vec3::Zero()};   //!< m, what the sensors read
  Vec3 command{Vec3::Zero()};    //!< the controllers' outputs, valve commands in [−1, 1]
  ToolPose planned_tool{};       //!< the tool pose of the set points
  ToolPose tool{};               //!< the tool pose of the actual lengths
  double pump_flow{0.0};         //!< m³/s, the largest the valves drew in the period
  bool flow_shared{false};       //!< the pump limited the motion in this period
};

//! Something that happened, for metrics.json's `events`.
struct SimulationEvent {
  double time{0.0};  //!< s
  //! "fault", "flow_sharing", "time_scaling", "stop", "estop", "at_rest", "settled", "warning"
  std::string kind;
  std::string detail;
};

//! How many times the settle tolerance a cylinder may end from its last set point: further, the
//! run did not reach its end.
inline constexpr double missed_end_factor{10.0};

//! A run that ended, unstopped, with a cylinder more than missed_end_factor × the settle
//! tolerance from the plan's last set point: the one furthest from it.
struct MissedEnd {
  Drive drive{Drive::Boom};
  double distance{0.0};  //!< m, |last set point − actual| at the end
  double limit{0.0};     //!< m, missed_end_factor × the settle tolerance
};

struct SimulationMetrics {
  Vec3 rms_error{Vec3::Zero()};    //!< m per cylinder, set point − actual, while tracking
  Vec3 max_error{Vec3::Zero()};    //!< m
  double tracking_until{0.0};      //!< s, errors are measured up to here: the end, or a stop
  double path_deviation_max{0.0};  //!< m, the actual tip's largest distance from the planned path
  double peak_pump_flow{0.0};      //!< m³/s
  int flow_sharing_periods{0};     //!< sampling periods in which the pump limited the motion
  double min_sharing_ratio{1.0};   //!< the deepest cut of the valves' flows
  std::optional<double> settling_time;  //!< s after the last set point; none if not settled
  Vec3 final_error{Vec3::Zero()};       //!< m, at the end of the run
  std::optional<double> stop_time;      //!< s, when the controller began a stop
  std::optional<double> rest_time;      //!< s, when every cylinder was then at rest
  std::optional<MissedEnd> missed_end;  //!< set when the run did not reach its end unstopped
  double plan_duration{0.0};            //!< s, the planned motion: the table's last set point
  double motion_time{0.0};  //!< s, when the set points reached the plan's last (or the run ended)
  double min_rate{1.0};     //!< the slowest the set-point clock ran
  int scaled_periods{0};    //!< sampling periods in which it ran below full rate
  Vec3 min_length{Vec3::Zero()};  //!< m, the shortest each cylinder was
  Vec3 max_length{Vec3::Zero()};  //!< m, the longest
};

//! Whether the run reached its end: no stop, and every cylinder within missed_end_factor × the
//! settle tolerance of its last set point (`exmo simulate` exits 3 otherwise).
inline bool reached_end(const SimulationMetrics& metrics) {
  return !metrics.stop_time && !metrics.missed_end;
}

struct SimulationResult {
  std::vector<TrackingSample> samples;
  SimulationMetrics metrics;
  std::vector<SimulationEvent> events;
  PlantParameters plant;
  std::array<PidGains, 3> gains;
  double sample_time{0.01};
};

//! Runs a planned table through the closed loop, from its first set point at rest. The table
//! gives the set points and the planned tool path; `limits`, those it was planned to, size the
//! supervision. Throws MachineError when the machine cannot be simulated, std::invalid_argument
//! for options out of range (naming them).
SimulationResult simulate(const Machine& machine, const SetPointTable& table,
                          const CylinderLimits& limits, const SimulationOptions& options);

//! The same with the set points from `source` (PTP2's online stepper, say) instead of the table.
SimulationResult simulate(const Machine& machine, const SetPointTable& table,
                          const CylinderLimits& limits, SetPointSource& source,
                          const SimulationOptions& options);

}  // namespace exmo
