#include "exmo/sim/control.hpp"

#include <algorithm>
#include <cmath>

namespace exmo {

namespace {

//! 1/s per unit of valve output: how fast the error, as a share of the stroke, closes.
double loop_integrator_gain(const PlantParameters& plant, int i) {
  return plant.valve_flow[i] / (plant.extend_area[i] * (plant.max_length[i] - plant.min_length[i]));
}

//! The derivative filter's time constant as a share of Tdreg (the usual N = 10).
constexpr double derivative_filter_share{0.1};

}  // namespace

std::array<PidGains, 3> default_gains(const PlantParameters& plant) {
  const int boom = index(Drive::Boom), arm = index(Drive::Arm);
  PidGains boom_gains = paper_arm_gains;
  boom_gains.gain *= loop_integrator_gain(plant, arm) / loop_integrator_gain(plant, boom);
  return {boom_gains, paper_arm_gains, paper_bucket_gains};
}

std::array<PidGains, 3> gains_with(const PlantParameters& plant,
                                   const std::array<ControlSetting, 3>& settings) {
  std::array<PidGains, 3> gains = default_gains(plant);
  for (int i = 0; i < 3; ++i) {
    gains[i].gain = settings[i].gain.value_or(gains[i].gain);
    gains[i].integral_time = settings[i].integral_time.value_or(gains[i].integral_time);
    gains[i].derivative_time = settings[i].derivative_time.value_or(gains[i].derivative_time);
  }
  return gains;
}

PositionController::PositionController(const PidGains& gains, double stroke, double sample_time)
    : gains_(gains), scale_(1.0 / stroke), sample_time_(sample_time) {}

void PositionController::reset() {
  integral_ = 0.0;
  derivative_ = 0.0;
  started_ = false;
}

double PositionController::step(double set_point, double measured, double feedforward) {
  const double error = (set_point - measured) * scale_;
  if (gains_.derivative_time > 0.0) {
    // Backward difference of −measurement through a first-order filter.
    const double filter = derivative_filter_share * gains_.derivative_time;
    const double rate = started_ ? -(measured - last_measured_) * scale_ / sample_time_ : 0.0;
    derivative_ += sample_time_ / (filter + sample_time_) * (rate - derivative_);
  }
  last_measured_ = measured;
  started_ = true;
  const double integral_rate = gains_.integral_time > 0.0 ? error / gains_.integral_time : 0.0;
  const double candidate_integral = integral_ + integral_rate * sample_time_;
  const double unsaturated = feedforward + gains_.gain * (error + candidate_integral +
                                                          gains_.derivative_time * derivative_);
  const double output = std::clamp(unsaturated, -1.0, 1.0);
  // Conditional integration: the integral grows only while it does not drive the output
  // further into saturation, so it does not wind up during a long saturated approach.
  if (output == unsaturated || unsaturated * integral_rate < 0.0) integral_ = candidate_integral;
  return output;
}

SupervisionLimits default_supervision(const PlantParameters& plant, const CylinderLimits& limits,
                                      double sample_time) {
  SupervisionLimits s;
  double brake_time = 0.0;
  for (int i = 0; i < 3; ++i) {
    s.max_tracking_error[i] = 0.1 * (plant.max_length[i] - plant.min_length[i]);
    const double fastest =
        plant.valve_flow[i] / std::min(plant.extend_area[i], plant.retract_area[i]);
    s.max_sensor_step[i] =
        2.0 * fastest * sample_time + 10.0 * plant.sensor_noise + 2.0 * plant.sensor_resolution;
    brake_time = std::max(brake_time, limits.max_speed[i] / limits.max_acceleration[i]);
  }
  // Rounding puts a reading at most half a quantum off, the noise 6σ with a chance of 2·10⁻⁹.
  s.reading_bound = 0.5 * plant.sensor_resolution + 6.0 * std::max(plant.sensor_noise, 0.0);
  // With noise of half a quantum, a reading stays in one quantum with probability 0.68 at most
  // per sample: 0.68^45 ≈ 3e-8, 45 samples (0.45 s at 10 ms).
  if (plant.sensor_noise > 0.0 && plant.sensor_noise >= 0.5 * plant.sensor_resolution) {
    s.frozen_time = 45.0 * sample_time;
  }
  s.stop_time = brake_time;
  return s;
}

std::string_view name(StopCause cause) {
  switch (cause) {
    case StopCause::None:
      return "none";
    case StopCause::TrackingError:
      return "tracking_error";
    case StopCause::StaleSensor:
      return "stale_sensor";
    case StopCause::SensorJump:
      return "sensor_jump";
    case StopCause::ValveStuck:
      return "valve_stuck";
    case StopCause::PumpDrop:
      return "pump_drop";
    case StopCause::EmergencyStop:
      return "estop";
    case StopCause::Stalled:
      return "stalled";
  }
  return "";
}

FixtureController::FixtureController(const std::array<PidGains, 3>& gains,
                                     const PlantParameters& plant, const SupervisionLimits& limits,
                                     double sample_time, bool velocity_feedforward)
    : controllers_{PositionController(gains[0], plant.max_length[0] - plant.min_length[0],
                                      sample_time),
                   PositionController(gains[1], plant.max_length[1] - plant.min_length[1],
                                      sample_time),
                   PositionController(gains[2], plant.max_length[2] - plant.min_length[2],
                                      sample_time)},
      plant_(plant),
      velocity_feedforward_(velocity_feedforward),
      feedforward_lead_(plant.valve_time_constant + plant.transport_delay + sample_time),
      limits_(limits),
      sample_time_(sample_time),
      model_(plant),
      substeps_(integration_steps_per_sample(plant, sample_time)) {}

double FixtureController::feedforward(int i, double speed) const {
  if (speed == 0.0) return 0.0;
  const double area = speed > 0.0 ? plant_.extend_area[i] : plant_.retract_area[i];
  const double opening = std::min(1.0, std::abs(speed) * area / plant_.valve_flow[i]);
  return std::copysign(plant_.valve_dead_band + opening * (1.0 - plant_.valve_dead_band), speed);
}

void FixtureController::model_period(const DriveConditions& seen, Vec3& least, Vec3& most) {
  // The pump's sharing scales every valve's flow alike, and a load's pressure can only take
  // flow away (up to its measured share); neither turns a cylinder against its valve. The
  // margin allows for a valve whose flow is off its rating.
  const double dt = plant_.integration_step;
  least.setZero();
  most.setZero();
  for (int step = 0; step < substeps_; ++step) {
    model_.step(output_.commands);
    const Vec3 v = model_.velocities();
    for (int i = 0; i < 3; ++i) {
      const double slowest =
          v[i] * dt * seen.least_pump_share * seen.load_share[i] * (1.0 - limits_.valve_margin);
      const double fastest = v[i] * dt * seen.most_pump_share * (1.0 + limits_.valve_margin);
      least[i] += std::min(slowest, fastest);
      most[i] += std::max(slowest, fastest);
    }
  }
}

void FixtureController::supervise(const Vec3& set_points, const Vec3& measured,
                                  const DriveConditions& seen) {
  // A rounding of the plant's sum of steps, not a tolerance of the model.
  const double bound = limits_.reading_bound + 1e-9;
  if (!started_) {
    // The fixture stands at the first set point, so its first reading can be no further off.
    for (int i = 0; i < 3; ++i) {
      const double off = std::abs(measured[i] - set_points[i]);
      if (off > 2.0 * bound) {
        begin_stop(StopCause::SensorJump, StopEvidence::FirstReading, drives[i], off, 2.0 * bound);
        return;
      }
    }
    band_low_ = measured.array() - bound;
    band_high_ = measured.array() + bound;
    return;
  }
  pump_lost_for_ =
      seen.most_pump_share < limits_.min_pump_share ? pump_lost_for_ + sample_time_ : 0.0;
  if (pump_lost_for_ >= limits_.pump_lost_time - 1e-9) {
    begin_stop(StopCause::PumpDrop, StopEvidence::NoPumpFlow, Drive::Boom, seen.most_pump_share,
               limits_.min_pump_share);
    return;
  }
  Vec3 least, most;
  model_period(seen, least, most);
  for (int i = 0; i < 3; ++i) {
    const Drive drive = drives[i];
    unchanged_for_[i] = measured[i] == last_measured_[i] ? unchanged_for_[i] + sample_time_ : 0.0;
    // Where the cylinder can be now: the band moved by the valve's flows, held by the hard
    // stops.
    const double low =
        std::clamp(band_low_[i] + least[i], plant_.min_length[i], plant_.max_length[i]);
    const double high =
        std::clamp(band_high_[i] + most[i], plant_.min_length[i], plant_.max_length[i]);
    const double beyond = std::max(low - bound - measured[i], measured[i] - high - bound);
    if (beyond > 0.0) {
      if (unchanged_for_[i] > 0.0) {
        // A reading that has not changed while the model moved the cylinder away from it:
        // a frozen sensor once it has stayed so long, else a valve that let nothing through.
        if (unchanged_for_[i] >= limits_.stale_time - 1e-9) {
          begin_stop(StopCause::StaleSensor, StopEvidence::BeyondValve, drive, beyond, 0.0);
          return;
        }
        band_low_[i] = low;
        band_high_[i] = high;
        continue;
      }
      const bool jump = beyond > limits_.max_sensor_step[i];
      begin_stop(jump ? StopCause::SensorJump : StopCause::ValveStuck, StopEvidence::BeyondValve,
                 drive, beyond, jump ? limits_.max_sensor_step[i] : 0.0);
      return;
    }
    band_low_[i] = std::max(low, measured[i] - bound);
    band_high_[i] = std::min(high, measured[i] + bound);
    if (limits_.frozen_time > 0.0 && unchanged_for_[i] >= limits_.frozen_time - 1e-9) {
      begin_stop(StopCause::StaleSensor, StopEvidence::NoNoise, drive, unchanged_for_[i],
                 limits_.frozen_time);
      return;
    }
    const double error = std::abs(set_points[i] - measured[i]);
    if (error > limits_.max_tracking_error[i]) {
      begin_stop(StopCause::TrackingError, StopEvidence::TrackingBound, drive, error,
                 limits_.max_tracking_error[i]);
      return;
    }
  }
}

void FixtureController::begin_stop(StopCause cause, StopEvidence evidence, Drive drive,
                                   double value, double limit) {
  cause_ = cause;
  evidence_ = evidence;
  stop_drive_ = drive;
  stop_value_ = value;
  stop_limit_ = limit;
  stop_unchanged_for_ = unchanged_for_[index(drive)];
  stop_from_ = output_.commands;
  stopping_for_ = 0.0;
  output_.state = ControllerState::Stopping;
}

void FixtureController::stop(StopCause cause, Drive drive, double value) {
  if (output_.state == ControllerState::Running) {
    begin_stop(cause, StopEvidence::HeldClock, drive, value, 0.0);
  }
}

const ControlOutput& FixtureController::step(const Vec3& set_points, const Vec3& measured,
                                             bool emergency_stop, const DriveConditions& seen) {
  if (emergency_stop && cause_ != StopCause::EmergencyStop) {
    cause_ = StopCause::EmergencyStop;
    evidence_ = StopEvidence::None;
    stop_value_ = 0.0;
    output_.state = ControllerState::Stopped;
  }
  if (output_.state == ControllerState::Running) supervise(set_points, measured, seen);
  last_measured_ = measured;
  const bool had_started = started_;
  started_ = true;
  switch (output_.state) {
    case ControllerState::Running:
      for (int i = 0; i < 3; ++i) {
        const double speed =
            had_started ? (set_points[i] - last_set_points_[i]) / sample_time_ : 0.0;
        // The flow a command asks for arrives after the spool's lag and the transport delay,
        // and the backward difference and the held command lag half a period each: the speed
        // fed forward is the set points' speed that much ahead.
        const double acceleration = (speed - last_set_speeds_[i]) / sample_time_;
        const double ahead_speed = speed + feedforward_lead_ * acceleration;
        last_set_speeds_[i] = speed;
        const double ahead = velocity_feedforward_ ? feedforward(i, ahead_speed) : 0.0;
        output_.commands[i] = controllers_[i].step(set_points[i], measured[i], ahead);
      }
      break;
    case ControllerState::Stopping: {
      stopping_for_ += sample_time_;
      const double left = std::max(0.0, 1.0 - stopping_for_ / limits_.stop_time);
      output_.commands = stop_from_ * left;
      if (left == 0.0) output_.state = ControllerState::Stopped;
      break;
    }
    case ControllerState::Stopped:
      output_.commands.setZero();
      break;
  }
  last_set_points_ = set_points;
  output_.unload_pump = output_.state == ControllerState::Stopped;
  return output_;
}

bool TableSetPoints::next(Vec3& set_points) {
  if (rows_.empty()) return false;
  set_points = rows_[std::min(row_, rows_.size() - 1)].cylinders;
  return ++row_ < rows_.size();
}

bool OnlineSetPoints::next(Vec3& set_points) {
  if (at_start_) {
    at_start_ = false;
  } else if (!finished_) {
    finished_ = stepper_.step(output_) != StepperResult::Working;
  }
  set_points = output_.position;
  return !finished_;
}

}  // namespace exmo
