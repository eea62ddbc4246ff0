#include "exmo/core/timing/time_optimal.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>
#include <utility>

#include "exmo/core/error.hpp"

namespace exmo {
namespace {

constexpr double infinity = std::numeric_limits<double>::infinity();
//! Relative to the largest |dL/ds| on the grid: a smaller coefficient of u counts as zero.
constexpr double zero_coefficient = 1e-12;
//! Relative: a controllable set this much inverted, or a boundary speed this much outside its
//! set, is rounding and is collapsed or clamped.
constexpr double set_tolerance = 1e-9;
//! The dilation makes the largest limit ratio found by the safety check at most 1 − this.
constexpr double dilation_margin = 1e-5;
//! Acceleration constraints per interval: three cylinders, at both ends.
constexpr int max_constraints = 6;
//! Interior points θ = j / interior_subdivisions of every interval at which the passes also keep
//! the linearly interpolated ṡ² under the speed and pump bounds (those bounds are curved in s).
constexpr int interior_subdivisions = 4;
constexpr int interior_points = interior_subdivisions - 1;
//! The safety check evaluates every limit at the midpoints of those sub-intervals, where the
//! excess of a limit enforced at their ends peaks: θ = (2j + 1) / (2 · interior_subdivisions).
constexpr int check_points = interior_subdivisions;

double squared(double value) { return value * value; }

//! The constraints of one grid interval in (u, x_k): u ∈ [slope·x − half_width,
//! slope·x + half_width] for each acceleration constraint, x ≤ x_max, and
//! x + 2Δθ_j u ≤ interior[j] at θ_j = (j + 1) / interior_subdivisions.
struct IntervalConstraints {
  std::array<double, max_constraints> slope{};
  std::array<double, max_constraints> half_width{};
  int count{0};
  double x_max{infinity};
  std::array<double, interior_points> interior{};
};

using InteriorBounds = std::array<double, interior_points>;

constexpr double interior_theta(int j) {
  return static_cast<double>(j + 1) / interior_subdivisions;
}

class Solver {
 public:
  Solver(const PathGrid& path, const CylinderLimits& limits)
      : path_(path),
        limits_(limits),
        inverse_speed_(limits.max_speed.cwiseInverse()),
        inverse_flow_(limits.pump_flow_m3s > 0.0 ? 1.0 / limits.pump_flow_m3s : 0.0) {
    double largest = 0.0;
    for (const Vec3& first : path.first) largest = std::max(largest, first.cwiseAbs().maxCoeff());
    zero_first_ = zero_coefficient * largest;
  }

  //! The speed and pump bound on x where dL/ds = first: 1 / (max rate)², the rates being
  //! |L_i'| / v_i and Σ A_i |L_i'| / Q; infinite when nothing moves.
  double speed_pump_bound(const Vec3& first) const {
    double rate = 0.0;
    double flow_per_sdot = 0.0;  // m³ per unit s
    for (int i = 0; i < 3; ++i) {
      const double magnitude = std::abs(first[i]);
      rate = std::max(rate, magnitude * inverse_speed_[i]);
      flow_per_sdot +=
          (first[i] > 0.0 ? limits_.extend_area[i] : limits_.retract_area[i]) * magnitude;
    }
    rate = std::max(rate, flow_per_sdot * inverse_flow_);
    return rate > zero_first_ * inverse_speed_.maxCoeff() ? 1.0 / squared(rate) : infinity;
  }

  //! The speed and pump bounds at the interior points of interval k, with L' there the cubic
  //! Hermite interpolant of the grid's (L', L'').
  void interior_bounds(std::size_t k, InteriorBounds& out) const {
    const double delta = path_.s[k + 1] - path_.s[k];
    const Vec3& f0 = path_.first[k];
    const Vec3& f1 = path_.first[k + 1];
    const Vec3 d0 = delta * path_.second[k];
    const Vec3 d1 = delta * path_.second[k + 1];
    for (int j = 0; j < interior_points; ++j) {
      const double t = interior_theta(j);
      const double t2 = t * t;
      const double t3 = t2 * t;
      const Vec3 first = (2 * t3 - 3 * t2 + 1) * f0 + (t3 - 2 * t2 + t) * d0 +
                         (-2 * t3 + 3 * t2) * f1 + (t3 - t2) * d1;
      out[j] = speed_pump_bound(first);
    }
  }

