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
  Vec3 max_sensor_step{Vec3::Zero()};     //!< m per sample; a larger jump is implausible
  double stale_command{0.2};              //!< a valve command above this that moves nothing …
  double stale_time{0.1};                 //!< s … for this long means a stale sensor
  //! m; how far the valve commands would have moved a cylinder whose reading has not changed
  //! at all before its sensor is stale (a frozen sensor hides the PI's wind-up while holding)
  double stale_motion{2e-3};
  //! s; a reading that stays exactly the same this long is frozen, for a sensor whose noise
  //! changes its reading (noise ≥ half its resolution); 0: not watched
  double frozen_time{0.0};
  double stop_time{0.25};  //!< s, the valve commands ramp to closed over this in a stop
};

//! Limits for `plant` under the planning limits: 10% of each stroke as tracking bound, twice
//! the fastest a cylinder can move in a sample as plausible step, a stop ramp as long as the
//! slowest drive needs to brake from max_speed at max_acceleration.
SupervisionLimits default_supervision(const PlantParameters& plant, const CylinderLimits& limits,
                                      double sample_time);

enum class ControllerState { Running, Stopping, Stopped };

//! Why the controller stopped the fixture.
enum class StopCause {
  None,
  TrackingError,
  StaleSensor,
  ImplausibleSensor,
  EmergencyStop,
  Stalled  //!< time scaling held the set points, and a drive still did not follow
};
std::string_view name(StopCause cause);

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
//! With `velocity_feedforward`, each valve is also given the opening that the set points' own
//! speed needs (through the dead band), taken as far ahead as the spool lags, so the PI only
//! corrects. The paper's stand ran PI alone.
class FixtureController {
 public:
  FixtureController(const std::array<PidGains, 3>& gains, const PlantParameters& plant,
                    const SupervisionLimits& limits, double sample_time,
                    bool velocity_feedforward = false);

  //! One sampling period: set points and measured lengths in, valve commands out.
  const ControlOutput& step(const Vec3& set_points, const Vec3& measured, bool emergency_stop);

  //! A controlled stop for a cause found outside the controller (time_scaling.hpp's held
  //! clock); nothing when it is already stopping.
  void stop(StopCause cause, Drive drive, double value);

  ControllerState state() const { return output_.state; }
  StopCause stop_cause() const { return cause_; }
  //! The drive that tripped the stop (not meaningful for an emergency stop).
  Drive stop_drive() const { return stop_drive_; }
  //! The value that tripped it: the error, the step, or the stale time.
  double stop_value() const { return stop_value_; }

 private:
  void begin_stop(StopCause cause, Drive drive, double value);

  //! The valve command that moves drive i at `speed` (m/s) on this plant.
  double feedforward(int i, double speed) const;
  //! The speed (m/s) at which valve command `command` moves drive i on this plant.
  double speed_of(int i, double command) const;
  //! How long drive i's reading has been frozen by the evidence of stale_motion or
  //! frozen_time, or 0 when it is not; called once per sample, before last_measured_ is set.
  double frozen_sensor_time(int i, const Vec3& measured);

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
  Vec3 stale_for_{Vec3::Zero()};      //!< s each sensor has read the same while its valve was open
  Vec3 unchanged_for_{Vec3::Zero()};  //!< s each reading has stayed exactly the same
  Vec3 unseen_motion_{Vec3::Zero()};  //!< m the commands would have moved it meanwhile
  Vec3 stop_from_{Vec3::Zero()};      //!< the commands when the stop began
  double stopping_for_{0.0};          //!< s since the stop began
  bool started_{false};
  StopCause cause_{StopCause::None};
  Drive stop_drive_{Drive::Boom};
  double stop_value_{0.0};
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
