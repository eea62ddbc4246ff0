#include "events.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <string>

namespace exmo::detail {

namespace {

constexpr double to_l_min{60e3};

//! What the supervision found, for a stop other than the emergency stop.
std::string stop_detail(const FixtureController& controller, const SupervisionLimits& supervision) {
  const std::string drive(name(controller.stop_drive()));
  const int i = index(controller.stop_drive());
  const double value = controller.stop_value();
  switch (controller.stop_cause()) {
    case StopCause::TrackingError:
      return fmt::format("the {} tracking error {:.1f} mm passed its bound {:.1f} mm", drive,
                         value * 1e3, supervision.max_tracking_error[i] * 1e3);
    case StopCause::StaleSensor:
      return fmt::format(
          "the {} sensor read the same for {:.2f} s while its valve was open, its commands "
          "would have moved it, or its noise should have changed the reading",
          drive, value);
    case StopCause::ImplausibleSensor:
      return fmt::format(
          "the {} sensor moved {:.1f} mm in one sample, more than the cylinder can ({:.1f} mm)",
          drive, value * 1e3, supervision.max_sensor_step[i] * 1e3);
    case StopCause::Stalled:
      return fmt::format(
          "the {} did not follow its set points: time scaling held them, and its error stayed at "
          "{:.1f} mm",
          drive, value * 1e3);
    case StopCause::EmergencyStop:
    case StopCause::None:
      break;
  }
  return "";
}

}  // namespace

SimulationEvent stop_event(const FixtureController& controller,
                           const SupervisionLimits& supervision, double t) {
  const StopCause cause = controller.stop_cause();
  if (cause == StopCause::EmergencyStop) {
    return {t, "estop", "valves closed and the pump unloaded at once"};
  }
  return {t, "stop",
          fmt::format("controlled stop ({}): {}; the valves ramp closed over {:.2f} s, then the "
                      "pump is unloaded",
                      name(cause), stop_detail(controller, supervision), supervision.stop_time)};
}

void FlowSharingEvents::sample(double t, bool shared, double lowest_ratio, double pump_flow,
                               std::vector<SimulationEvent>& events) {
  if (!shared || pump_flow != pump_flow_) close(t, events);
  if (!shared) return;
  if (!sharing_) {
    since_ = t;
    pump_flow_ = pump_flow;
  }
  sharing_ = true;
  interval_min_ = std::min(interval_min_, lowest_ratio);
}

void FlowSharingEvents::finish(double end, double last_sample,
                               std::vector<SimulationEvent>& events) {
  close(end, events);
  if (intervals_ > max_listed) {
    events.push_back(
        {last_sample, "flow_sharing",
         fmt::format("{} more intervals of flow sharing are not listed", intervals_ - max_listed)});
  }
}

void FlowSharingEvents::close(double now, std::vector<SimulationEvent>& events) {
  if (!sharing_) return;
  if (++intervals_ <= max_listed) {
    // Whole percents, but a cut to 99.6% is not written as 100%.
    const double percent = interval_min_ * 100.0;
    events.push_back(
        {since_, "flow_sharing",
         fmt::format("until {:.2f} s the valves asked for more than the pump gave ({:.1f} "
                     "l/min); flow sharing cut every valve's flow to {}% at most",
                     now, pump_flow_ * to_l_min,
                     percent < 99.5 ? fmt::format("{:.0f}", percent)
                                    : fmt::format("{:.1f}", std::min(percent, 99.9)))});
  }
  sharing_ = false;
  interval_min_ = 1.0;
}

}  // namespace exmo::detail