  //! The bound on x at grid point k from speed, pump, the extra bound, and the acceleration
  //! limits of cylinders that do not move there (L' = 0: |L''| x ≤ a).
  double point_bound(std::size_t k) const {
    double bound = speed_pump_bound(path_.first[k]);
    for (int i = 0; i < 3; ++i) {
      if (std::abs(path_.first[k][i]) <= zero_first_) {
        if (const double second = std::abs(path_.second[k][i]); second > 0.0) {
          bound = std::min(bound, limits_.max_acceleration[i] / second);
        }
      }
    }
    if (!path_.max_sdot_squared.empty()) bound = std::min(bound, path_.max_sdot_squared[k]);
    return bound;
  }

  //! Interval k's acceleration limits at s_k (with u, x_k) and at s_k+1 (with u and
  //! x_k+1 = x_k + 2Δu), plus `x_max`, the point bound at s_k, and the interior bounds.
  void interval_constraints(std::size_t k, double x_max, const InteriorBounds& interior,
                            IntervalConstraints& out) const {
    const double delta = path_.s[k + 1] - path_.s[k];
    out.count = 0;
    out.x_max = x_max;
    out.interior = interior;
    for (int end = 0; end < 2; ++end) {
      for (int i = 0; i < 3; ++i) {
        const double second = path_.second[k + end][i];
        const double u_coefficient =
            end == 0 ? path_.first[k][i] : path_.first[k + 1][i] + 2.0 * delta * second;
        const double limit = limits_.max_acceleration[i];
        if (std::abs(u_coefficient) > zero_first_) {
          const double inverse = 1.0 / u_coefficient;
          out.slope[out.count] = -second * inverse;
          out.half_width[out.count] = limit * std::abs(inverse);
          ++out.count;
        } else if (second != 0.0) {
          out.x_max = std::min(out.x_max, limit / std::abs(second));
        }
      }
    }
  }

