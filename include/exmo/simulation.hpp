// Closed-loop simulation: a planned set-point table (or PTP2's online stepper) through the
// position controllers into the hydraulic plant, with loads and faults, and what came of it
// (DESIGN.md "Simulation": tracking.csv, metrics.json). Also the operator at the desk driving the
// valves by hand, whose motion is recorded for the teach-in method (the paper's 4.2).
#pragma once

#include <array>
#include <filesystem>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "exmo/control.hpp"
#include "exmo/hydraulics.hpp"
#include "exmo/methods/teach_in.hpp"
#include "exmo/plan.hpp"

namespace exmo {

//! How to run a simulation. Everything has a default; a program's `faults` and `simulation`
//! sections fill the rest (options_of).
struct SimulationOptions {
  std::vector<Fault> faults;
  LoadModel load;
  std::optional<std::array<PidGains, 3>> gains;  //!< default_gains when unset
  std::optional<SupervisionLimits> supervision;  //!< default_supervision when unset
  bool velocity_feedforward{false};  //!< add the set points' speed to the PI (FixtureController)
  double settle_time{2.0};           //!< s simulated after the last set point
  double settle_tolerance{1e-3};     //!< m, every cylinder this close to its last set point
  unsigned seed{1};                  //!< the sensors' noise
};

//! The options a program asks for: its faults and its `simulation` section.
SimulationOptions options_of(const Program& program);

//! One sampling period of the closed loop.
struct TrackingSample {
  double t{0.0};                 //!< s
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
  std::string kind;  //!< "fault", "flow_sharing", "stop", "estop", "at_rest", "settled"
  std::string detail;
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
  Vec3 min_length{Vec3::Zero()};        //!< m, the shortest each cylinder was
  Vec3 max_length{Vec3::Zero()};        //!< m, the longest
};

struct SimulationResult {
  std::vector<TrackingSample> samples;
  SimulationMetrics metrics;
  std::vector<SimulationEvent> events;
  PlantParameters plant;
  std::array<PidGains, 3> gains;
  double sample_time{0.01};
};

//! Runs the plan's table through the closed loop, from the table's first set point at rest.
//! Throws MachineError when the machine cannot be simulated, std::invalid_argument for options
//! out of range (naming them).
SimulationResult simulate(const Plan& plan, const SimulationOptions& options);

//! The same with the set points from `source` (PTP2's online stepper, say) instead of the table;
//! the plan gives the machine, the limits and the planned tool path.
SimulationResult simulate(const Plan& plan, SetPointSource& source,
                          const SimulationOptions& options);

//! Whether a program's set points are computed online on the machine: PTP2 timed by the pump on
//! linear cylinder paths, the paper's real-time law.
bool runs_online(const Program& program);

//! Simulates a planned program as the machine would run it: from PTP2's online stepper, sample
//! by sample, when runs_online, else from the plan's table.
SimulationResult simulate_program(const Program& program, const Plan& plan,
                                  const SimulationOptions& options);

//! tracking.csv: t, set points, actual lengths, controller outputs, then the planned and actual
//! tool pose, the pump flow and whether the pump limited the motion.
void write_tracking_csv(const SimulationResult& result, std::ostream& out);
//! metrics.json text.
std::string metrics_json(const SimulationResult& result);
//! Writes what write_plan writes (the report with Fig. 6 added), tracking.csv and metrics.json.
void write_simulation(const Plan& plan, const SimulationResult& result,
                      const std::filesystem::path& directory);

//! An operator's levers at the desk: times and lever positions in [−1, 1] (+ extends), held
//! linear between rows.
struct LeverScript {
  std::vector<double> times;
  std::vector<Vec3> levers;
  Vec3 at(double t) const;
  double duration() const { return times.empty() ? 0.0 : times.back(); }
};

//! Reads a lever CSV (header t,boom,arm,bucket). Throws std::invalid_argument naming the row and
//! the column for a malformed row, a lever outside [−1, 1] or times not increasing.
LeverScript load_lever_script(const std::filesystem::path& file);

//! A generated dig cycle: lower and reach out, drag the arm in while curling the bucket, lift,
//! dump, from `start` (cylinder lengths). The levers are sized so that the motion stays within
//! the strokes, 80% of each planning speed and 90% of the pump's flow.
LeverScript dig_cycle_levers(const PlantParameters& plant, const CylinderLimits& limits,
                             const Vec3& start);

//! Drives the plant from `start` by the script (no controller), sampling the sensors every
//! `sample_time` until the script ends: what they read is a teach-in Recording.
Recording record_manual(const PlantParameters& plant, const LeverScript& script, const Vec3& start,
                        double sample_time, unsigned seed = 1);

//! A recording as the teach-in method reads it: header t,boom,arm,bucket.
void write_recording_csv(const Recording& recording, std::ostream& out);

}  // namespace exmo
