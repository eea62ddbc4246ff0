// The faults of a simulation (not installed): checked, described, and applied to the plant and
// the sensors when they fall due.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "exmo/sim/hydraulics.hpp"
#include "exmo/sim/simulation.hpp"

namespace exmo::detail {

//! Throws std::invalid_argument naming the first fault whose time, fraction or offset is out of
//! range (`faults[k].at`, ...).
void check_faults(const std::vector<Fault>& faults);

//! What a fault does, for its event: "sensor_freeze: the boom sensor repeats its last reading".
std::string describe(const Fault& fault);

//! A simulation's faults in the order they fall due (faults at the same time in the order given).
class FaultSchedule {
 public:
  explicit FaultSchedule(std::vector<Fault> faults);

  //! Applies every fault due at `t` (s) that has not been applied yet, each with a "fault" event.
  void apply_due(double t, HydraulicPlant& hydraulics, PositionSensors& sensors,
                 std::vector<SimulationEvent>& events);
  //! After the run, which ended at `end` (s): a "warning" event for each fault timed after it,
  //! which never fell due.
  void tell_unapplied(double end, std::vector<SimulationEvent>& events) const;
  //! Whether an emergency stop fault has been applied.
  bool emergency_stop() const { return emergency_stop_; }

 private:
  std::vector<Fault> faults_;
  std::size_t next_{0};
  bool emergency_stop_{false};
};

}  // namespace exmo::detail
