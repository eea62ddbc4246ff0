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
  const double value = controller.stop_value();
  const double limit = controller.stop_limit();
  switch (controller.stop_evidence()) {
    case StopEvidence::TrackingBound:
      return fmt::format("the {} tracking error {:.1f} mm passed its bound {:.1f} mm", drive,
                         value * 1e3, limit * 1e3);
    case StopEvidence::FirstReading:
      return fmt::format(
          "the {} sensor's first reading is {:.1f} mm from the first set point, where the "
          "fixture stands (more than {:.2f} mm)",
          drive, value * 1e3, limit * 1e3);
    case StopEvidence::BeyondValve:
      if (controller.stop_cause() == StopCause::SensorJump) {
        return fmt::format(
            "the {} sensor read {:.1f} mm beyond where its valve's flow lets the cylinder be, "
            "more than any valve can move it in one sample ({:.1f} mm)",
            drive, value * 1e3, limit * 1e3);
      }
      if (controller.stop_cause() == StopCause::StaleSensor) {
        return fmt::format(
            "the {} sensor read the same for {:.2f} s while its valve's flow moved the cylinder "
            "{:.2f} mm beyond the reading",
            drive, controller.stop_unchanged_for(), value * 1e3);
      }
      return fmt::format(
          "the {} cylinder was {:.2f} mm beyond where its valve's command lets it be (its flow "
          "within {:.0f}%, the pump's share, the load's pressure and the readings' {:.2f} mm)",
          drive, value * 1e3, supervision.valve_margin * 100.0, supervision.reading_bound * 1e3);
    case StopEvidence::NoNoise:
      return fmt::format(
          "the {} sensor read exactly the same for {:.2f} s, which its noise rules out (after "
          "{:.2f} s)",
          drive, value, limit);
    case StopEvidence::NoPumpFlow:
      return fmt::format(
          "the pump gave {:.0f}% of the flow the valves asked for, less than {:.0f}%, for {:.2f} s",
          value * 100.0, limit * 100.0, supervision.pump_lost_time);
    case StopEvidence::HeldClock:
      return fmt::format(
          "the {} did not follow its set points: time scaling held them, and its error stayed at "
          "{:.1f} mm",
          drive, value * 1e3);
    case StopEvidence::None:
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
