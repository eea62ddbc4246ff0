#include "exmo/sim/simulation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <vector>

#include "events.hpp"
#include "exmo/core/kinematics.hpp"
#include "faults.hpp"
#include "loads.hpp"
#include "metrics.hpp"

namespace exmo {

namespace {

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
        loads_(machine, result.plant, options.load, sample_time_),
        sharing_(result.plant.pump_flow) {}

  //! The sampling period from sample.t to its set point (both given): the faults that fall due,
  //! then sensing and control, the fixture's pose and loads, and the plant's integration.
  void run(TrackingSample& sample) {
    faults_.apply_due(sample.t, hydraulics_, sensors_, result_.events);
    control(sample);
    locate(sample);
    integrate(sample);
  }

  //! After the last sample: closes the flow-sharing events.
  void finish() {
    const double last = result_.samples.back().t;
    sharing_.finish(last + sample_time_, last, result_.events);
    faults_.tell_unapplied(last, result_.events);
  }

 private:
  void control(TrackingSample& sample);
  void locate(TrackingSample& sample);
  void integrate(TrackingSample& sample);
  void note_rest(double t);

  SimulationResult& result_;
  double sample_time_;
  int substeps_;
  SupervisionLimits supervision_;
  Kinematics kinematics_;
  HydraulicPlant hydraulics_;
  PositionSensors sensors_;
  FixtureController controller_;
  detail::FaultSchedule faults_;
  detail::SampledLoads loads_;
  detail::FlowSharingEvents sharing_;
  LinkageState state_;
};

//! What the sensors read, what the controller commands, and a stop if it began one.
void ClosedLoop::control(TrackingSample& sample) {
  sample.actual = hydraulics_.lengths();
  sample.measured = sensors_.read(sample.actual);
  const bool was_running = controller_.state() == ControllerState::Running;
  const ControlOutput& output =
      controller_.step(sample.set_point, sample.measured, faults_.emergency_stop());
  sample.command = output.commands;
  if (was_running && output.state != ControllerState::Running) {
    result_.metrics.stop_time = sample.t;
    result_.events.push_back(detail::stop_event(controller_, supervision_, sample.t));
  }
  if (output.unload_pump) hydraulics_.unload_pump();
}

//! The actual and the planned tool pose, and the loads at the actual one.
void ClosedLoop::locate(TrackingSample& sample) {
  const double t = sample.t;
  if (!kinematics_.state_from_cylinders(sample.actual, state_).ok()) {
    throw std::runtime_error(fmt::format(
        "simulation: the fixture left its workspace at {:.3f} s (lengths {:.4f}, {:.4f}, "
        "{:.4f} m)",
        t, sample.actual[0], sample.actual[1], sample.actual[2]));
  }
  sample.tool = state_.tool;
  loads_.apply(state_, hydraulics_);
  Vec3 joints;
  if (!kinematics_.tool_from_cylinders(sample.set_point, joints, sample.planned_tool).ok()) {
    throw std::runtime_error(fmt::format("simulation: set point at {:.3f} s is out of reach", t));
  }
}

//! The plant's integration steps over the period, with the flow, the strokes and flow sharing.
void ClosedLoop::integrate(TrackingSample& sample) {
  SimulationMetrics& m = result_.metrics;
  double lowest_ratio = 1.0;
  for (int step = 0; step < substeps_; ++step) {
    hydraulics_.step(sample.command);
    sample.pump_flow = std::max(sample.pump_flow, hydraulics_.pump_flow());
    lowest_ratio = std::min(lowest_ratio, hydraulics_.sharing_ratio());
    m.min_length = m.min_length.cwiseMin(hydraulics_.lengths());
    m.max_length = m.max_length.cwiseMax(hydraulics_.lengths());
  }
  sample.flow_shared = lowest_ratio < 1.0 - 1e-12 && !hydraulics_.pump_unloaded();
  if (sample.flow_shared) {
    ++m.flow_sharing_periods;
    m.min_sharing_ratio = std::min(m.min_sharing_ratio, lowest_ratio);
  }
  sharing_.sample(sample.t, sample.flow_shared, lowest_ratio, result_.events);
  m.peak_pump_flow = std::max(m.peak_pump_flow, sample.pump_flow);
  note_rest(sample.t);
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
  result.gains = options.gains.value_or(default_gains(result.plant));
  const SupervisionLimits supervision =
      options.supervision.value_or(default_supervision(result.plant, limits, sample_time));
  ClosedLoop loop(machine, rows.front().cylinders, substeps, supervision, options, result);

  const auto settle_samples =
      static_cast<std::size_t>(std::ceil(options.settle_time / sample_time));
  // The online stepper's motion ends when it says so; the cap only guards against one that never
  // does, at twice the planned table.
  const std::size_t cap = 2 * rows.size() + settle_samples + 1;
  result.samples.reserve(rows.size() + settle_samples + 1);
  result.metrics.min_length = result.metrics.max_length = rows.front().cylinders;
  std::optional<std::size_t> motion_end;
  for (std::size_t k = 0; k < cap; ++k) {
    TrackingSample sample;
    sample.t = static_cast<double>(k) * sample_time;
    if (!source.next(sample.set_point) && !motion_end) motion_end = k;
    loop.run(sample);
    result.samples.push_back(sample);
    if (motion_end && k >= *motion_end + settle_samples) break;
  }
  loop.finish();

  detail::measure_tracking(result);
  detail::measure_settling(result, motion_end, options.settle_tolerance);
  std::stable_sort(
      result.events.begin(), result.events.end(),
      [](const SimulationEvent& a, const SimulationEvent& b) { return a.time < b.time; });
  return result;
}

}  // namespace exmo
