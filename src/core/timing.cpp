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
//! Samples per unit s when bounding a section's derivatives.
constexpr int bound_samples_per_unit = 256;
//! Widening of sampled bounds, for what lies between the samples.
constexpr double bound_margin = 1.01;

//! The stretch of a path between two stops, with bounds on its derivatives.
struct Section {
  double start{0.0}, end{0.0};
  Vec3 max_first{Vec3::Zero()};   //!< max |dL/ds|
  Vec3 max_second{Vec3::Zero()};  //!< max |d²L/ds²|
  double max_flow_per_sdot{0.0};  //!< max Σ A_i |L_i'|, m³ per unit s
  double length() const { return end - start; }
};

std::vector<Section> sections_of(const DrivePath& path, const CylinderLimits& limits) {
  std::vector<double> ends = path.stops();
  ends.push_back(path.length());
  std::vector<Section> sections;
  const bool straight = path.straight_in_cylinders();
  double start = 0.0;
  for (const double end : ends) {
    Section section{start, end};
    // A straight section's bounds are its chord's; a curved one's are sampled and widened.
    const int samples =
        straight ? 0 : std::max(64, static_cast<int>(bound_samples_per_unit * (end - start)));
    for (int j = 0; j <= samples; ++j) {
      // Stay just inside the section so that a corner's other side is not seen.
      const double fraction =
          straight ? 0.5 : std::clamp(static_cast<double>(j) / samples, 1e-12, 1.0 - 1e-12);
      const double s = start + (end - start) * fraction;
      DrivePoint point;
      if (const KinematicsResult result = path.evaluate(s, point); !result.ok()) {
        throw Error(ErrorKind::Value, fmt::format("the path leaves the workspace at s = {:.6f}: {}",
                                                  s, describe(result)));
      }
      const Vec3& first = point.cylinders.dq;
      section.max_first = section.max_first.cwiseMax(first.cwiseAbs());
      section.max_second = section.max_second.cwiseMax(point.cylinders.ddq.cwiseAbs());
      section.max_flow_per_sdot = std::max(section.max_flow_per_sdot, limits.flow(first));
    }
    if (!straight) {
      section.max_first *= bound_margin;
      section.max_second *= bound_margin;
      section.max_flow_per_sdot *= bound_margin;
    }
    sections.push_back(section);
    start = end;
  }
  return sections;
}

//! The largest ṡ and s̈ a section allows: speed and pump bound ṡ; acceleration bounds
//! |L'|·|s̈| + |L''|·ṡ² ≤ a, with ṡ lowered if the curvature alone would use over half of a.
void section_rates(const Section& section, const CylinderLimits& limits, bool with_pump,
                   double& max_sdot, double& max_sddot) {
  max_sdot = infinity;
  for (int i = 0; i < 3; ++i) {
    if (section.max_first[i] > 0.0)
      max_sdot = std::min(max_sdot, limits.max_speed[i] / section.max_first[i]);
    if (section.max_second[i] > 0.0) {
      max_sdot =
          std::min(max_sdot, std::sqrt(0.5 * limits.max_acceleration[i] / section.max_second[i]));
    }
  }
  if (with_pump && limits.pump_flow_m3s > 0.0 && section.max_flow_per_sdot > 0.0) {
    max_sdot = std::min(max_sdot, limits.pump_flow_m3s / section.max_flow_per_sdot);
  }
  max_sddot = infinity;
  for (int i = 0; i < 3; ++i) {
    if (section.max_first[i] > 0.0) {
      max_sddot = std::min(
          max_sddot, (limits.max_acceleration[i] - section.max_second[i] * max_sdot * max_sdot) /
                         section.max_first[i]);
    }
  }
  if (!std::isfinite(max_sdot) || !std::isfinite(max_sddot)) {
    throw Error(ErrorKind::Value, "a path section does not move any cylinder");
  }
}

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

