#include "exmo/sim/hydraulics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace exmo {

PlantParameters plant_parameters(const Machine& machine) {
  const Hydraulics& h = machine.hydraulics;
  if (machine.coordinates == Space::Joints) {
    throw MachineError("joints",
                       fmt::format("machine '{}' is driven in joint angles and has no cylinders: "
                                   "a simulation needs the cylinder geometry, bores and rods and "
                                   "a hydraulics section (docs/urdf.md)",
                                   machine.name));
  }
  if (!h.given) {
    throw MachineError("hydraulics",
                       fmt::format("machine '{}' has no hydraulics: a simulation needs its "
                                   "pump_flow, max_speed and the cylinders' bores and rods",
                                   machine.name));
  }
  PlantParameters p;
  p.pump_flow = h.pump_flow_m3s;
  for (const Drive drive : drives) {
    const int i = index(drive);
    const Cylinder& cylinder = machine.cylinder(drive);
    p.extend_area[i] = cylinder.piston_area();
    p.retract_area[i] = cylinder.annulus_area();
    p.min_length[i] = cylinder.min_length;
    p.max_length[i] = cylinder.max_length;
    p.valve_flow[i] = default_valve_reserve * p.extend_area[i] * h.max_speed[i];
  }
  if (h.valve_flow) p.valve_flow = *h.valve_flow;
  if (h.max_pressure) p.max_pressure = *h.max_pressure;
  if (h.valve_time_constant) p.valve_time_constant = *h.valve_time_constant;
  if (h.valve_dead_band) p.valve_dead_band = *h.valve_dead_band;
  if (h.sensor_resolution) p.sensor_resolution = *h.sensor_resolution;
  if (h.sensor_noise) p.sensor_noise = *h.sensor_noise;
  if (h.transport_delay) p.transport_delay = *h.transport_delay;
  p.masses = machine.masses;
  return p;
}

double flow_sharing_ratio(const Vec3& demanded_flows, double available_flow) {
  const double total = demanded_flows.cwiseAbs().sum();
  if (total <= available_flow || total <= 0.0) return 1.0;
  return std::max(available_flow, 0.0) / total;
}

Valves::Valves(const PlantParameters& parameters) : parameters_(parameters) {
  delayed_.fill(Vec3::Zero());  // Eigen leaves a default-constructed vector uninitialized
  if (!(parameters.integration_step > 0.0)) {
    throw std::invalid_argument(
        fmt::format("integration step must be positive, got {} s", parameters.integration_step));
  }
  spool_blend_ = 1.0 - std::exp(-parameters.integration_step / parameters.valve_time_constant);
  delay_steps_ =
      static_cast<int>(std::lround(parameters.transport_delay / parameters.integration_step));
  if (delay_steps_ > max_delay_steps) {
    throw std::invalid_argument(
        fmt::format("hydraulics.transport_delay: {} s is more than the {} s the plant can hold",
                    parameters.transport_delay, max_delay_steps * parameters.integration_step));
  }
}

void Valves::step(const Vec3& commands) {
  Vec3 command = commands;
  if (delay_steps_ > 0) {
    command = delayed_[delay_head_];
    delayed_[delay_head_] = commands;
    delay_head_ = (delay_head_ + 1) % delay_steps_;
  }
  for (int i = 0; i < 3; ++i) {
    if (!stuck_[i]) spools_[i] += spool_blend_ * (std::clamp(command[i], -1.0, 1.0) - spools_[i]);
  }
}

Vec3 Valves::flows() const {
  const PlantParameters& p = parameters_;
  Vec3 flows;
  for (int i = 0; i < 3; ++i) {
    const double open =
        std::max(0.0, std::abs(spools_[i]) - p.valve_dead_band) / (1.0 - p.valve_dead_band);
    flows[i] = std::copysign(open * p.valve_flow[i], spools_[i]);
  }
  return flows;
}

