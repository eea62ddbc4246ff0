// The controller side (the paper's stand, Fig. 6): one PI (optionally PID) position controller
// per cylinder, run at the sampling period, with the supervision that stops the fixture when
// something fails. This is what would run in the machine's 10 ms loop: step() allocates nothing.
#pragma once

#include <array>

#include "exmo/core/setpoints.hpp"
#include "exmo/core/timing/online_stepper.hpp"
#include "exmo/sim/hydraulics.hpp"

namespace exmo {

//! The paper's controller parameters: gain Kreg, integral time Tireg, derivative time Tdreg.
//! Error and output are read as shares of full scale, as the stand's signals were: the error as
//! a share of the cylinder's stroke, the output as a share of the valve's full opening.
struct PidGains {
  double gain{1.0};             //!< Kreg
  double integral_time{0.0};    //!< s, Tireg; 0 = no integral action
  double derivative_time{0.0};  //!< s, Tdreg; 0 = PI
};

//! The gains of Fig. 6 for the arm and the bucket; the boom's by the rule of default_gains.
constexpr PidGains paper_arm_gains{7.3, 0.2463213, 0.0};
constexpr PidGains paper_bucket_gains{10.3, 0.37, 0.0};

//! The paper's arm and bucket gains, and boom gains by loop-gain matching (docs/simulation.md):
//! the boom gets the arm's open-loop crossover and phase margin. A position loop through a valve
//! is an integrator with gain Q_valve / (A·stroke) per unit output, so the boom's Kreg is the
//! arm's scaled by the ratio of those integrator gains, and its Tireg is the arm's.
std::array<PidGains, 3> default_gains(const PlantParameters& plant);

//! default_gains(plant) with each drive's set Kreg, Tireg and Tdreg over them (a machine file's
//! or a program's `control`).
std::array<PidGains, 3> gains_with(const PlantParameters& plant,
                                   const std::array<ControlSetting, 3>& settings);

//! One cylinder's position controller, in the paper's form
//! u = Kreg·(e + 1/Tireg·∫e dt + Tdreg·de/dt), e = (set point − measured) / stroke, the output
//! saturated to [−1, 1] with anti-windup by conditional integration, and the derivative taken on
//! the measurement through a first-order filter (so a set-point step does not kick the valve).
class PositionController {
 public:
  PositionController(const PidGains& gains, double stroke, double sample_time);
  //! The valve command; `feedforward` is added before the saturation (and the anti-windup).
  double step(double set_point, double measured, double feedforward = 0.0);
  void reset();

