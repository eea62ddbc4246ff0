#include "metrics.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

namespace exmo::detail {

//! The nearest planned segment is searched forward from the last one found, a second's samples
//! at a time, so a lagging or stopped fixture is measured against where it is on the path, not
//! where the clock says it should be, and a path that comes back near itself is not mistaken for
//! its earlier part. Nor is it mistaken for a later part: the search stops a tenth of a second
//! past the sample's own set point, since the fixture follows its set points and does not run
//! ahead of them.
double path_deviation(const std::vector<TrackingSample>& samples, std::size_t until) {
  constexpr std::size_t window = 100, lead = 10;
  if (samples.size() < 2) return 0.0;
  const std::size_t last = samples.size() - 1;
  std::size_t nearest = 0;
  double largest = 0.0;
  for (std::size_t k = 0; k < std::min(until, samples.size()); ++k) {
    const Vec2 tip(samples[k].tool.x, samples[k].tool.y);
    double best = std::numeric_limits<double>::infinity();
    const std::size_t from = std::min(nearest, last - 1);
    const std::size_t to = std::min({last, nearest + window, std::max(k + lead, from + 1)});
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

void measure_tracking(SimulationResult& result) {
  const std::vector<TrackingSample>& samples = result.samples;
  SimulationMetrics& m = result.metrics;
  // Tracking errors while the controllers were tracking: up to a stop, or to the end.
  std::size_t tracked = samples.size();
  if (m.stop_time) {
    tracked = static_cast<std::size_t>(std::lround(*m.stop_time / result.sample_time));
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
}

void measure_settling(SimulationResult& result, std::optional<std::size_t> motion_end,
                      double tolerance) {
  const std::vector<TrackingSample>& samples = result.samples;
  SimulationMetrics& m = result.metrics;
  if (m.stop_time || !motion_end) return;
  // The first time after the last set point from which every error stays within tolerance.
  std::size_t from = samples.size();
  while (from > *motion_end &&
         (samples[from - 1].set_point - samples[from - 1].actual).cwiseAbs().maxCoeff() <=
             tolerance) {
    --from;
  }
  if (from < samples.size()) {
    m.settling_time = samples[from].t - samples[*motion_end].t;
    result.events.push_back(
        {samples[from].t, "settled",
         fmt::format("every cylinder within {:.1f} mm of its last set point, {:.2f} s after it",
                     tolerance * 1e3, *m.settling_time)});
  }
}

void measure_end(SimulationResult& result, const Vec3& last, double tolerance) {
  SimulationMetrics& m = result.metrics;
  if (m.stop_time || result.samples.empty()) return;
  const Vec3 distance = (last - result.samples.back().actual).cwiseAbs();
  const double limit = missed_end_factor * tolerance;
  int worst = 0;
  if (!(distance.maxCoeff(&worst) > limit)) return;
  m.missed_end = MissedEnd{drives[worst], distance[worst], limit};
  std::string others;
  for (const Drive drive : drives) {
    if (drive == drives[worst] || !(distance[index(drive)] > limit)) continue;
    others += fmt::format("{}the {} {:.1f} mm", others.empty() ? "" : ", ", name(drive),
                          distance[index(drive)] * 1e3);
  }
  if (!others.empty()) others = " (also " + others + ")";
  result.events.push_back(
      {result.samples.back().t, "not_reached",
       fmt::format("the run did not reach its end: the {} cylinder ended {:.1f} mm from its last "
                   "set point{}, more than {:.1f} mm ({:g} × the settle tolerance of {:.1f} mm)",
                   name(drives[worst]), distance[worst] * 1e3, others, limit * 1e3,
                   missed_end_factor, tolerance * 1e3)});
}

}  // namespace exmo::detail
