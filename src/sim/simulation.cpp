#include "exmo/sim/simulation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <vector>

#include "events.hpp"
#include "exmo/core/deadline.hpp"
#include "exmo/core/kinematics.hpp"
#include "exmo/sim/time_scaling.hpp"
#include "faults.hpp"
#include "loads.hpp"
#include "metrics.hpp"

namespace exmo {

namespace {

//! How many times the plan's duration a run may take before it is ended.
constexpr std::size_t max_stretch{10};

void check_options(const SimulationOptions& options) {
  if (!(options.settle_time >= 0.0) || !std::isfinite(options.settle_time)) {
    throw std::invalid_argument(fmt::format(
        "simulation.settle_time must be a finite time >= 0 s, got {}", options.settle_time));
  }
  if (!(options.settle_tolerance > 0.0)) {
    throw std::invalid_argument(fmt::format(
        "simulation.settle_tolerance must be positive, got {} m", options.settle_tolerance));
  }
  detail::check_faults(options.faults);
  if (options.load.cutting_resistance < 0.0 || !std::isfinite(options.load.cutting_resistance)) {
    throw std::invalid_argument(
        fmt::format("simulation.load.cutting_resistance must be >= 0 N/m, got {}",
                    options.load.cutting_resistance));
  }
}

//! One run of the closed loop: the sensors, the controller and the plant, with the run's faults
//! and loads, one sampling period at a time. The samples' metrics and events go into `result`.
class ClosedLoop {
 public:
  ClosedLoop(const Machine& machine, const Vec3& start, int substeps,
             const SupervisionLimits& supervision, const SimulationOptions& options,
             SimulationResult& result)
      : result_(result),
        sample_time_(result.sample_time),
        substeps_(substeps),
        supervision_(supervision),
        kinematics_(machine),
        hydraulics_(result.plant, start),
        sensors_(result.plant, options.seed),
        controller_(result.gains, result.plant, supervision_, sample_time_,
                    options.velocity_feedforward),
        faults_(options.faults),
        loads_(machine, result.plant, options.load),
        scaling_(options.time_scaling, supervision.max_tracking_error, sample_time_),
        held_time_(options.time_scaling.held_time) {}

  //! The sampling period from sample.t to its set point (both given): the faults that fall due,
  //! then sensing and control, the fixture's pose and loads, and the plant's integration.
  void run(TrackingSample& sample) {
    faults_.apply_due(sample.t, hydraulics_, sensors_, result_.events);
    control(sample);
    locate(sample);
    integrate(sample);
    scale(sample);
  }

  //! The set-point clock's rate for the next period: after a stop the set points no longer
  //! drive anything, and the clock runs on at the plan's pace to its end.
  double rate() const {
    return controller_.state() == ControllerState::Running ? scaling_.rate() : 1.0;
  }

  //! After the last sample: closes the flow-sharing and time-scaling events.
  void finish() {
    const double last = result_.samples.back().t;
    sharing_.finish(last + sample_time_, last, result_.events);
    close_slow_interval(last + sample_time_);
    faults_.tell_unapplied(last, result_.events);
  }

 private:
  void control(TrackingSample& sample);
  void locate(TrackingSample& sample);
  void integrate(TrackingSample& sample);
  void note_rest(double t);
  void scale(TrackingSample& sample);
  void close_slow_interval(double now);