 private:
  PidGains gains_;
  double scale_;  //!< 1 / stroke
  double sample_time_;
  double integral_{0.0};
  double derivative_{0.0};
  double last_measured_{0.0};
  bool started_{false};
};

//! What the supervision watches (docs/simulation.md).
struct SupervisionLimits {
  Vec3 max_tracking_error{Vec3::Zero()};  //!< m; a larger error is a controlled stop
  //! m per sample; a reading further than this from where its valve lets the cylinder be is a
  //! sensor's jump: a stuck valve cannot take it there in one sample (at most full opening one
  //! way while the model moves full the other way)
  Vec3 max_sensor_step{Vec3::Zero()};
  //! m; the most a reading may be off the true length: half a quantum and six noise deviations
  //! (a chance of 2·10⁻⁹ per reading). The first reading may be twice this from the first set
  //! point, where the motion starts.
  double reading_bound{0.0};
  //! The share by which a healthy valve may give more, or less, flow than the drive model's (its
  //! rating): a cylinder that moves further or less far than its valve's flow allows, beyond
  //! this and the readings' bound, does not follow its valve.
  double valve_margin{0.1};
  //! s; a reading that stays exactly the same while the drive model has moved the cylinder out
  //! of its readings' bound is a frozen sensor after this long (a reading that changes is a
  //! valve that does not follow)
  double stale_time{0.1};
  //! s; a reading that stays exactly the same this long is frozen, for a sensor whose noise
  //! changes its reading (noise ≥ half its resolution); 0: not watched
  double frozen_time{0.0};
  //! A pump that gives less than this share of what the valves ask …
  double min_pump_share{0.02};
  double pump_lost_time{0.1};  //!< s … this long has lost its flow
  double stop_time{0.25};      //!< s, the valve commands ramp to closed over this in a stop
};

//! Limits for `plant` under the planning limits: 10% of each stroke as tracking bound, twice
//! the fastest a cylinder can move in a sample as the jump bound, the readings' bound from the
//! sensors' resolution and noise, a stop ramp as long as the slowest drive needs to brake from
//! max_speed at max_acceleration.
SupervisionLimits default_supervision(const PlantParameters& plant, const CylinderLimits& limits,
                                      double sample_time);

enum class ControllerState { Running, Stopping, Stopped };

//! Why the controller stopped the fixture; each names the fault it diagnoses.
enum class StopCause {
  None,
  TrackingError,
  StaleSensor,  //!< a sensor that reads the same while its cylinder moves (sensor_freeze)
  SensorJump,   //!< a reading no motion of the cylinder explains
  ValveStuck,   //!< a drive did not move as its valve's command should have moved it
  PumpDrop,     //!< the pump gave almost none of the flow the valves asked for
  EmergencyStop,
  Stalled  //!< time scaling held the set points, and a drive still did not follow
};
std::string_view name(StopCause cause);

//! What the supervision saw, for the stop's event: what stop_value() and stop_limit() are.
enum class StopEvidence {
  None,
  TrackingBound,  //!< the tracking error, m, past its bound
  FirstReading,   //!< the first reading's distance from the first set point, m, past 2·bound
  //! how far a reading left where the drive model lets the cylinder be, m (past the readings'
  //! bound); past max_sensor_step it is a sensor's jump
  BeyondValve,
  NoNoise,     //!< s a noisy sensor read exactly the same, past frozen_time
  NoPumpFlow,  //!< the pump's share of the valves' demand, under min_pump_share
  HeldClock    //!< the drive's error, m, when time scaling had held the set points
};

//! What the machine measures of its drives over a sampling period besides their lengths: the
//! pump's flow sharing (its delivery against the valves' demand) and the loads' pressures. The
//! supervision's drive model takes them as bounds of what the valves can have given.
struct DriveConditions {
  double least_pump_share{1.0};  //!< the period's lowest flow-sharing ratio (1: no sharing)
  double most_pump_share{1.0};   //!< its highest
  //! per drive, the period's lowest share of its valve's flow that the load's pressure let
  //! through against the load (load_flow_share, the lower of the two directions)
  Vec3 load_share{Vec3::Ones()};
};

//! What one step of the fixture controller gives.
struct ControlOutput {
  Vec3 commands{Vec3::Zero()};  //!< valve commands in [−1, 1]
  ControllerState state{ControllerState::Running};
  bool unload_pump{false};  //!< cut the pump's flow (a stop has closed the valves)
};

//! The three position controllers and their supervision. A stop ramps the valve commands to zero
//! over stop_time and then unloads the pump, so even a stuck valve stops its cylinder; an
//! emergency stop closes the valves and unloads the pump at once.
//!
//! The supervision checks each drive against a model of it: its valve (Valves, stepped with the
//! commands at the plant's integration step), the pump's share and the load's pressure. A load
//! or a weaker pump can slow a cylinder by no more than their measured shares, and nothing
//! pushes it past what its valve lets through or against it, so the cylinder lies in a band
//! that those flows move from where the readings put it. A reading outside the band is a fault:
//! a sensor's jump when no valve could take the cylinder there in a sample, a frozen sensor
//! when it stays exactly the same, else a valve that does not follow its command.
//!
//! With `velocity_feedforward`, each valve is also given the opening that the set points' own
//! speed needs (through the dead band), taken as far ahead as the spool lags, so the PI only
//! corrects. The paper's stand ran PI alone.
class FixtureController {
 public:
  FixtureController(const std::array<PidGains, 3>& gains, const PlantParameters& plant,
                    const SupervisionLimits& limits, double sample_time,
                    bool velocity_feedforward = false);

