// The metrics of a simulation computed after the run (not installed): tracking errors up to a
// stop or the end, the tool's deviation from the planned path, and the settling time.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "exmo/sim/simulation.hpp"

namespace exmo::detail {

//! The largest distance (m) of the actual tip from the planned polyline over the first `until`
//! samples.
double path_deviation(const std::vector<TrackingSample>& samples, std::size_t until);

//! Fills result.metrics' rms_error, max_error, tracking_until, path_deviation_max and
//! final_error from the samples tracked: all of them, or those before metrics.stop_time.
void measure_tracking(SimulationResult& result);

//! When the run was not stopped and its motion ended at sample `motion_end`: the settling time,
//! the first time after it from which every cylinder stays within `tolerance` (m) of its set
//! point, with a "settled" event. Nothing when it never settles.
void measure_settling(SimulationResult& result, std::optional<std::size_t> motion_end,
                      double tolerance);

//! When the run was not stopped: whether a cylinder ended more than missed_end_factor ×
//! `tolerance` (m) from `last` (the plan's last set point), the furthest in metrics.missed_end,
//! with a "not_reached" event naming every such cylinder and its distance.
void measure_end(SimulationResult& result, const Vec3& last, double tolerance);

}  // namespace exmo::detail
