#include "exmo/core/timing/timed_path.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "exmo/core/error.hpp"

namespace exmo {
namespace {

constexpr double infinity = std::numeric_limits<double>::infinity();
//! A grid point counts as slowed where its ṡ² is below this share of the program's.
constexpr double slowed_share = 0.99 * 0.99;
//! Relative accuracy of fit()'s total time.
constexpr double fit_tolerance = 1e-7;
//! What binding_limit() names the program's own |s̈| cap.
constexpr const char* programmed_acceleration = "programmed acceleration";

//! Where the grid must have a point: a stop, a break of the path or a knot of the program.
struct Event {
  double s;
  bool stop;
};

}  // namespace

SpeedProgram SpeedProgram::none(double length) { return {{0.0, length}, {infinity, infinity}, {}}; }

SpeedProgram SpeedProgram::constant(double length, double sdot, double sddot) {
  return {{0.0, length}, {sdot, sdot}, {sddot}};
}

SpeedProgram SpeedProgram::conventional(const std::vector<double>& node_knots,
                                        const std::vector<double>& sdot_before,
                                        const std::vector<double>& sdot_after, double ramp_in,
                                        double ramp_out) {
  SpeedProgram program;
  const std::size_t last = node_knots.size() - 1;
  const auto add = [&program](double s, double sdot) {
    program.knots.push_back(s);
    program.sdot.push_back(sdot);
  };
  add(0.0, 0.0);
  if (sdot_after[0] > 0.0) add(ramp_in, sdot_after[0]);
  for (std::size_t k = 1; k < last; ++k) {
    add(node_knots[k], sdot_before[k]);
    if (sdot_after[k] != sdot_before[k]) add(node_knots[k], sdot_after[k]);
  }
  if (sdot_before[last] > 0.0) add(node_knots[last] - ramp_out, sdot_before[last]);
  add(node_knots[last], 0.0);
  return program;
}

double SpeedProgram::sdot_squared_at(double s, Side side) const {
  // The stretch [knots[j], knots[j + 1]] containing s; at a knot, the one `side` says.
  const auto after = side == Side::After ? std::upper_bound(knots.begin(), knots.end(), s)
                                         : std::lower_bound(knots.begin(), knots.end(), s);
  const std::size_t last = knots.size() - 1;
  std::size_t j = after == knots.begin() ? 0 : static_cast<std::size_t>(after - knots.begin()) - 1;
  j = std::min(j, last - 1);
  const double a = sdot[j] * sdot[j], b = sdot[j + 1] * sdot[j + 1];
  if (std::isinf(a) || std::isinf(b)) return infinity;
  const double span = knots[j + 1] - knots[j];
  const double tau = span > 0.0 ? std::clamp((s - knots[j]) / span, 0.0, 1.0) : 1.0;
  return a + (b - a) * tau;
}

double SpeedProgram::sddot_at(double s) const {
  if (sddot.empty()) return infinity;
  const auto after = std::upper_bound(knots.begin(), knots.end(), s);
  std::size_t j = after == knots.begin() ? 0 : static_cast<std::size_t>(after - knots.begin()) - 1;
  return sddot[std::min(j, sddot.size() - 1)];
}

TimedPath::TimedPath(const DrivePath& path, const CylinderLimits& limits, SpeedProgram program,
                     int grid_points)
    : limits_(limits) {
  const double length = path.length();
  if (!(length > 0.0) || !std::isfinite(length)) {
    throw Error(ErrorKind::Value, fmt::format("a path of length {} cannot be timed", length));
  }
  const std::size_t knots = program.knots.size();
  if (knots < 2 || program.sdot.size() != knots ||
      !(program.sddot.empty() || program.sddot.size() + 1 == knots) ||
      program.knots.front() != 0.0 || std::abs(program.knots.back() - length) > 1e-9 * length ||
      !std::is_sorted(program.knots.begin(), program.knots.end())) {
    throw Error(ErrorKind::Value,
                fmt::format("a speed program needs ascending knots from 0 to the path's length "
                            "{} with a speed at each: got {} knots, {} speeds, {} accelerations",
                            length, knots, program.sdot.size(), program.sddot.size()));
  }
  for (std::size_t j = 0; j < knots; ++j) {
    if (!(program.sdot[j] >= 0.0)) {
      throw Error(ErrorKind::Value, fmt::format("speed program: speed {} at s = {} is not >= 0",
                                                program.sdot[j], program.knots[j]));
    }
    if (j + 1 < knots && program.knots[j + 1] > program.knots[j] &&
        !(program.sdot[j] + program.sdot[j + 1] > 0.0)) {
      throw Error(ErrorKind::Value,
                  fmt::format("speed program: it rests from s = {} to {}, so the path is not "
                              "traversed there",
                              program.knots[j], program.knots[j + 1]));
    }
  }
  for (const double sddot : program.sddot) {
    if (!(sddot > 0.0)) {
      throw Error(ErrorKind::Value,
                  fmt::format("speed program: acceleration cap {} is not > 0", sddot));
    }
  }

  // Two grid points share each event's s, with the incoming and the outgoing side's derivatives
  // (and program caps), so that the interval on either side sees its own there.
  std::vector<Event> events;
  for (const double s : path.stops()) events.push_back({s, true});
  for (const double s : path.breaks()) events.push_back({s, false});
  for (std::size_t j = 1; j + 1 < knots; ++j) {
    const double s = program.knots[j];
    if (s > 0.0 && s < length) events.push_back({s, false});
  }
  // Stable, so that a stop stays ahead of a break or knot at the same s (they are added first):
  // the grid point that ends the piece before it is the stop's.
  std::stable_sort(events.begin(), events.end(),
                   [](const Event& a, const Event& b) { return a.s < b.s; });
  events.push_back({length, false});

  const std::size_t capacity = static_cast<std::size_t>(grid_points) + 8 * events.size();
  grid_.s.reserve(capacity);
  grid_.first.reserve(capacity);
  grid_.second.reserve(capacity);
  program_x_.reserve(capacity);
  stop_.reserve(capacity);
  const auto add = [&](double s, Side side, bool stop) {
    DrivePoint point;
    if (const KinematicsResult result = path.evaluate(s, point, side); !result.ok()) {
      throw Error(
          ErrorKind::Unreachable,
          fmt::format("the path leaves the workspace at s = {:.6f}: {}", s, describe(result)));
    }
    grid_.s.push_back(s);
    grid_.first.push_back(point.cylinders.dq);
    grid_.second.push_back(point.cylinders.ddq);
    program_x_.push_back(program.sdot_squared_at(s, side));
    stop_.push_back(stop);
  };
  double start = 0.0;
  bool start_is_stop = false;
  for (const Event& event : events) {
    const double end = event.s;
    if (!(end > start)) {
      start_is_stop = start_is_stop || event.stop;
      continue;
    }
    const int points =
        std::max(4, static_cast<int>(std::ceil(grid_points * (end - start) / length)));
    for (int j = 0; j <= points; ++j) {
      const bool first = j == 0, final = j == points;
      const double s = final ? end : start + (end - start) * j / points;
      add(s, final ? Side::Before : Side::After, (first && start_is_stop) || (final && event.stop));
    }
    start = end;
    start_is_stop = event.stop;
  }
  const std::size_t n = grid_.s.size();
  grid_.max_sdot_squared.assign(n, infinity);
  program_u_.resize(n - 1);
  for (std::size_t k = 0; k + 1 < n; ++k) {
    program_u_[k] = program.sddot_at(0.5 * (grid_.s[k] + grid_.s[k + 1]));
  }
  if (!program.sddot.empty()) grid_.max_sddot.assign(n - 1, infinity);
}

TimeLaw TimedPath::law(double factor, double start_sdot, double end_sdot) const {
  PathGrid grid = grid_;
  const double factor_squared = factor * factor;
  const auto scaled = [factor_squared](double cap) {
    return cap == 0.0 ? 0.0 : factor_squared * cap;  // a zero stays a stop at factor ∞
  };
  for (std::size_t k = 0; k < grid.s.size(); ++k) {
    grid.max_sdot_squared[k] = stop_[k] ? 0.0 : scaled(program_x_[k]);
  }
  for (std::size_t k = 0; k < grid.max_sddot.size(); ++k) {
    grid.max_sddot[k] = scaled(program_u_[k]);
  }
  return time_optimal(grid, limits_, start_sdot, end_sdot);
}

std::optional<TimedPath::Fitted> TimedPath::fit(double total_time) const {
  const TimeLaw quickest = fastest();
  if (total_time < quickest.duration() * (1.0 - fit_tolerance)) return std::nullopt;
  // Within the tolerance of the fastest: the fastest (longer than asked by at most that much).
  if (total_time <= quickest.duration()) return Fitted{quickest, infinity_factor};
  // The program's own time at factor 1, on the grid: each factor c divides it by c.
  double programmed = 0.0;
  for (std::size_t k = 0; k + 1 < grid_.s.size(); ++k) {
    const double span = grid_.s[k + 1] - grid_.s[k];
    if (span > 0.0)
      programmed += 2.0 * span / (std::sqrt(program_x_[k]) + std::sqrt(program_x_[k + 1]));
  }
  if (!std::isfinite(programmed) || programmed == 0.0) return Fitted{quickest, infinity_factor};
  // Where no limit binds, c = programmed / total_time is exact; a limit that binds only slows.
  double low = programmed / total_time;
  TimeLaw at_low = law(low);
  // Nothing binds at `low`: the program itself (never longer than asked, not even by rounding,
  // which would add a row).
  if (at_low.duration() <= total_time) return Fitted{at_low, low};
  double high = 2.0 * low;
  TimeLaw at_high = law(high);
  for (int doubling = 0; at_high.duration() > total_time; ++doubling) {
    if (doubling == 60) return Fitted{quickest, infinity_factor};
    low = high;
    high *= 2.0;
    at_high = law(high);
  }
  for (int step = 0; step < 100 && at_high.duration() < total_time * (1.0 - fit_tolerance);
       ++step) {
    const double middle = std::sqrt(low * high);
    TimeLaw at_middle = law(middle);
    if (at_middle.duration() > total_time) {
      low = middle;
    } else {
      high = middle;
      at_high = std::move(at_middle);
    }
  }
  return Fitted{at_high, high};
}

std::string TimedPath::binding_limit(const TimeLaw& law, std::size_t k, double factor) const {
  const double x = law.sdot_squared()[k];
  const double sdot = std::sqrt(x);
  const Vec3& first = grid_.first[k];
  const Vec3& second = grid_.second[k];
  std::string binding = programmed_acceleration;
  double worst = 0.0;
  // A machine limit is named only where it binds more than the program's own acceleration, to
  // rounding: a trapezoid's ramp at exactly a chord's acceleration limit is the program's.
  const auto consider = [&](double ratio, std::string what) {
    if (ratio > worst * (1.0 + 1e-9)) {
      worst = ratio;
      binding = std::move(what);
    }
  };
  const std::size_t last_interval = law.sddot().size() - 1;
  for (const std::size_t interval : {k == 0 ? k : k - 1, std::min(k, last_interval)}) {
    const double u = law.sddot()[interval];
    consider(std::abs(u) / (factor * factor * program_u_[interval]), programmed_acceleration);
    for (const Drive drive : drives) {
      const int i = index(drive);
      consider(std::abs(first[i] * u + second[i] * x) / limits_.max_acceleration[i],
               fmt::format("{} acceleration", name(drive)));
    }
  }
  for (const Drive drive : drives) {
    const int i = index(drive);
    consider(std::abs(first[i]) * sdot / limits_.max_speed[i],
             fmt::format("{} speed", name(drive)));
  }
  if (limits_.pump_flow_m3s > 0.0) {
    consider(limits_.flow(first * sdot) / limits_.pump_flow_m3s, "pump flow");
  }
  return binding;
}

std::vector<SlowedStretch> TimedPath::slowed(const TimeLaw& law, double factor) const {
  std::vector<SlowedStretch> stretches;
  const std::vector<double>& x = law.sdot_squared();
  const std::vector<double>& times = law.times();
  const std::size_t n = x.size();
  const double factor_squared = factor * factor;
  // The path's stops are rests of the program too: braking into one is the motion's own only
  // where the program's acceleration shapes it.
  const auto cap = [&](std::size_t k) {
    return program_x_[k] == 0.0 || stop_[k] ? 0.0 : factor_squared * program_x_[k];
  };
  const auto below = [&](std::size_t k) {
    return std::isfinite(cap(k)) && x[k] < slowed_share * cap(k);
  };
  std::size_t k = 0;
  while (k < n) {
    if (!below(k)) {
      ++k;
      continue;
    }
    std::size_t end = k;
    while (end < n && below(end)) ++end;
    // [k, end) is slowed. Its worst point is the one furthest below the program among those a
    // machine limit binds at (the rests are no such point, nor the program's own ramps); a
    // stretch with none is the program's own.
    std::optional<std::size_t> worst;
    std::string limit;
    for (std::size_t j = k; j < end; ++j) {
      if (!(x[j] > 0.0) || (worst && x[j] * cap(*worst) >= x[*worst] * cap(j))) continue;
      std::string binding = binding_limit(law, j, factor);
      if (binding == programmed_acceleration) continue;
      worst = j;
      limit = std::move(binding);
    }
    const std::size_t first = k > 0 ? k - 1 : k, last = std::min(end, n - 1);
    if (worst) {
      double programmed = 0.0;
      for (std::size_t j = first; j < last; ++j) {
        const double span = grid_.s[j + 1] - grid_.s[j];
        if (span > 0.0 && cap(j) + cap(j + 1) > 0.0) {
          programmed += 2.0 * span / (std::sqrt(cap(j)) + std::sqrt(cap(j + 1)));
        }
      }
      stretches.push_back({grid_.s[first], grid_.s[last], times[first], times[last],
                           grid_.s[*worst], std::move(limit),
                           times[last] - times[first] - programmed});
    }
    k = end;
  }
  return stretches;
}

}  // namespace exmo
