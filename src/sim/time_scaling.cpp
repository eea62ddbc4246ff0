#include "exmo/sim/time_scaling.hpp"

#include <algorithm>
#include <cmath>

namespace exmo {

std::string_view name(ScalingCause cause) {
  switch (cause) {
    case ScalingCause::None:
      return "none";
    case ScalingCause::TrackingError:
      return "tracking error";
    case ScalingCause::FlowSharing:
      return "flow sharing";
    case ScalingCause::ValveSaturation:
      return "a valve at full opening";
  }
  return "";
}

TimeScaling::TimeScaling(const TimeScalingSettings& settings, const Vec3& max_tracking_error,
                         double sample_time)
    : settings_(settings), max_tracking_error_(max_tracking_error), sample_time_(sample_time) {}

double TimeScaling::update(const Vec3& errors, const Vec3& commands, double sharing_ratio) {
  if (!settings_.enabled) return rate_;
  // Flow sharing and saturation lower a ceiling at once, by as much as the motion must slow:
  // the valves' demand scales with the rate, so the rate times the pump's share of the demand
  // is what the pump can feed. The ceiling then rises back slowly, so the rate does not hunt.
  const double rise = sample_time_ / settings_.rise_time;
  ceiling_ = std::min(1.0, ceiling_ + rise);
  if (sharing_ratio < 1.0 - 1e-9) {
    ceiling_ = std::min(ceiling_, rate_ * sharing_ratio);
    ceiling_cause_ = ScalingCause::FlowSharing;
  } else if (commands.cwiseAbs().maxCoeff() >= settings_.saturated_command) {
    ceiling_ = std::min(ceiling_, rate_ * (1.0 - rise));
    ceiling_cause_ = ScalingCause::ValveSaturation;
  }
  // The tracking error: full rate below error_from of the bound, none from error_to.
  const double error_share = errors.cwiseAbs().cwiseQuotient(max_tracking_error_).maxCoeff();
  const double by_error = std::clamp(
      (settings_.error_to - error_share) / (settings_.error_to - settings_.error_from), 0.0, 1.0);
  const double target = std::min(by_error, ceiling_);
  const double fall = sample_time_ / settings_.fall_time;
  rate_ = std::clamp(target, rate_ - fall, rate_ + rise);
  cause_ = rate_ >= 1.0           ? ScalingCause::None
           : by_error <= ceiling_ ? ScalingCause::TrackingError
                                  : ceiling_cause_;
  held_for_ = rate_ < settings_.held_rate ? held_for_ + sample_time_ : 0.0;
  return rate_;
}

void ScaledSetPoints::set_rate(double rate) { rate_ = std::clamp(rate, 0.0, 1.0); }

bool ScaledSetPoints::next(Vec3& set_points) {
  if (!started_) {
    started_ = true;
    at_end_ = !nominal_.next(previous_);
    upcoming_ = previous_;
    if (!at_end_) upcoming_is_last_ = !nominal_.next(upcoming_);
    set_points = previous_;
    return !at_end_;
  }
  phase_ += rate_;
  while (phase_ >= 1.0 && !at_end_) {
    phase_ -= 1.0;
    ++passed_;
    previous_ = upcoming_;
    if (upcoming_is_last_) {
      at_end_ = true;
    } else {
      upcoming_is_last_ = !nominal_.next(upcoming_);
    }
  }
  if (at_end_) phase_ = 0.0;
  set_points = previous_ + phase_ * (upcoming_ - previous_);
  return !at_end_;
}

}  // namespace exmo