  //! One sampling period: set points and measured lengths in, valve commands out.
  //! `seen` is what the machine measured of its drives over the last period (the default: no
  //! flow sharing, no load). The first set point is where the fixture stands.
  const ControlOutput& step(const Vec3& set_points, const Vec3& measured, bool emergency_stop,
                            const DriveConditions& seen = {});

  //! A controlled stop for a cause found outside the controller (time_scaling.hpp's held
  //! clock); nothing when it is already stopping.
  void stop(StopCause cause, Drive drive, double value);

  ControllerState state() const { return output_.state; }
  StopCause stop_cause() const { return cause_; }
  //! The drive that tripped the stop (not meaningful for an emergency stop).
  Drive stop_drive() const { return stop_drive_; }
  //! What tripped it, and the value and the bound it broke (m, s or a share, by the evidence).
  StopEvidence stop_evidence() const { return evidence_; }
  double stop_value() const { return stop_value_; }
  double stop_limit() const { return stop_limit_; }
  //! s the stopping drive's reading had stayed exactly the same.
  double stop_unchanged_for() const { return stop_unchanged_for_; }

 private:
  void begin_stop(StopCause cause, StopEvidence evidence, Drive drive, double value, double limit);
  //! The checks of one sample while running: the first reading against the first set point,
  //! then each drive against its model over the last period and the pump's share.
  void supervise(const Vec3& set_points, const Vec3& measured, const DriveConditions& seen);
  //! The drive model over the last period, stepped with its commands: the least and the most
  //! (m, + extends) each cylinder can have moved under the shares `seen`.
  void model_period(const DriveConditions& seen, Vec3& least, Vec3& most);

  //! The valve command that moves drive i at `speed` (m/s) on this plant.
  double feedforward(int i, double speed) const;

  std::array<PositionController, 3> controllers_;
  PlantParameters plant_;
  bool velocity_feedforward_;
  double feedforward_lead_;  //!< s the speed fed forward is taken ahead (the spool's lag, …)
  Vec3 last_set_points_{Vec3::Zero()};
  Vec3 last_set_speeds_{Vec3::Zero()};
  SupervisionLimits limits_;
  double sample_time_;
  ControlOutput output_{};
  Vec3 last_measured_{Vec3::Zero()};
  Valves model_;                      //!< the drive model's valves, stepped with the commands given
  int substeps_;                      //!< the plant's integration steps per sampling period
  Vec3 band_low_{Vec3::Zero()};       //!< m, where each cylinder can be, by its readings and valve
  Vec3 band_high_{Vec3::Zero()};      //!< m
  Vec3 unchanged_for_{Vec3::Zero()};  //!< s each reading has stayed exactly the same
  double pump_lost_for_{0.0};         //!< s the pump has given under min_pump_share
  Vec3 stop_from_{Vec3::Zero()};      //!< the commands when the stop began
  double stopping_for_{0.0};          //!< s since the stop began
  bool started_{false};
  StopCause cause_{StopCause::None};
  StopEvidence evidence_{StopEvidence::None};
  Drive stop_drive_{Drive::Boom};
  double stop_value_{0.0};
  double stop_limit_{0.0};
  double stop_unchanged_for_{0.0};
};

//! Where the controller's set points come from, one per sampling period.
class SetPointSource {
 public:
  virtual ~SetPointSource() = default;
  //! The next set points; false when they are the motion's last (which then hold).
  virtual bool next(Vec3& set_points) = 0;
};

//! Set points from a table's cylinder lengths.
class TableSetPoints : public SetPointSource {
 public:
  explicit TableSetPoints(const std::vector<SetPoint>& rows) : rows_(rows) {}
  bool next(Vec3& set_points) override;

 private:
  const std::vector<SetPoint>& rows_;
  std::size_t row_{0};
};

//! Set points computed online, sample by sample, by PTP2's stepper: first the position it was
//! started from (t = 0), then one step per sampling period.
class OnlineSetPoints : public SetPointSource {
 public:
  OnlineSetPoints(OnlineStepper& stepper, const Vec3& start) : stepper_(stepper) {
    output_.position = start;
  }
  bool next(Vec3& set_points) override;

 private:
  OnlineStepper& stepper_;
  StepperOutput output_{};
  bool at_start_{true};
  bool finished_{false};
};

}  // namespace exmo
