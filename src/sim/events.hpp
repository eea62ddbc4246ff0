// Events of a simulation that are told as they happen (not installed): the controller's stop and
// the intervals of flow sharing. Faults are told by faults.hpp, settling by metrics.hpp.
#pragma once

#include <vector>

#include "exmo/sim/control.hpp"
#include "exmo/sim/simulation.hpp"

namespace exmo::detail {

//! The event of a stop the controller began at `t`: "estop" for the emergency stop, otherwise
//! "stop", naming the cause, the drive and the bound its supervision found broken.
SimulationEvent stop_event(const FixtureController& controller,
                           const SupervisionLimits& supervision, double t);

//! The intervals in which the pump limited the motion, as "flow_sharing" events: the first
//! max_listed one by one with the flow the pump gave and the deepest cut in each, then how many
//! more there were. An interval ends where the pump's flow changes (a pump_drop), so that each
//! quotes one flow.
class FlowSharingEvents {
 public:
  constexpr static int max_listed{20};

  //! The sampling period from `t`: whether the flow was shared in it, the lowest ratio, and the
  //! flow the pump gave in it (m³/s, HydraulicPlant::available_flow).
  void sample(double t, bool shared, double lowest_ratio, double pump_flow,
              std::vector<SimulationEvent>& events);
  //! After the run: closes an open interval at `end` and tells of the intervals not listed, at
  //! `last_sample` (the last sample's time).
  void finish(double end, double last_sample, std::vector<SimulationEvent>& events);

 private:
  void close(double now, std::vector<SimulationEvent>& events);

  double pump_flow_{0.0};  //!< m³/s, what the pump gave in the open interval
  bool sharing_{false};
  double since_{0.0};         //!< s, when the open interval began
  double interval_min_{1.0};  //!< the lowest sharing ratio of the open interval
  int intervals_{0};
};

}  // namespace exmo::detail