Vec3 Valves::velocities() const {
  const Vec3 q = flows();
  Vec3 v;
  for (int i = 0; i < 3; ++i) {
    v[i] = q[i] / (q[i] > 0.0 ? parameters_.extend_area[i] : parameters_.retract_area[i]);
  }
  return v;
}

double load_flow_share(const PlantParameters& plant, int i, double force, bool extending) {
  // A load against the motion takes pressure; the nearer it is to the relief setting, the less
  // flow the pump can push through the valve.
  const double opposing = extending ? std::max(0.0, force) / plant.extend_area[i]
                                    : std::max(0.0, -force) / plant.retract_area[i];
  return std::sqrt(std::max(0.0, 1.0 - opposing / plant.max_pressure));
}

HydraulicPlant::HydraulicPlant(const PlantParameters& parameters, const Vec3& lengths)
    : parameters_(parameters), valves_(parameters), lengths_(lengths) {}

void HydraulicPlant::step(const Vec3& commands) {
  valves_.step(commands);
  const PlantParameters& p = parameters_;
  const Vec3& spools = valves_.spools();
  Vec3 demand = valves_.flows();
  for (int i = 0; i < 3; ++i) demand[i] *= load_flow_share(p, i, loads_[i], spools[i] > 0.0);
  sharing_ratio_ = flow_sharing_ratio(demand, available_flow());
  pump_flow_ = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double flow = demand[i] * sharing_ratio_;
    pump_flow_ += std::abs(flow);
    velocities_[i] = flow / (flow > 0.0 ? p.extend_area[i] : p.retract_area[i]);
    const double next = lengths_[i] + velocities_[i] * p.integration_step;
    // The stroke ends are hard stops: the piston rests there, the flow goes over the relief.
    const double stopped = std::clamp(next, p.min_length[i], p.max_length[i]);
    if (stopped != next) velocities_[i] = 0.0;
    lengths_[i] = stopped;
  }
}

PositionSensors::PositionSensors(const PlantParameters& parameters, unsigned seed)
    : resolution_(parameters.sensor_resolution),
      noise_sigma_(std::max(parameters.sensor_noise, 0.0)),
      random_(seed) {}

Vec3 PositionSensors::read(const Vec3& lengths) {
  for (int i = 0; i < 3; ++i) {
    if (frozen_[i] && started_) continue;
    double value = lengths[i] + offsets_[i];
    if (noise_sigma_ > 0.0) value += noise_sigma_ * standard_(random_);
    if (resolution_ > 0.0) value = std::round(value / resolution_) * resolution_;
    last_[i] = value;
  }
  started_ = true;
  return last_;
}

std::string_view name(FaultKind kind) {
  switch (kind) {
    case FaultKind::PumpDrop:
      return "pump_drop";
    case FaultKind::SensorFreeze:
      return "sensor_freeze";
    case FaultKind::SensorJump:
      return "sensor_jump";
    case FaultKind::ValveStuck:
      return "valve_stuck";
    case FaultKind::EmergencyStop:
      return "estop";
  }
  return "";
}

std::optional<FaultKind> fault_kind(std::string_view text) {
  for (const FaultKind kind : {FaultKind::PumpDrop, FaultKind::SensorFreeze, FaultKind::SensorJump,
                               FaultKind::ValveStuck, FaultKind::EmergencyStop}) {
    if (name(kind) == text) return kind;
  }
  return std::nullopt;
}

int integration_steps_per_sample(const PlantParameters& plant, double sample_time) {
  const int steps = static_cast<int>(std::lround(sample_time / plant.integration_step));
  if (steps < 1 || std::abs(steps * plant.integration_step - sample_time) > 1e-9) {
    throw std::invalid_argument(
        fmt::format("sample_time {} s must be a whole number of integration steps of {} s",
                    sample_time, plant.integration_step));
  }
  return steps;
}

}  // namespace exmo
