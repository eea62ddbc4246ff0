#include "exmo/core/timing.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "exmo/core/error.hpp"
#include "exmo/core/timing/time_optimal.hpp"
#include "exmo/core/timing/timed_path.hpp"

namespace exmo {
namespace {

constexpr double infinity = std::numeric_limits<double>::infinity();
//! Appends a rest-to-rest trapezoid (or triangle) in ṡ over [start, end].
void append_trapezoid(std::vector<double>& grid, std::vector<double>& sdot_squared, double start,
                      double end, double cruise_sdot, double ramp_sddot) {
  const double length = end - start;
  const double ramp = cruise_sdot * cruise_sdot / (2.0 * ramp_sddot);
  if (grid.empty() || grid.back() != start) {
    grid.push_back(start);
    sdot_squared.push_back(0.0);
  }
  if (2.0 * ramp < length) {
    grid.insert(grid.end(), {start + ramp, end - ramp, end});
    sdot_squared.insert(sdot_squared.end(),
                        {cruise_sdot * cruise_sdot, cruise_sdot * cruise_sdot, 0.0});
  } else {
    grid.insert(grid.end(), {start + 0.5 * length, end});
    sdot_squared.insert(sdot_squared.end(), {ramp_sddot * length, 0.0});
  }
}

}  // namespace

CylinderLimits CylinderLimits::from(const Machine& machine) {
  if (!machine.hydraulics.given) {
    throw Error(ErrorKind::Value,
                fmt::format("machine '{}' has no hydraulics: no cylinder limits to plan against",
                            machine.name));
  }
  CylinderLimits limits = areas_of(machine);
  limits.max_speed = machine.hydraulics.max_speed;
  limits.max_acceleration = machine.hydraulics.max_acceleration;
  limits.pump_flow_m3s = machine.hydraulics.pump_flow_m3s;
  return limits;
}

double CylinderLimits::flow(const Vec3& rates) const {
  double total = 0.0;
  for (int i = 0; i < 3; ++i) {
    total += (rates[i] >= 0.0 ? extend_area[i] : retract_area[i]) * std::abs(rates[i]);
  }
  return total;
}

CylinderLimits CylinderLimits::areas_of(const Machine& machine) {
  CylinderLimits limits;
  for (int i = 0; i < 3; ++i) {
    limits.extend_area[i] = machine.cylinders[i].piston_area();
    limits.retract_area[i] = machine.cylinders[i].annulus_area();
  }
  return limits;
}

StraightCaps straight_caps(const Vec3& chord, const CylinderLimits& limits) {
  StraightCaps caps{infinity, infinity};
  for (int i = 0; i < 3; ++i) {
    const double magnitude = std::abs(chord[i]);
    if (magnitude == 0.0) continue;
    caps.max_sdot = std::min(caps.max_sdot, limits.max_speed[i] / magnitude);
    caps.max_sddot = std::min(caps.max_sddot, limits.max_acceleration[i] / magnitude);
  }
  const double flow_per_sdot = limits.flow(chord);
  if (limits.pump_flow_m3s > 0.0 && flow_per_sdot > 0.0) {
    caps.max_sdot = std::min(caps.max_sdot, limits.pump_flow_m3s / flow_per_sdot);
  }
  return caps;
}

TimeLaw TimeLaw::from_grid(std::vector<double> grid, std::vector<double> sdot_squared) {
  const std::size_t n = grid.size();
  if (n < 2 || sdot_squared.size() != n) {
    throw Error(
        ErrorKind::Value,
        fmt::format("a time law needs at least 2 grid points with one sdot² each, got {} and {}", n,
                    sdot_squared.size()));
  }
  TimeLaw law;
  law.times_.assign(n, 0.0);
  law.sddot_.assign(n - 1, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    if (!(sdot_squared[k] >= 0.0) || !std::isfinite(sdot_squared[k]) || !std::isfinite(grid[k])) {
      throw Error(ErrorKind::Value, fmt::format("time law grid point {}: sdot² = {} at s = {}", k,
                                                sdot_squared[k], grid[k]));
    }
    if (k == 0) continue;
    const double delta = grid[k] - grid[k - 1];
    if (delta < 0.0) {
      throw Error(ErrorKind::Value,
                  fmt::format("time law grid point {}: s = {} goes back", k, grid[k]));
    }
    if (delta == 0.0) {  // ṡ jumps here; no time passes
      law.times_[k] = law.times_[k - 1];
      continue;
    }
    const double sdot_sum = std::sqrt(sdot_squared[k - 1]) + std::sqrt(sdot_squared[k]);
    if (!(sdot_sum > 0.0)) {
      throw Error(
          ErrorKind::Value,
          fmt::format(
              "time law grid points {} and {} (s = {} to {}) both rest: the path is not traversed",
              k - 1, k, grid[k - 1], grid[k]));
    }
    law.sddot_[k - 1] = (sdot_squared[k] - sdot_squared[k - 1]) / (2.0 * delta);
    law.times_[k] = law.times_[k - 1] + 2.0 * delta / sdot_sum;
  }
  law.grid_ = std::move(grid);
  law.sdot_squared_ = std::move(sdot_squared);
  return law;
}

TimeLaw::Sample TimeLaw::evaluate(double t) const {
  const std::size_t intervals = sddot_.size();
  const double clamped = std::clamp(t, 0.0, duration());
  const auto after = std::upper_bound(times_.begin(), times_.end(), clamped);
  std::size_t k =
      after == times_.begin() ? 0 : static_cast<std::size_t>(after - times_.begin()) - 1;
  k = std::min(k, intervals - 1);
  const double tau = clamped - times_[k];
  const double u = sddot_[k];
  const double sdot_start = std::sqrt(sdot_squared_[k]);
  Sample sample;
  sample.s = std::clamp(grid_[k] + sdot_start * tau + 0.5 * u * tau * tau, grid_[k], grid_[k + 1]);
  sample.sdot = std::max(0.0, sdot_start + u * tau);
  sample.sddot = u;
  return sample;
}

TimeLaw proportional_law(const DrivePath& path, double total_time) {
  if (!(total_time > 0.0)) {
    throw Error(ErrorKind::Value, fmt::format("total_time {} s must be positive", total_time));
  }
  const double sdot = path.length() / total_time;
  return TimeLaw::from_grid({0.0, path.length()}, {sdot * sdot, sdot * sdot});
}

TimeLaw time_optimal_law(const DrivePath& path, const CylinderLimits& limits, int grid_points) {
  if (path.straight_in_cylinders()) {
    // Rest to rest on a line, the optimum is bang–coast–bang at the chord's caps.
    std::vector<double> ends = path.stops();
    ends.push_back(path.length());
    std::vector<double> grid, sdot_squared;
    grid.reserve(4 * ends.size());
    sdot_squared.reserve(4 * ends.size());
    double start = 0.0;
    for (const double end : ends) {
      DrivePoint point;
      if (const KinematicsResult result = path.evaluate(0.5 * (start + end), point); !result.ok()) {
        throw Error(ErrorKind::Value, fmt::format("the path leaves the workspace at s = {:.6f}: {}",
                                                  0.5 * (start + end), describe(result)));
      }
      const StraightCaps caps = straight_caps(point.cylinders.dq, limits);
      append_trapezoid(grid, sdot_squared, start, end, caps.max_sdot, caps.max_sddot);
      start = end;
    }
    return TimeLaw::from_grid(std::move(grid), std::move(sdot_squared));
  }
  return TimedPath(path, limits, SpeedProgram::none(path.length()), grid_points).law();
}

}  // namespace exmo
