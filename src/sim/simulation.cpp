#include "exmo/sim/simulation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "exmo/core/kinematics.hpp"

namespace exmo {

namespace {

using json = nlohmann::json;

constexpr double gravity{9.81};        // m/s²
constexpr double at_rest_speed{1e-6};  // m/s, slower than this is standing still
constexpr int max_sharing_events{20};  // intervals of flow sharing listed one by one
constexpr double to_l_min{60e3};

void check_options(const SimulationOptions& options) {
  if (!(options.settle_time >= 0.0) || !std::isfinite(options.settle_time)) {
    throw std::invalid_argument(fmt::format(
        "simulation.settle_time must be a finite time >= 0 s, got {}", options.settle_time));
  }
  if (!(options.settle_tolerance > 0.0)) {
    throw std::invalid_argument(fmt::format(
        "simulation.settle_tolerance must be positive, got {} m", options.settle_tolerance));
  }
  for (std::size_t k = 0; k < options.faults.size(); ++k) {
    const Fault& fault = options.faults[k];
    if (!(fault.at >= 0.0) || !std::isfinite(fault.at)) {
      throw std::invalid_argument(
          fmt::format("faults[{}].at must be a time >= 0 s, got {}", k, fault.at));
    }
    if (fault.kind == FaultKind::PumpDrop && !(fault.fraction >= 0.0 && fault.fraction <= 1.0)) {
      throw std::invalid_argument(fmt::format(
          "faults[{}].fraction must lie in [0, 1] (the share of the pump's flow left), got {}", k,
          fault.fraction));
    }
    if (fault.kind == FaultKind::SensorJump && !std::isfinite(fault.offset)) {
      throw std::invalid_argument(fmt::format("faults[{}].offset must be finite", k));
    }
  }
  if (options.load.cutting_resistance < 0.0 || !std::isfinite(options.load.cutting_resistance)) {
    throw std::invalid_argument(
        fmt::format("simulation.load.cutting_resistance must be >= 0 N/m, got {}",
                    options.load.cutting_resistance));
  }
}

std::string describe(const Fault& fault) {
  const std::string drive(name(fault.drive));
  switch (fault.kind) {
    case FaultKind::PumpDrop:
      return fmt::format("pump_drop: the pump gives {:.0f}% of its flow from now on",
                         fault.fraction * 100.0);
    case FaultKind::SensorFreeze:
      return fmt::format("sensor_freeze: the {} sensor repeats its last reading", drive);
    case FaultKind::SensorJump:
      return fmt::format("sensor_jump: the {} sensor reads {:.1f} mm off", drive,
                         fault.offset * 1e3);
    case FaultKind::ValveStuck:
      return fmt::format("valve_stuck: the {} valve's spool sticks where it is", drive);
    case FaultKind::EmergencyStop:
      return "estop: the emergency stop is pressed";
  }
  return "";
}

//! What each cylinder must push with (N, + extends) to carry the fixture's weight and the cutting
//! resistance at this state, by virtual work: Q = −∂V/∂θ + J_xyᵀ·F_cut, F_i = −Q_i / (dL_i/dθ_i).
CylinderForces cylinder_loads(const Machine& machine, const PlantParameters& plant,
                              const LoadModel& load, const LinkageState& state,
                              const Vec2& tip_velocity) {
  const Vec3& q = state.joints;
  const Vec2 arm_pin = machine.boom_length * Vec2(std::cos(q[0]), std::sin(q[0]));
  const Vec2 bucket_pin =
      arm_pin + machine.arm_length * Vec2(std::cos(q[0] + q[1]), std::sin(q[0] + q[1]));
  const Vec2 tip(state.tool.x, state.tool.y);
  const std::array<Vec2, 3> pivots{Vec2::Zero(), arm_pin, bucket_pin};
  const std::array<Vec2, 3> centres{arm_pin / 2.0, (arm_pin + bucket_pin) / 2.0,
                                    (bucket_pin + tip) / 2.0};
  Vec3 generalized = Vec3::Zero();
  if (load.gravity) {
    // Turning joint j turns every body after it about pivot j: ∂y_c/∂θ_j = x_c − x_pivot.
    for (int j = 0; j < 3; ++j) {
      for (int k = j; k < 3; ++k) {
        generalized[j] -= gravity * plant.masses[k] * (centres[k].x() - pivots[j].x());
      }
    }
  }
  const double depth = machine.ground_y - tip.y();
  const double speed = tip_velocity.norm();
  if (load.cutting_resistance > 0.0 && depth > 0.0 && speed > at_rest_speed) {
    const Vec2 force = -load.cutting_resistance * depth * tip_velocity / speed;
    generalized += state.tool_jacobian.topRows<2>().transpose() * force;
  }
  return -generalized.cwiseQuotient(state.length_rates);
}

//! The largest distance of the actual tip from the planned polyline. The nearest planned segment
//! is searched forward from the last one found, a second's samples at a time, so a lagging or
//! stopped fixture is measured against where it is on the path, not where the clock says it
//! should be, and a path that comes back near itself is not mistaken for its earlier part.
double path_deviation(const std::vector<TrackingSample>& samples, std::size_t until) {
  constexpr std::size_t window = 100;
  if (samples.size() < 2) return 0.0;
  const std::size_t last = samples.size() - 1;
  std::size_t nearest = 0;
  double largest = 0.0;
  for (std::size_t k = 0; k < std::min(until, samples.size()); ++k) {
    const Vec2 tip(samples[k].tool.x, samples[k].tool.y);
    double best = std::numeric_limits<double>::infinity();
    const std::size_t from = std::min(nearest, last - 1);
    const std::size_t to = std::min(last, nearest + window);
    for (std::size_t j = from; j < std::max(to, from + 1); ++j) {
      const Vec2 a(samples[j].planned_tool.x, samples[j].planned_tool.y);
      const Vec2 b(samples[j + 1].planned_tool.x, samples[j + 1].planned_tool.y);
      const Vec2 ab = b - a;
      const double share =
          ab.squaredNorm() > 0.0 ? std::clamp((tip - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
      const double distance = (tip - a - share * ab).norm();
      if (distance <= best) {  // the latest of equals, so a dwell is passed
        best = distance;
        nearest = j;
      }
    }
    largest = std::max(largest, best);
  }
  return largest;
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
  const PlantParameters& plant = result.plant;
  const double sample_time = table.sample_time;
  result.sample_time = sample_time;
  const int substeps = integration_steps_per_sample(plant, sample_time);
  result.gains = options.gains.value_or(default_gains(plant));
  const SupervisionLimits supervision =
      options.supervision.value_or(default_supervision(plant, limits, sample_time));

  const Kinematics kinematics(machine);
  HydraulicPlant hydraulics(plant, rows.front().cylinders);
  PositionSensors sensors(plant, options.seed);
  FixtureController controller(result.gains, plant, supervision, sample_time,
                               options.velocity_feedforward);

  std::vector<Fault> faults = options.faults;
  std::stable_sort(faults.begin(), faults.end(),
                   [](const Fault& a, const Fault& b) { return a.at < b.at; });
  std::size_t next_fault = 0;
  bool emergency_stop = false;

  const auto settle_samples =
      static_cast<std::size_t>(std::ceil(options.settle_time / sample_time));
  // The online stepper's motion ends when it says so; the cap only guards against one that never
  // does, at twice the planned table.
  const std::size_t cap = 2 * rows.size() + settle_samples + 1;
  result.samples.reserve(rows.size() + settle_samples + 1);

  SimulationMetrics& m = result.metrics;
  m.min_length = m.max_length = rows.front().cylinders;
  std::optional<std::size_t> motion_end;
  bool sharing = false;
  double sharing_since = 0.0;
  double sharing_interval_min = 1.0;
  int sharing_intervals = 0;
  const auto close_sharing = [&](double now) {
    if (!sharing) return;
    if (++sharing_intervals <= max_sharing_events) {
      result.events.push_back(
          {sharing_since, "flow_sharing",
           fmt::format("until {:.2f} s the valves asked for more than the pump gave ({:.1f} "
                       "l/min); flow sharing cut every valve's flow to {:.0f}% at most",
                       now, plant.pump_flow * to_l_min, sharing_interval_min * 100.0)});
    }
    sharing = false;
    sharing_interval_min = 1.0;
  };

  LinkageState state;
  Vec2 last_tip = Vec2::Zero();
  for (std::size_t k = 0; k < cap; ++k) {
    const double t = static_cast<double>(k) * sample_time;
    TrackingSample sample;
    sample.t = t;
    if (!source.next(sample.set_point) && !motion_end) motion_end = k;
    while (next_fault < faults.size() && faults[next_fault].at <= t + 1e-9) {
      const Fault& fault = faults[next_fault++];
      switch (fault.kind) {
        case FaultKind::PumpDrop:
          hydraulics.set_pump_fraction(fault.fraction);
          break;
        case FaultKind::SensorFreeze:
          sensors.freeze(fault.drive);
          break;
        case FaultKind::SensorJump:
          sensors.jump(fault.drive, fault.offset);
          break;
        case FaultKind::ValveStuck:
          hydraulics.stick_valve(fault.drive);
          break;
        case FaultKind::EmergencyStop:
          emergency_stop = true;
          break;
      }
      result.events.push_back({t, "fault", describe(fault)});
    }

    sample.actual = hydraulics.lengths();
    sample.measured = sensors.read(sample.actual);
    const bool was_running = controller.state() == ControllerState::Running;
    const ControlOutput& output =
        controller.step(sample.set_point, sample.measured, emergency_stop);
    sample.command = output.commands;
    if (was_running && output.state != ControllerState::Running) {
      m.stop_time = t;
      const StopCause cause = controller.stop_cause();
      const std::string drive(name(controller.stop_drive()));
      const double value = controller.stop_value();
      std::string detail;
      switch (cause) {
        case StopCause::TrackingError:
          detail = fmt::format(
              "the {} tracking error {:.1f} mm passed its bound {:.1f} mm", drive, value * 1e3,
              supervision.max_tracking_error[index(controller.stop_drive())] * 1e3);
          break;
        case StopCause::StaleSensor:
          detail = fmt::format("the {} sensor read the same for {:.2f} s while its valve was open",
                               drive, value);
          break;
        case StopCause::ImplausibleSensor:
          detail = fmt::format(
              "the {} sensor moved {:.1f} mm in one sample, more than the cylinder can ({:.1f} mm)",
              drive, value * 1e3,
              supervision.max_sensor_step[index(controller.stop_drive())] * 1e3);
          break;
        case StopCause::EmergencyStop:
        case StopCause::None:
          break;
      }
      if (cause == StopCause::EmergencyStop) {
        result.events.push_back({t, "estop", "valves closed and the pump unloaded at once"});
      } else {
        result.events.push_back(
            {t, "stop",
             fmt::format("controlled stop ({}): {}; the valves ramp closed over {:.2f} s, then the "
                         "pump is unloaded",
                         name(cause), detail, supervision.stop_time)});
      }
    }
    if (output.unload_pump) hydraulics.unload_pump();

    if (!kinematics.state_from_cylinders(sample.actual, state).ok()) {
      throw std::runtime_error(fmt::format(
          "simulation: the fixture left its workspace at {:.3f} s (lengths {:.4f}, {:.4f}, "
          "{:.4f} m)",
          t, sample.actual[0], sample.actual[1], sample.actual[2]));
    }
    sample.tool = state.tool;
    const Vec2 tip(state.tool.x, state.tool.y);
    if (options.load.gravity || options.load.cutting_resistance > 0.0) {
      const Vec2 tip_velocity = k == 0 ? Vec2::Zero() : Vec2((tip - last_tip) / sample_time);
      hydraulics.set_loads(cylinder_loads(machine, plant, options.load, state, tip_velocity));
    }
    last_tip = tip;
    Vec3 joints;
    if (!kinematics.tool_from_cylinders(sample.set_point, joints, sample.planned_tool).ok()) {
      throw std::runtime_error(fmt::format("simulation: set point at {:.3f} s is out of reach", t));
    }

    double lowest_ratio = 1.0;
    for (int step = 0; step < substeps; ++step) {
      hydraulics.step(output.commands);
      sample.pump_flow = std::max(sample.pump_flow, hydraulics.pump_flow());
      lowest_ratio = std::min(lowest_ratio, hydraulics.sharing_ratio());
      m.min_length = m.min_length.cwiseMin(hydraulics.lengths());
      m.max_length = m.max_length.cwiseMax(hydraulics.lengths());
    }
    sample.flow_shared = lowest_ratio < 1.0 - 1e-12 && !hydraulics.pump_unloaded();
    if (sample.flow_shared) {
      ++m.flow_sharing_periods;
      m.min_sharing_ratio = std::min(m.min_sharing_ratio, lowest_ratio);
      if (!sharing) sharing_since = t;
      sharing = true;
      sharing_interval_min = std::min(sharing_interval_min, lowest_ratio);
    } else {
      close_sharing(t);
    }
    m.peak_pump_flow = std::max(m.peak_pump_flow, sample.pump_flow);
    if (m.stop_time && !m.rest_time &&
        hydraulics.velocities().cwiseAbs().maxCoeff() < at_rest_speed) {
      m.rest_time = t + sample_time;
      result.events.push_back({*m.rest_time, "at_rest",
                               fmt::format("every cylinder at rest, {:.2f} s after the stop",
                                           *m.rest_time - *m.stop_time)});
    }
    result.samples.push_back(sample);
    if (motion_end && k >= *motion_end + settle_samples) break;
  }
  close_sharing(result.samples.back().t + sample_time);
  if (sharing_intervals > max_sharing_events) {
    result.events.push_back({result.samples.back().t, "flow_sharing",
                             fmt::format("{} more intervals of flow sharing are not listed",
                                         sharing_intervals - max_sharing_events)});
  }

  // Tracking errors while the controllers were tracking: up to a stop, or to the end.
  const std::vector<TrackingSample>& samples = result.samples;
  std::size_t tracked = samples.size();
  if (m.stop_time) {
    tracked = static_cast<std::size_t>(std::lround(*m.stop_time / sample_time));
  }
  m.tracking_until = tracked == 0 ? 0.0 : samples[tracked - 1].t;
  Vec3 squares = Vec3::Zero();
  for (std::size_t k = 0; k < tracked; ++k) {
    const Vec3 error = (samples[k].set_point - samples[k].actual).cwiseAbs();
    squares += error.cwiseProduct(error);
    m.max_error = m.max_error.cwiseMax(error);
  }
  if (tracked > 0) m.rms_error = (squares / static_cast<double>(tracked)).cwiseSqrt();
  m.path_deviation_max = path_deviation(samples, tracked);
  m.final_error = samples.back().set_point - samples.back().actual;

  if (!m.stop_time && motion_end) {
    // The first time after the last set point from which every error stays within tolerance.
    std::size_t from = samples.size();
    while (from > *motion_end &&
           (samples[from - 1].set_point - samples[from - 1].actual).cwiseAbs().maxCoeff() <=
               options.settle_tolerance) {
      --from;
    }
    if (from < samples.size()) {
      m.settling_time = samples[from].t - samples[*motion_end].t;
      result.events.push_back(
          {samples[from].t, "settled",
           fmt::format("every cylinder within {:.1f} mm of its last set point, {:.2f} s after it",
                       options.settle_tolerance * 1e3, *m.settling_time)});
    }
  }
  std::stable_sort(
      result.events.begin(), result.events.end(),
      [](const SimulationEvent& a, const SimulationEvent& b) { return a.time < b.time; });
  return result;
}

}  // namespace exmo