TimeLaw fastest_trapezoids(const DrivePath& path, const CylinderLimits& limits, bool with_pump) {
  std::vector<double> grid, sdot_squared;
  for (const Section& section : sections_of(path, limits)) {
    double max_sdot = 0.0, max_sddot = 0.0;
    section_rates(section, limits, with_pump, max_sdot, max_sddot);
    append_trapezoid(grid, sdot_squared, section.start, section.end, max_sdot, max_sddot);
  }
  return TimeLaw::from_grid(std::move(grid), std::move(sdot_squared));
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

TimeLaw paced_law(std::vector<double> grid, const std::vector<double>& sdot, double total_time) {
  if (!(total_time > 0.0) || grid.size() != sdot.size() || grid.size() < 2) {
    throw Error(
        ErrorKind::Value,
        fmt::format(
            "a paced law needs a positive total_time and one sdot per grid point (total_time {} s, "
            "{} grid points, {} sdots)",
            total_time, grid.size(), sdot.size()));
  }
  // Constant s̈ between grid points takes 2Δs / (ṡ_k + ṡ_k+1); scaling every ṡ by c divides
  // the duration by c.
  double duration = 0.0;
  for (std::size_t k = 1; k < grid.size(); ++k) {
    const double delta = grid[k] - grid[k - 1];
    if (delta > 0.0) {
      if (!(sdot[k - 1] + sdot[k] > 0.0)) {
        throw Error(ErrorKind::Value,
                    fmt::format("grid points {} and {} (s = {} to {}) both have zero speed", k - 1,
                                k, grid[k - 1], grid[k]));
      }
      duration += 2.0 * delta / (sdot[k - 1] + sdot[k]);
    }
  }
  const double scale = duration / total_time;
  std::vector<double> sdot_squared;
  for (const double value : sdot) sdot_squared.push_back(value * value * scale * scale);
  return TimeLaw::from_grid(std::move(grid), std::move(sdot_squared));
}

TimeLaw conventional_law(const ConfigurationPath& path, double total_time,
                         const std::vector<double>& node_speeds) {
  const std::vector<Vec3>& nodes = path.nodes();
  if (node_speeds.size() != nodes.size()) {
    throw Error(ErrorKind::Value, fmt::format("timing.speeds: {} given for {} nodal points",
                                              node_speeds.size(), nodes.size()));
  }
  // ṡ at a node is its conventional speed over the path's rate |dq/ds| there, so the speed
  // |dq/dt| passes the node at the conventional value; a linear path has a rate per segment
  // (its chord), a smooth one a single rate at each node. Between nodes ṡ changes linearly in
  // time. All speeds are then scaled together so that the motion takes total_time: segments
  // share it about as chord / mean speed, the paper's division of the time "in the inversely
  // proportional manner" to the conventional speeds.
  const bool per_segment = path.stops_at_nodes();
  const auto node_sdot = [&](int k, int segment) {
    const Vec3 chord = nodes[segment + 1] - nodes[segment];
    const double rate = per_segment ? chord.norm() : path.at(k).dq.norm();
    return node_speeds[k] / (rate > 1e-9 * chord.norm() ? rate : chord.norm());
  };
  std::vector<double> grid, sdot;
  for (int k = 0; k < path.segments(); ++k) {
    const double start = node_sdot(k, k), end = node_sdot(k + 1, k);
    if (!(start + end > 0.0)) {
      throw Error(
          ErrorKind::Value,
          fmt::format(
              "timing.speeds: segment {} has zero conventional speed at both its nodes ({} and {})",
              k, k, k + 1));
    }
    grid.insert(grid.end(), {static_cast<double>(k), static_cast<double>(k + 1)});
    sdot.insert(sdot.end(), {start, end});
  }
  return paced_law(std::move(grid), sdot, total_time);
}

TimeLaw trapezoid_law(const DrivePath& path, const CylinderLimits& limits,
                      std::optional<double> total_time, double ramp_fraction) {
  if (!total_time) return fastest_trapezoids(path, limits, true);
  if (!(ramp_fraction > 0.0 && ramp_fraction <= 0.5)) {
    throw Error(ErrorKind::Value,
                fmt::format("timing.ramp_fraction {} is outside (0, 0.5]", ramp_fraction));
  }
  // A section of length d in time T cruises at v = d / (T(1 − f)) after ramping at
  // v / (fT): so T ≥ d / ((1 − f)·ṡmax) and T² ≥ (|L'|·d / (f(1 − f)) + |L''|·d² / (1 − f)²) / a.
  const std::vector<Section> sections = sections_of(path, limits);
  const double f = ramp_fraction;
  std::vector<double> minimum(sections.size());
  double total_minimum = 0.0;
  for (std::size_t k = 0; k < sections.size(); ++k) {
    const Section& section = sections[k];
    const double d = section.length();
    double max_sdot = 0.0, max_sddot = 0.0;
    section_rates(section, limits, true, max_sdot, max_sddot);
    double time = d / ((1.0 - f) * max_sdot);
    for (int i = 0; i < 3; ++i) {
      const double need = (section.max_first[i] * d / (f * (1.0 - f)) +
                           section.max_second[i] * d * d / ((1.0 - f) * (1.0 - f))) /
                          limits.max_acceleration[i];
      time = std::max(time, std::sqrt(need));
    }
    minimum[k] = time;
    total_minimum += time;
  }
  if (*total_time < total_minimum) {
    // Rounded up to the printed millisecond, so that the time named is itself feasible.
    throw Error(ErrorKind::Value,
                fmt::format("timing.total_time {:.3f} s is shorter than the limits allow for a "
                            "trapezoid ramping for "
                            "{:.0f}% of each section: the minimum feasible time is {:.3f} s",
                            *total_time, 100.0 * f, std::ceil(total_minimum * 1e3) / 1e3));
  }
  std::vector<double> grid, sdot_squared;
  for (std::size_t k = 0; k < sections.size(); ++k) {
    const double time = *total_time * minimum[k] / total_minimum;
    const double cruise = sections[k].length() / (time * (1.0 - f));
    append_trapezoid(grid, sdot_squared, sections[k].start, sections[k].end, cruise,
                     cruise / (f * time));
  }
  return TimeLaw::from_grid(std::move(grid), std::move(sdot_squared));
}

TimeLaw cylinder_speed_law(const DrivePath& path, const CylinderLimits& limits) {
  return fastest_trapezoids(path, limits, false);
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

namespace {

//! The length of s before a corner passed at ṡ = `exit` over which the online stepper's straight
//! piece holds its speed instead of braking (0 before a stop): two periods at the exit speed and
//! one period's change of speed, more than the step that finishes the braking can carry.
double final_stretch(double exit, double sddot, double sample_time) {
  if (exit == 0.0) return 0.0;
  return (2.0 * exit + sddot * sample_time) * sample_time;
}

}  // namespace

OnlineStepper::OnlineStepper(const CylinderLimits& limits, double sample_time)
    : limits_(limits), sample_time_(sample_time) {}

std::string_view name(StepperResult result) {
  switch (result) {
    case StepperResult::Working:
      return "working";
    case StepperResult::Finished:
      return "finished";
    case StepperResult::NoNodes:
      return "no_nodes";
    case StepperResult::TooManyNodes:
      return "too_many_nodes";
    case StepperResult::CurrentNotFinite:
      return "current_not_finite";
    case StepperResult::NodeNotFinite:
      return "node_not_finite";
    case StepperResult::SampleTimeNotPositive:
      return "sample_time_not_positive";
    case StepperResult::SpeedLimitNotPositive:
      return "speed_limit_not_positive";
    case StepperResult::AccelerationLimitNotPositive:
      return "acceleration_limit_not_positive";
    case StepperResult::NodeToleranceNotValid:
      return "node_tolerance_not_valid";
    case StepperResult::NotStarted:
      return "not_started";
  }
  return "unknown";
}

std::string_view describe(StepperResult result) {
  switch (result) {
    case StepperResult::Working:
      return "the motion goes on";
    case StepperResult::Finished:
      return "the last nodal point is reached at rest";
    case StepperResult::NoNodes:
      return "no nodal point to move to";
    case StepperResult::TooManyNodes:
      return "more nodal points than the stepper holds";
    case StepperResult::CurrentNotFinite:
      return "the present cylinder lengths are not finite";
    case StepperResult::NodeNotFinite:
      return "a nodal point is not finite";
    case StepperResult::SampleTimeNotPositive:
      return "the sample time is not positive";
    case StepperResult::SpeedLimitNotPositive:
      return "a cylinder's speed limit is not positive";
    case StepperResult::AccelerationLimitNotPositive:
      return "a cylinder's acceleration limit is not positive";
    case StepperResult::NodeToleranceNotValid:
      return "the node tolerance is negative or not finite";
    case StepperResult::NotStarted:
      return "no motion was started";
  }
  return "unknown stepper result";
}

StepperResult OnlineStepper::check(const Vec3& current, std::span<const Vec3> nodes,
                                   double node_tolerance) const {
  if (!(sample_time_ > 0.0)) return StepperResult::SampleTimeNotPositive;
  if (!(limits_.max_speed.array() > 0.0).all()) return StepperResult::SpeedLimitNotPositive;
  if (!(limits_.max_acceleration.array() > 0.0).all()) {
    return StepperResult::AccelerationLimitNotPositive;
  }
  if (!(node_tolerance >= 0.0 && std::isfinite(node_tolerance))) {
    return StepperResult::NodeToleranceNotValid;
  }
  if (nodes.empty()) return StepperResult::NoNodes;
  if (static_cast<int>(nodes.size()) > max_nodes - 1) return StepperResult::TooManyNodes;
  if (!current.allFinite()) return StepperResult::CurrentNotFinite;
  if (!std::all_of(nodes.begin(), nodes.end(), [](const Vec3& node) { return node.allFinite(); })) {
    return StepperResult::NodeNotFinite;
  }
  return StepperResult::Working;
}

StepperResult OnlineStepper::start(const Vec3& current, std::span<const Vec3> nodes,
                                   double node_tolerance) {
  // A refused motion leaves none behind: step() then reports NotStarted and moves nothing.
  finished_ = true;
  node_count_ = 0;
  if (const StepperResult refused = check(current, nodes, node_tolerance); failed(refused)) {
    return refused;
  }
  // The present position is the first nodal point; repeated points are skipped (no motion).
  nodes_[node_count_++] = current;
  for (const Vec3& node : nodes) {
    if (node != nodes_[node_count_ - 1]) nodes_[node_count_++] = node;
  }
  segment_index_ = 0;
  s_ = 0.0;
  sdot_ = 0.0;
  finished_ = node_count_ < 2;
  if (finished_) return StepperResult::Finished;

  const int last = node_count_ - 1;
  for (int k = 0; k < last; ++k) caps_[k] = straight_caps(nodes_[k + 1] - nodes_[k], limits_);
  half_width_[0] = half_width_[last] = 0.0;
  for (int k = 1; k < last; ++k) {
    half_width_[k] = node_tolerance > 0.0
                         ? corner_half_width(nodes_[k] - nodes_[k - 1], nodes_[k + 1] - nodes_[k],
                                             node_tolerance)
                         : 0.0;
  }
  // The look-ahead, backwards from the last node at rest: each corner is passed at constant ṡ,
  // no faster than its bend allows (L''·ṡ² within the share of the acceleration limits) nor
  // than the segment after it can still brake from for the next corner.
  corner_speed_[last] = 0.0;
  for (int k = last - 1; k >= 1; --k) {
    const double straight = std::max(0.0, 1.0 - half_width_[k] - half_width_[k + 1]);
    const double exit = corner_speed_[k + 1];
    // The braking after the piece's first step must still reach the exit speed before the
    // piece's last stretch (step()): the step that enters the piece may travel a whole period at
    // v, so v² + 2a·v·Ts ≤ exit² + 2a·(straight − stretch). Entering at the exit speed is safe.
    const double a = caps_[k].max_sddot, ts = sample_time_;
    const double room = std::max(0.0, straight - final_stretch(exit, a, ts));
    const double reachable = std::min(
        caps_[k].max_sdot,
        std::max(exit, -a * ts + std::sqrt(a * a * ts * ts + exit * exit + 2.0 * a * room)));
    corner_speed_[k] = 0.0;
    corner_sddot_[k] = 0.0;
    if (half_width_[k] == 0.0) continue;
    const Vec3 incoming = nodes_[k] - nodes_[k - 1], outgoing = nodes_[k + 1] - nodes_[k];
    const Vec3 bend = (outgoing - incoming) / (2.0 * half_width_[k]);
    double speed = std::min({reachable, caps_[k - 1].max_sdot, caps_[k].max_sdot});
    for (int i = 0; i < 3; ++i) {
      if (bend[i] != 0.0) {
        speed = std::min(speed, std::sqrt(corner_acceleration_share * limits_.max_acceleration[i] /
                                          std::abs(bend[i])));
      }
    }
    // What the bend leaves of each limit at that speed, for changing ṡ within the blend (|dq/ds|
    // is largest at the blend's ends).
    double sddot = infinity;
    for (int i = 0; i < 3; ++i) {
      const double rate = std::max(std::abs(incoming[i]), std::abs(outgoing[i]));
      const double room = limits_.max_acceleration[i] - std::abs(bend[i]) * speed * speed;
      if (rate > 0.0) sddot = std::min(sddot, std::max(0.0, room) / rate);
    }
    corner_speed_[k] = speed;
    corner_sddot_[k] = sddot;
  }
  return StepperResult::Working;
}

int OnlineStepper::corner_at(double s) const {
  const int last = node_count_ - 1;
  for (const int k : {static_cast<int>(std::floor(s)), static_cast<int>(std::floor(s)) + 1}) {
    if (k >= 1 && k < last && half_width_[k] > 0.0 && s >= k - half_width_[k] &&
        s < k + half_width_[k]) {
      return k;
    }
  }
  return 0;
}

Vec3 OnlineStepper::position_at(double s, Vec3& rate) const {
  if (const int k = corner_at(s); k > 0) {
    // The parabola of ConfigurationPath::blend, from s = k − b to s = k + b.
    const BlendPoint<Vec3> blend =
        parabolic_blend(nodes_[k], Vec3(nodes_[k] - nodes_[k - 1]), Vec3(nodes_[k + 1] - nodes_[k]),
                        half_width_[k], s - k);
    rate = blend.rate;
    return blend.position;
  }
  const int k = std::min(static_cast<int>(std::floor(s)), node_count_ - 2);
  rate = nodes_[k + 1] - nodes_[k];
  return nodes_[k] + (s - k) * rate;
}

StepperResult OnlineStepper::step(StepperOutput& output) {
  if (finished_) {
    output.velocity.setZero();
    output.pump_flow = 0.0;
    if (node_count_ == 0) return StepperResult::NotStarted;  // no motion: hold the set point
    output.position = nodes_[node_count_ - 1];
    return StepperResult::Finished;
  }
  const double ts = sample_time_;
  const int k = segment_index_;
  double next = 0.0;
  bool arrived = false;
  double advanced = 0.0;
  if (const int corner = corner_at(s_); corner > 0) {
    // Within a blend: at most its corner speed, which the look-ahead made safe to leave at.
    next = std::min(sdot_ + corner_sddot_[corner] * ts, corner_speed_[corner]);
    advanced = s_ + 0.5 * (sdot_ + next) * ts;
  } else {
    // On segment k's straight piece, up to the next corner (or node, where it stops).
    const double accel = caps_[k].max_sddot;
    const double end = k + 1 - half_width_[k + 1];
    const double exit = corner_speed_[k + 1];
    // Braking ends at the exit speed a stretch before a corner, which is then entered at constant
    // ṡ: the bend takes its share of the acceleration limits, and braking into it would add to it.
    const double brake_end = end - final_stretch(exit, accel, ts);
    double braking = 0.0;
    if (exit > 0.0 && s_ >= brake_end) {
      next = std::min(sdot_, exit);
    } else {
      // The fastest next ṡ from which brake_end is still reached at the exit speed: with
      // trapezoidal integration of s, ṡ'² + a·Ts·ṡ' ≤ exit² + 2a·(what remains after the
      // step). A step that crosses brake_end then leaves ṡ' ≤ exit.
      const double budget = std::max(0.0, brake_end - s_ - 0.5 * sdot_ * ts);
      braking = 0.5 * (-accel * ts + std::sqrt(accel * accel * ts * ts +
                                               4.0 * (exit * exit + 2.0 * accel * budget)));
      next = std::min({sdot_ + accel * ts, caps_[k].max_sdot, braking});
      next = std::max({next, sdot_ - accel * ts, 0.0});
    }
    advanced = s_ + 0.5 * (sdot_ + next) * ts;
    if (exit == 0.0) {
      arrived = advanced >= end - 1e-12 || (next == 0.0 && sdot_ == 0.0 && braking == 0.0);
      if (arrived) {
        advanced = end;
        next = 0.0;
      }
    }
  }
  const int last = node_count_ - 1;
  advanced = std::min(advanced, static_cast<double>(last));
  while (segment_index_ < last - 1 && advanced >= segment_index_ + 1) ++segment_index_;
  output.state = {advanced, next, (next - sdot_) / ts};
  output.segment = segment_index_;
  Vec3 rate;
  // On arrival the node itself: node + (next − node) need not round to next.
  output.position = arrived ? nodes_[k + 1] : position_at(advanced, rate);
  if (arrived) rate = nodes_[k + 1] - nodes_[k];
  output.velocity = next * rate;
  output.pump_flow = limits_.flow(output.velocity);
  s_ = advanced;
  sdot_ = next;
  if (arrived && k + 1 == last) {
    finished_ = true;
    output.state.s = last;
    return StepperResult::Finished;
  }
  return StepperResult::Working;
}

}  // namespace exmo
