#include "faults.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace exmo::detail {

void check_faults(const std::vector<Fault>& faults) {
  for (std::size_t k = 0; k < faults.size(); ++k) {
    const Fault& fault = faults[k];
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

FaultSchedule::FaultSchedule(std::vector<Fault> faults) : faults_(std::move(faults)) {
  std::stable_sort(faults_.begin(), faults_.end(),
                   [](const Fault& a, const Fault& b) { return a.at < b.at; });
}

void FaultSchedule::apply_due(double t, HydraulicPlant& hydraulics, PositionSensors& sensors,
                              std::vector<SimulationEvent>& events) {
  // A fault at a sample's time, give or take rounding, falls due in that sample.
  while (next_ < faults_.size() && faults_[next_].at <= t + 1e-9) {
    const Fault& fault = faults_[next_++];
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
        emergency_stop_ = true;
        break;
    }
    events.push_back({t, "fault", describe(fault)});
  }
}

void FaultSchedule::tell_unapplied(double end, std::vector<SimulationEvent>& events) const {
  for (std::size_t k = next_; k < faults_.size(); ++k) {
    events.push_back({end, "warning",
                      fmt::format("a fault at {:.3f} s was not applied: the run ended at {:.3f} s "
                                  "({})",
                                  faults_[k].at, end, describe(faults_[k]))});
  }
}

}  // namespace exmo::detail
