// Online time scaling of the set points: path-velocity control, after Dahl & Nielsen,
// "Torque-limited path following by online trajectory time scaling" (1990). The set-point
// source's clock advances by a rate r in [0, 1] of each sampling period, so that a drive that
// lags, a pump that cannot give the flow, or a valve at full opening slows the motion along its
// path instead of pulling the tool off it. The path is unchanged; only time stretches. The
// paper's own PTP2 law does the same for the pump (its path parameter advances by what the pump
// gives); this does it in closed loop, for any set-point source (docs/simulation.md).
#pragma once

#include "exmo/core/units.hpp"
#include "exmo/sim/control.hpp"

namespace exmo {

//! How the set-point clock's rate follows the loop.
struct TimeScalingSettings {
  bool enabled{true};
  //! The rate begins to fall when the largest tracking error passes this share of its bound
  //! (SupervisionLimits::max_tracking_error), and is 0 at `error_to`: a lagging drive is waited
  //! for long before the bound would stop the fixture.
  double error_from{0.15};
  double error_to{0.5};
  double fall_time{0.1};  //!< s, the fastest the rate falls from 1 to 0
  double rise_time{0.5};  //!< s, the fastest it rises back from 0 to 1
  //! A valve command this large is a valve at full opening: its drive has no reserve left.
  double saturated_command{0.98};
  //! s; a clock held below `held_rate` this long means a drive that cannot follow: a stop.
  double held_time{1.0};
  double held_rate{0.02};
};

//! Why the clock ran slow.
enum class ScalingCause { None, TrackingError, FlowSharing, ValveSaturation };
std::string_view name(ScalingCause cause);

//! The rate of the set-point clock, updated once per sampling period from what the loop saw in
//! the last. Falls at once with flow sharing (to the share the pump gave), with a saturated
//! valve, or as a tracking error grows; rises back at most at 1 / rise_time. Allocates nothing.
class TimeScaling {
 public:
  TimeScaling(const TimeScalingSettings& settings, const Vec3& max_tracking_error,
              double sample_time);

  //! The rate for the next period, from the last period's tracking errors (set point − measured,
  //! m), valve commands and the pump's flow-sharing ratio (1 when every valve got its demand).
  double update(const Vec3& errors, const Vec3& commands, double sharing_ratio);

  double rate() const { return rate_; }
  //! What holds the rate below 1 now (None at full rate).
  ScalingCause cause() const { return cause_; }
  //! s the rate has been below held_rate.
  double held_for() const { return held_for_; }

 private:
  TimeScalingSettings settings_;
  Vec3 max_tracking_error_;
  double sample_time_;
  double rate_{1.0};
  double ceiling_{1.0};  //!< what flow sharing and saturation allow, rising back slowly
  ScalingCause ceiling_cause_{ScalingCause::None};
  ScalingCause cause_{ScalingCause::None};
  double held_for_{0.0};
};

//! A set-point source on a scaled clock: it draws the nominal source's set points one sampling
//! period at a time, as its clock reaches them, and interpolates between them. At rate 1 it
//! gives exactly the nominal set points. It never runs ahead of the nominal source.
class ScaledSetPoints : public SetPointSource {
 public:
  explicit ScaledSetPoints(SetPointSource& nominal) : nominal_(nominal) {}
  //! The rate at which the next call advances the clock, clamped to [0, 1].
  void set_rate(double rate);
  bool next(Vec3& set_points) override;
  //! The clock, in nominal sampling periods since the start.
  double clock() const { return static_cast<double>(passed_) + phase_; }

 private:
  SetPointSource& nominal_;
  double rate_{1.0};
  Vec3 previous_{Vec3::Zero()};  //!< the nominal set point at the clock's last whole period
  Vec3 upcoming_{Vec3::Zero()};  //!< the one after it
  bool upcoming_is_last_{false};
  bool at_end_{false};
  bool started_{false};
  long passed_{0};     //!< whole nominal periods passed
  double phase_{0.0};  //!< [0, 1), the share of the period from previous_ to upcoming_
};

}  // namespace exmo