  SimulationResult& result_;
  double sample_time_;
  int substeps_;
  SupervisionLimits supervision_;
  Kinematics kinematics_;
  HydraulicPlant hydraulics_;
  PositionSensors sensors_;
  FixtureController controller_;
  detail::FaultSchedule faults_;
  detail::PlantLoads loads_;
  detail::FlowSharingEvents sharing_;
  TimeScaling scaling_;
  double held_time_;
  double sharing_ratio_{1.0};  //!< the last period's lowest
  DriveConditions seen_;       //!< the last period's, for the supervision's drive model
  LinkageState state_;
  //! The open interval of a slow clock: since when, how slow at most, and why then.
  std::optional<double> slow_since_;
  double slow_min_{1.0};
  ScalingCause slow_cause_{ScalingCause::None};
  double behind_at_slow_start_{0.0};
};

//! What the sensors read, what the controller commands, and a stop if it began one.
void ClosedLoop::control(TrackingSample& sample) {
  sample.actual = hydraulics_.lengths();
  sample.measured = sensors_.read(sample.actual);
  const bool was_running = controller_.state() == ControllerState::Running;
  const ControlOutput& output =
      controller_.step(sample.set_point, sample.measured, faults_.emergency_stop(), seen_);
  sample.command = output.commands;
  if (was_running && output.state != ControllerState::Running) {
    result_.metrics.stop_time = sample.t;
    result_.events.push_back(detail::stop_event(controller_, supervision_, sample.t));
  }
  if (output.unload_pump) hydraulics_.unload_pump();
}

//! The actual and the planned tool pose.
void ClosedLoop::locate(TrackingSample& sample) {
  const double t = sample.t;
  if (!kinematics_.state_from_cylinders(sample.actual, state_).ok()) {
    throw std::runtime_error(fmt::format(
        "simulation: the fixture left its workspace at {:.3f} s (lengths {:.4f}, {:.4f}, "
        "{:.4f} m)",
        t, sample.actual[0], sample.actual[1], sample.actual[2]));
  }
  sample.tool = state_.tool;
  Vec3 joints;
  if (!kinematics_.tool_from_cylinders(sample.set_point, joints, sample.planned_tool).ok()) {
    throw std::runtime_error(fmt::format("simulation: set point at {:.3f} s is out of reach", t));
  }
}

//! The plant's integration steps over the period, each with the loads of its state, with the
//! flow, the strokes and flow sharing.
void ClosedLoop::integrate(TrackingSample& sample) {
  SimulationMetrics& m = result_.metrics;
  double lowest_ratio = 1.0;
  seen_.most_pump_share = 0.0;
  seen_.load_share.setOnes();
  for (int step = 0; step < substeps_; ++step) {
    loads_.apply(hydraulics_);
    // What pressure transducers at the cylinders would give: the share of flow the load lets
    // through against it.
    for (int i = 0; i < 3; ++i) {
      const double force = hydraulics_.loads()[i];
      seen_.load_share[i] =
          std::min({seen_.load_share[i], load_flow_share(result_.plant, i, force, true),
                    load_flow_share(result_.plant, i, force, false)});
    }
    hydraulics_.step(sample.command);
    sample.pump_flow = std::max(sample.pump_flow, hydraulics_.pump_flow());
    lowest_ratio = std::min(lowest_ratio, hydraulics_.sharing_ratio());
    seen_.most_pump_share = std::max(seen_.most_pump_share, hydraulics_.sharing_ratio());
    m.min_length = m.min_length.cwiseMin(hydraulics_.lengths());
    m.max_length = m.max_length.cwiseMax(hydraulics_.lengths());
  }
  seen_.least_pump_share = lowest_ratio;
  sample.flow_shared = lowest_ratio < 1.0 - 1e-12 && !hydraulics_.pump_unloaded();
  sharing_ratio_ = hydraulics_.pump_unloaded() ? 1.0 : lowest_ratio;
  if (sample.flow_shared) {
    ++m.flow_sharing_periods;
    m.min_sharing_ratio = std::min(m.min_sharing_ratio, lowest_ratio);
  }
  sharing_.sample(sample.t, sample.flow_shared, lowest_ratio, hydraulics_.available_flow(),
                  result_.events);
  m.peak_pump_flow = std::max(m.peak_pump_flow, sample.pump_flow);
  note_rest(sample.t);
}

//! The clock's rate for the next period from this one, its events, and a stop when it has held
//! the set points so long that a drive plainly cannot follow.
void ClosedLoop::scale(TrackingSample& sample) {
  if (controller_.state() != ControllerState::Running) {
    close_slow_interval(sample.t);
    return;  // sample.rate stays 1, as rate() gives
  }
  const Vec3 errors = sample.set_point - sample.measured;
  sample.rate = scaling_.update(errors, sample.command, sharing_ratio_);
  SimulationMetrics& m = result_.metrics;
  if (sample.rate < 1.0) {
    ++m.scaled_periods;
    m.min_rate = std::min(m.min_rate, sample.rate);
    if (!slow_since_) {
      slow_since_ = sample.t;
      slow_min_ = 1.0;
      behind_at_slow_start_ = sample.t - sample.plan_time;
    }
    if (sample.rate < slow_min_) {
      slow_min_ = sample.rate;
      slow_cause_ = scaling_.cause();
    }
  } else {
    close_slow_interval(sample.t);
  }
  if (scaling_.held_for() >= held_time_ - 1e-9) {
    int worst = 0;
    errors.cwiseAbs().maxCoeff(&worst);
    controller_.stop(StopCause::Stalled, drives[worst], std::abs(errors[worst]));
    result_.metrics.stop_time = sample.t;
    result_.events.push_back(detail::stop_event(controller_, supervision_, sample.t));
  }
}

//! Ends an interval of slow clock with its event: how slow, why, and the time it lost.
void ClosedLoop::close_slow_interval(double now) {
  if (!slow_since_) return;
  const double behind = now - result_.samples.back().plan_time - sample_time_;
  result_.events.push_back(
      {*slow_since_, "time_scaling",
       fmt::format("until {:.2f} s the set points slowed to {:.0f}% of the plan's pace at the "
                   "least ({}), losing {:.0f} ms",
                   now, slow_min_ * 100.0, name(slow_cause_),
                   std::max(0.0, behind - behind_at_slow_start_) * 1e3)});
  slow_since_.reset();
}

//! After a stop, the end of the first period in which every cylinder came to rest.
void ClosedLoop::note_rest(double t) {
  SimulationMetrics& m = result_.metrics;
  if (!m.stop_time || m.rest_time ||
      !(hydraulics_.velocities().cwiseAbs().maxCoeff() < detail::at_rest_speed)) {
    return;
  }
  m.rest_time = t + sample_time_;
  result_.events.push_back({*m.rest_time, "at_rest",
                            fmt::format("every cylinder at rest, {:.2f} s after the stop",
                                        *m.rest_time - *m.stop_time)});
}

}  // namespace

SimulationResult simulate(const Machine& machine, const SetPointTable& table,
                          const CylinderLimits& limits, const SimulationOptions& options) {
  TableSetPoints source(table.rows);
  return simulate(machine, table, limits, source, options);
}

SimulationResult simulate(const Machine& machine, const SetPointTable& table,
                          const CylinderLimits& limits, SetPointSource& source,
                          const SimulationOptions& options) {
  check_options(options);
  const std::vector<SetPoint>& rows = table.rows;
  if (rows.empty()) throw std::invalid_argument("the plan has no set points to simulate");

  SimulationResult result;
  result.plant = plant_parameters(machine);
  const double sample_time = table.sample_time;
  result.sample_time = sample_time;
  const int substeps = integration_steps_per_sample(result.plant, sample_time);
  result.gains = options.gains.value_or(gains_with(result.plant, machine.control));
  const SupervisionLimits supervision =
      options.supervision.value_or(default_supervision(result.plant, limits, sample_time));
  ClosedLoop loop(machine, rows.front().cylinders, substeps, supervision, options, result);
  ScaledSetPoints clock(source);

  const auto settle_samples =
      static_cast<std::size_t>(std::ceil(options.settle_time / sample_time));
  // The motion ends when the set points reach the plan's last; the cap only guards against a
  // clock that never gets there (an online stepper that never finishes, a pump lost for good).
  const std::size_t cap = max_stretch * rows.size() + settle_samples + 1;
  result.samples.reserve(rows.size() + settle_samples + 1);
  result.metrics.min_length = result.metrics.max_length = rows.front().cylinders;
  std::optional<std::size_t> motion_end;
  for (std::size_t k = 0; k < cap; ++k) {
    check_deadline();
    TrackingSample sample;
    sample.t = static_cast<double>(k) * sample_time;
    clock.set_rate(loop.rate());
    if (!clock.next(sample.set_point) && !motion_end) motion_end = k;
    sample.plan_time = clock.clock() * sample_time;
    loop.run(sample);
    result.samples.push_back(sample);
    if (motion_end && k >= *motion_end + settle_samples) break;
  }
  loop.finish();
  result.metrics.plan_duration = table.duration();
  result.metrics.motion_time = motion_end ? result.samples[*motion_end].t : result.samples.back().t;
  if (!motion_end) {
    result.events.push_back(
        {result.samples.back().t, "time_scaling",
         fmt::format("the run was ended at {:.2f} s, {} times the plan, before its set points "
                     "reached the last",
                     result.samples.back().t, max_stretch)});
  }

  detail::measure_tracking(result);
  detail::measure_settling(result, motion_end, options.settle_tolerance);
  // The set points' last where the clock got there; else the plan's, which the run never reached.
  detail::measure_end(result, motion_end ? result.samples.back().set_point : rows.back().cylinders,
                      options.settle_tolerance);
  std::stable_sort(
      result.events.begin(), result.events.end(),
      [](const SimulationEvent& a, const SimulationEvent& b) { return a.time < b.time; });
  return result;
}

}  // namespace exmo