  const PathGrid& path_;
  const CylinderLimits& limits_;
  Vec3 inverse_speed_;
  double inverse_flow_{0.0};  //!< 1/Q, 0 without a pump limit
  double zero_first_{0.0};
};

//! The closed-form one-step set: the x in [0, x_max] for which some u satisfies every
//! constraint and x + 2Δu ∈ [target_lo, target_hi]. Empty when lo > hi.
void controllable_set(const IntervalConstraints& c, double delta, double target_lo,
                      double target_hi, double& lo, double& hi) {
  lo = 0.0;
  hi = c.x_max;
  if (delta == 0.0) {
    lo = std::max(lo, target_lo);
    hi = std::min(hi, target_hi);
  }
  for (int i = 0; i < c.count; ++i) {
    // lo_i(x) ≤ hi_j(x) and lo_j(x) ≤ hi_i(x): |m_i − m_j| x ≤ w_i + w_j (the other side of
    // each pair only bounds x from below by a negative number). A zero gap gives +inf.
    for (int j = 0; j < i; ++j) {
      hi = std::min(hi, (c.half_width[i] + c.half_width[j]) / std::abs(c.slope[i] - c.slope[j]));
    }
    if (delta > 0.0) {
      // x + 2Δ lo_i(x) ≤ target_hi and x + 2Δ hi_i(x) ≥ target_lo.
      const double alpha = 1.0 + 2.0 * delta * c.slope[i];
      const double reach = 2.0 * delta * c.half_width[i];
      const double upper = target_hi + reach;  // α x ≤ upper, upper ≥ 0
      const double lower = target_lo - reach;  // α x ≥ lower
      if (alpha > 0.0) {
        hi = std::min(hi, upper / alpha);
        lo = std::max(lo, lower / alpha);
      } else if (alpha < 0.0) {
        hi = std::min(hi, lower / alpha);  // upper / α ≤ 0 bounds nothing
      } else if (lower > 0.0) {
        lo = infinity;
      }
    }
  }
  if (delta > 0.0) {
    // x + 2Δθ u ≤ B at interior point θ: with the least u, x + 2Δθ lo_i(x) ≤ B; with the
    // greatest, x + 2Δ u ≥ target_lo, so that (1 − θ) x ≤ B − θ target_lo.
    for (int j = 0; j < interior_points; ++j) {
      const double bound = c.interior[j];
      if (!(bound < infinity)) continue;
      const double theta = interior_theta(j);
      for (int i = 0; i < c.count; ++i) {
        const double alpha = 1.0 + 2.0 * delta * theta * c.slope[i];
        if (alpha > 0.0) hi = std::min(hi, (bound + 2.0 * delta * theta * c.half_width[i]) / alpha);
      }
      hi = std::min(hi, (bound - theta * target_lo) / (1.0 - theta));
    }
  }
}

//! The admissible u at x for interval constraints c.
void control_range(const IntervalConstraints& c, double delta, double x, double& u_lo,
                   double& u_hi) {
  u_lo = -infinity;
  u_hi = infinity;
  for (int i = 0; i < c.count; ++i) {
    u_lo = std::max(u_lo, c.slope[i] * x - c.half_width[i]);
    u_hi = std::min(u_hi, c.slope[i] * x + c.half_width[i]);
  }
  if (delta > 0.0) {
    for (int j = 0; j < interior_points; ++j) {
      u_hi = std::min(u_hi, (c.interior[j] - x) / (2.0 * delta * interior_theta(j)));
    }
  }
}

[[noreturn]] void fail(const std::string& message) {
  throw Error(ErrorKind::Value, "time_optimal: " + message);
}

//! Throws when the condition fails; the message is only formatted then.
template <typename... Args>
void require(bool condition, fmt::format_string<Args...> format, Args&&... args) {
  if (!condition) fail(fmt::format(format, std::forward<Args>(args)...));
}

void validate(const PathGrid& path, const CylinderLimits& limits, double start_sdot,
              double end_sdot) {
  const std::size_t n = path.s.size();
  require(n >= 2, "the grid needs at least 2 points, it has {}", n);
  require(path.first.size() == n && path.second.size() == n,
          "the grid has {} points but {} first and {} second derivatives", n, path.first.size(),
          path.second.size());
  require(path.max_sdot_squared.empty() || path.max_sdot_squared.size() == n,
          "max_sdot_squared has {} values for {} grid points", path.max_sdot_squared.size(), n);
  for (std::size_t k = 0; k < n; ++k) {
    require(std::isfinite(path.s[k]) && path.first[k].allFinite() && path.second[k].allFinite(),
            "grid point {} is not finite", k);
    if (!path.max_sdot_squared.empty()) {
      require(path.max_sdot_squared[k] >= 0.0,
              "max_sdot_squared at grid point {} (s = {}) is {}, not >= 0", k, path.s[k],
              path.max_sdot_squared[k]);
    }
    if (k + 1 < n) {
      require(path.s[k + 1] >= path.s[k],
              "the grid decreases from s = {} (point {}) to s = {} (point {})", path.s[k], k,
              path.s[k + 1], k + 1);
      if (path.s[k + 1] == path.s[k]) {
        require(!path.max_sdot_squared.empty() && path.max_sdot_squared[k] == 0.0 &&
                    path.max_sdot_squared[k + 1] == 0.0,
                "grid points {} and {} share s = {}: a corner needs "
                "max_sdot_squared = 0 at both",
                k, k + 1, path.s[k]);
      }
    }
  }
  require(path.s.back() > path.s.front(), "the grid has zero length");
  for (Drive drive : drives) {
    const int i = index(drive);
    require(limits.max_speed[i] > 0.0, "the {} cylinder's max_speed is {}, not > 0", name(drive),
            limits.max_speed[i]);
    require(limits.max_acceleration[i] > 0.0, "the {} cylinder's max_acceleration is {}, not > 0",
            name(drive), limits.max_acceleration[i]);
    require(limits.extend_area[i] >= 0.0 && limits.retract_area[i] >= 0.0,
            "the {} cylinder's areas must be >= 0", name(drive));
  }
  require(limits.pump_flow_m3s >= 0.0, "pump_flow_m3s is {}, not >= 0", limits.pump_flow_m3s);
  require(std::isfinite(start_sdot) && start_sdot >= 0.0, "the start speed sdot = {} is not >= 0",
          start_sdot);
  require(std::isfinite(end_sdot) && end_sdot >= 0.0, "the end speed sdot = {} is not >= 0",
          end_sdot);
}

//! Fits x into [lo, hi] when it lies outside by rounding only; false when it lies farther.
bool clamp_with_tolerance(double& x, double lo, double hi) {
  if (x > hi) {
    if (x - hi > set_tolerance * x) return false;
    x = hi;
  }
  if (x < lo) {
    if (lo - x > set_tolerance * lo) return false;
    x = lo;
  }
  return true;
}

//! The largest ratio of speed, pump flow and √acceleration to their limits along the law,
//! at the check points of every interval, with L' between grid points the cubic Hermite
//! interpolant of (L', L'') and L'' its derivative. (At grid and interior points the passes
//! enforce the limits themselves.)
double largest_limit_ratio(const PathGrid& path, const CylinderLimits& limits,
                           const std::vector<double>& x, const std::vector<double>& u) {
  constexpr int samples = check_points;
  constexpr std::array<double, samples> theta = [] {
    std::array<double, samples> values{};
    for (int j = 0; j < samples; ++j) values[j] = (2.0 * j + 1.0) / (2.0 * interior_subdivisions);
    return values;
  }();
  const bool pump = limits.pump_flow_m3s > 0.0;
  // Squares avoid a square root per sample: max (L' ṡ)² and max (Σ A |L'| ṡ)².
  Vec3 speed_squared = Vec3::Zero();  // m²/s² per cylinder
  Vec3 acceleration = Vec3::Zero();   // max |L' s̈ + L'' ṡ²| per cylinder, m/s²
  double flow_squared = 0.0;          // m⁶/s²
  std::array<double, samples> xs{}, flows{};
  for (std::size_t k = 0; k + 1 < path.s.size(); ++k) {
    const double delta = path.s[k + 1] - path.s[k];
    if (delta == 0.0) continue;
    for (int j = 0; j < samples; ++j) {
      xs[j] = std::max(0.0, x[k] + 2.0 * u[k] * delta * theta[j]);
      flows[j] = 0.0;
    }
    for (int i = 0; i < 3; ++i) {
      // L'(θ) = c0 + c1 θ + c2 θ² + c3 θ³ on θ = (s − s_k)/Δ ∈ [0, 1].
      const double f0 = path.first[k][i];
      const double f1 = path.first[k + 1][i];
      const double c1 = delta * path.second[k][i];
      const double d1 = delta * path.second[k + 1][i];
      const double c2 = 3.0 * (f1 - f0) - 2.0 * c1 - d1;
      const double c3 = 2.0 * (f0 - f1) + c1 + d1;
      const double inverse_delta = 1.0 / delta;
      const double extend = limits.extend_area[i];
      const double retract = limits.retract_area[i];
      double speed = 0.0;
      double accel = 0.0;
      for (int j = 0; j < samples; ++j) {
        const double t = theta[j];
        const double first = f0 + t * (c1 + t * (c2 + t * c3));
        const double second = (c1 + t * (2.0 * c2 + t * 3.0 * c3)) * inverse_delta;
        const double magnitude = std::abs(first);
        speed = std::max(speed, first * first * xs[j]);
        accel = std::max(accel, std::abs(first * u[k] + second * xs[j]));
        flows[j] += (first > 0.0 ? extend : retract) * magnitude;
      }
      speed_squared[i] = std::max(speed_squared[i], speed);
      acceleration[i] = std::max(acceleration[i], accel);
    }
    if (pump) {
      for (int j = 0; j < samples; ++j) {
        flow_squared = std::max(flow_squared, flows[j] * flows[j] * xs[j]);
      }
    }
  }
  const double speed = speed_squared.cwiseSqrt().cwiseQuotient(limits.max_speed).maxCoeff();
  const double flow = pump ? std::sqrt(flow_squared) / limits.pump_flow_m3s : 0.0;
  const double accel = acceleration.cwiseQuotient(limits.max_acceleration).maxCoeff();
  return std::max({speed, flow, std::sqrt(accel)});
}

}  // namespace

TimeLaw time_optimal(const PathGrid& path, const CylinderLimits& limits, double start_sdot,
                     double end_sdot) {
  validate(path, limits, start_sdot, end_sdot);
  const std::size_t n = path.s.size();
  const std::size_t last = n - 1;
  const Solver solver(path, limits);

  // Work arrays: point bounds, interior bounds, K_k = [lo, hi].
  std::vector<double> bound(n), lo(n), hi(n);
  std::vector<InteriorBounds> interior(last);
  for (std::size_t k = 0; k < n; ++k) {
    if (k < last) solver.interior_bounds(k, interior[k]);
    bound[k] = solver.point_bound(k);
    require(std::isfinite(bound[k]),
            "grid point {} (s = {}): nothing bounds sdot there (dL/ds = 0 and "
            "d²L/ds² = 0 for every cylinder); give max_sdot_squared or "
            "reparametrize the path",
            k, path.s[k]);
  }

  // The controllable sets K_k = [lo[k], hi[k]] of x = sdot², by the backward pass.
  const double end_x = end_sdot * end_sdot;
  const double end_bound = bound[last];
  require(end_x <= end_bound * (1.0 + set_tolerance),
          "the end speed sdot = {} exceeds the largest admissible sdot = {} at the "
          "last grid point {} (s = {}) (speed, pump or max_sdot_squared limit)",
          end_sdot, std::sqrt(end_bound), last, path.s[last]);
  lo[last] = hi[last] = std::min(end_x, end_bound);
  IntervalConstraints constraints;
  for (std::size_t k = last; k-- > 0;) {
    solver.interval_constraints(k, bound[k], interior[k], constraints);
    controllable_set(constraints, path.s[k + 1] - path.s[k], lo[k + 1], hi[k + 1], lo[k], hi[k]);
    if (lo[k] > hi[k]) {
      require(lo[k] - hi[k] <= set_tolerance * lo[k] && std::isfinite(lo[k]),
              "the end speed sdot = {} at s = {} cannot be reached: at grid point "
              "{} (s = {}) the limits allow sdot <= {}, but grid point {} (s = {}) "
              "needs sdot >= {}, more than the acceleration limits can gain in "
              "between",
              end_sdot, path.s[last], k, path.s[k], std::sqrt(constraints.x_max), k + 1,
              path.s[k + 1], std::sqrt(lo[k + 1]));
      lo[k] = hi[k];
    }
  }

  double x0 = start_sdot * start_sdot;
  if (!clamp_with_tolerance(x0, lo[0], hi[0])) {
    const double start_bound = bound[0];
    require(x0 <= start_bound,
            "the start speed sdot = {} exceeds the largest admissible sdot = {} at "
            "grid point 0 (s = {}) (speed, pump or max_sdot_squared limit)",
            start_sdot, std::sqrt(start_bound), path.s[0]);
    require(x0 <= hi[0],
            "the start speed sdot = {} at s = {} is too fast to slow down in time "
            "for the limits further along the path (or for the end speed sdot = {}); "
            "the largest admissible start speed is sdot = {}",
            start_sdot, path.s[0], end_sdot, std::sqrt(hi[0]));
    fail(
        fmt::format("the end speed sdot = {} at s = {} cannot be reached from the "
                    "start speed sdot = {}: the acceleration limits need a start "
                    "speed of at least sdot = {} at grid point 0 (s = {})",
                    end_sdot, path.s[last], start_sdot, std::sqrt(lo[0]), path.s[0]));
  }

  // The forward greedy pass: the largest u that keeps x_k+1 in K_k+1.
  TimeLaw law;
  law.grid_ = path.s;
  law.sdot_squared_.resize(n);
  law.sddot_.resize(last);
  law.times_.resize(n);
  std::vector<double>& x = law.sdot_squared_;
  std::vector<double>& u = law.sddot_;
  x[0] = x0;
  law.times_[0] = 0.0;
  for (std::size_t k = 0; k < last; ++k) {
    const double delta = path.s[k + 1] - path.s[k];
    solver.interval_constraints(k, bound[k], interior[k], constraints);
    double u_lo = 0.0;
    double u_hi = 0.0;
    control_range(constraints, delta, x[k], u_lo, u_hi);
    if (delta > 0.0) {
      const double u_best = std::min(u_hi, (hi[k + 1] - x[k]) / (2.0 * delta));
      x[k + 1] = std::max(0.0, std::clamp(x[k] + 2.0 * delta * u_best, lo[k + 1], hi[k + 1]));
      u[k] = (x[k + 1] - x[k]) / (2.0 * delta);
      const double sdot_sum = std::sqrt(x[k]) + std::sqrt(x[k + 1]);
      require(sdot_sum > 0.0,
              "grid points {} and {} (s = {} to {}) both force sdot = 0: the path "
              "cannot be traversed between them",
              k, k + 1, path.s[k], path.s[k + 1]);
      law.times_[k + 1] = law.times_[k] + 2.0 * delta / sdot_sum;
    } else {
      u[k] = u_lo <= u_hi ? std::clamp(0.0, u_lo, u_hi) : 0.0;
      x[k + 1] = x[k];
      law.times_[k + 1] = law.times_[k];
    }
  }

  // The safety check between grid points, and the uniform time dilation it may call for.
  const double ratio = largest_limit_ratio(path, limits, x, u);
  if (ratio > 1.0 - dilation_margin) {
    const double c = ratio / (1.0 - dilation_margin);
    const double inverse_c2 = 1.0 / (c * c);
    for (double& value : x) value *= inverse_c2;
    for (double& value : u) value *= inverse_c2;
    for (double& value : law.times_) value *= c;
    law.dilation_ = c;
  }
  return law;
}

}  // namespace exmo
