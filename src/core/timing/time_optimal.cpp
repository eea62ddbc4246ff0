#include "exmo/core/timing/time_optimal.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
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
//! Each cylinder's acceleration limit holds on the four Bernstein coefficients of its cubic.
constexpr int cylinder_constraints = 12;
//! And the program's own bound on |u| (max_sddot) is one more, with slope 0.
constexpr int acceleration_constraints = cylinder_constraints + 1;

double squared(double value) { return value * value; }

//! A cubic on θ ∈ [0, 1] by its Bernstein coefficients: it lies within their hull there, and so
//! does each of its derivatives within the hull of theirs (the coefficients' differences).
using Bernstein = std::array<double, 4>;

//! Interval k's model of dL_i/ds: the cubic Hermite interpolant in θ = (s − s_k)/Δ of the grid's
//! (L', L'') at its two ends (one-sided at a break, so exact for a path whose L' is a polynomial
//! of degree ≤ 3 between grid points: linear, blend and cubic paths in cylinder space).
Bernstein first_derivative_model(const PathGrid& path, std::size_t k, int i, double delta) {
  const double f0 = path.first[k][i];
  const double f1 = path.first[k + 1][i];
  return {f0, f0 + delta * path.second[k][i] / 3.0, f1 - delta * path.second[k + 1][i] / 3.0, f1};
}

//! Bounds over θ ∈ [0, 1] of |p| and of its first two θ-derivatives.
struct CubicBounds {
  double value{0.0};
  double first{0.0};
  double second{0.0};
};

CubicBounds bounds_of(const Bernstein& b) {
  const double d0 = b[1] - b[0], d1 = b[2] - b[1], d2 = b[3] - b[2];
  return {
      std::max(std::max(std::abs(b[0]), std::abs(b[1])), std::max(std::abs(b[2]), std::abs(b[3]))),
      3.0 * std::max(std::max(std::abs(d0), std::abs(d1)), std::abs(d2)),
      6.0 * std::max(std::abs(d1 - d0), std::abs(d2 - d1))};
}

//! How far p(θ)² x(θ) can rise over the chord between its ends, for x linear in θ with
//! 0 ≤ x ≤ x_bound and |dx/dθ| ≤ slope_bound: f − chord = −θ(1 − θ) f''(ξ)/2, at most
//! max|f''|/8, with f'' = 2 (p'² + p p'') x + 4 p p' x'.
double square_margin(const CubicBounds& p, double x_bound, double slope_bound) {
  return (2.0 * (squared(p.first) + p.value * p.second) * x_bound +
          4.0 * p.value * p.first * slope_bound) /
         8.0;
}

//! The least of bounds x ≤ n / d (n > 0, d ≥ 0), compared by cross-multiplying and divided
//! once, so that the four bounds at each end of an interval cost one division: ∞ while every
//! d is 0.
class LeastRatio {
 public:
  void add(double numerator, double denominator) {
    const bool less = numerator * denominator_ < numerator_ * denominator;
    numerator_ = less ? numerator : numerator_;  // selects, not branches: they do not predict
    denominator_ = less ? denominator : denominator_;
  }
  double value() const { return numerator_ / denominator_; }

 private:
  double numerator_{1.0};
  double denominator_{0.0};
};

//! One grid interval's constraints in (u, x_k), u = s̈ on it and x_k = ṡ² at its start:
//! u ∈ [slope·x − half_width, slope·x + half_width] for each acceleration constraint, and
//! x ≤ x_max. An unused constraint has slope 0 and half_width ∞.
struct Interval {
  // No initializers: the solver allocates one per interval and fills each before it is read.
  std::array<double, acceleration_constraints> slope;
  std::array<double, acceleration_constraints> half_width;
  //! 1 / α, α = 1 + 2Δ slope (its sign is α's), 0 where α = 0: what the backward pass
  //! multiplies by.
  std::array<double, acceleration_constraints> inverse_alpha;
  double x_max;
  double delta;
  double inverse_span;  //!< 1 / (2Δ), so that the forward pass multiplies
};

//! The largest x ≤ x_max at which some u satisfies every acceleration constraint of c, that
//! is max_i (m_i x − w_i) ≤ min_j (m_j x + w_j). The gap between the two sides is concave in x
//! and positive at 0, so where it is negative at x_max, Newton steps on the pair that is active
//! there reach its root from above in a few exact steps.
double feasible_up_to(const Interval& c, double x_max) {
  const auto sides = [&c](double x, double& top, double& bottom) {
    top = infinity;
    bottom = -infinity;
    for (int i = 0; i < acceleration_constraints; ++i) {
      top = std::min(top, c.slope[i] * x + c.half_width[i]);
      bottom = std::max(bottom, c.slope[i] * x - c.half_width[i]);
    }
  };
  double top = 0.0, bottom = 0.0;
  sides(x_max, top, bottom);
  for (int step = 0; bottom > top && step < 2 * acceleration_constraints; ++step) {
    int lowest_top = 0, highest_bottom = 0;
    for (int i = 0; i < acceleration_constraints; ++i) {
      if (c.slope[i] * x_max + c.half_width[i] == top) lowest_top = i;
      if (c.slope[i] * x_max - c.half_width[i] == bottom) highest_bottom = i;
    }
    x_max = (c.half_width[lowest_top] + c.half_width[highest_bottom]) /
            (c.slope[highest_bottom] - c.slope[lowest_top]);
    sides(x_max, top, bottom);
  }
  return x_max;
}

[[noreturn]] void fail(const std::string& message) {
  throw Error(ErrorKind::Value, "time_optimal: " + message);
}

//! Throws when the condition fails; the message is only formatted then.
template <typename... Args>
void require(bool condition, fmt::format_string<Args...> format, Args&&... args) {
  if (!condition) fail(fmt::format(format, std::forward<Args>(args)...));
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

  //! The bound on x at grid point k from speed, pump, the extra bound, and the acceleration
  //! limits of cylinders that do not move there (L' = 0: |L''| x ≤ a, as at a cusp); infinite
  //! when nothing bounds it.
  double point_bound(std::size_t k) const {
    const Vec3& first = path_.first[k];
    double rate = 0.0;           // the largest of |L_i'| / v_i and Σ A_i |L_i'| / Q
    double flow_per_sdot = 0.0;  // m³ per unit s
    for (int i = 0; i < 3; ++i) {
      const double magnitude = std::abs(first[i]);
      rate = std::max(rate, magnitude * inverse_speed_[i]);
      flow_per_sdot += area(i, first[i]) * magnitude;
    }
    rate = std::max(rate, flow_per_sdot * inverse_flow_);
    double bound = rate > zero_first_ * inverse_speed_.maxCoeff() ? 1.0 / squared(rate) : infinity;
    for (int i = 0; i < 3; ++i) {
      if (std::abs(first[i]) <= zero_first_) {
        if (const double second = std::abs(path_.second[k][i]); second > 0.0) {
          bound = std::min(bound, limits_.max_acceleration[i] / second);
        }
      }
    }
    if (!path_.max_sdot_squared.empty()) bound = std::min(bound, path_.max_sdot_squared[k]);
    return bound;
  }

  //! Interval k's constraints, such that they hold at every θ of its model (docs/time_optimal.md):
  //! the acceleration limits on the Bernstein coefficients of each a_i(θ), which are linear in
  //! (u, x_k); the speed and pump bounds at both ends, narrowed by how far p(θ)² x(θ) can rise
  //! over its chord, which lower cap[k] and cap[k + 1]. `point` holds the grid points' own bounds.
  void prepare(std::size_t k, const std::vector<double>& point, std::vector<double>& cap,
               Interval& out) const {
    const double delta = path_.s[k + 1] - path_.s[k];
    out.delta = delta;
    if (delta == 0.0) {  // a break: x goes on unchanged, u means nothing
      out.x_max = cap[k];
      return;
    }
    const double inverse_delta = 1.0 / delta;
    out.inverse_span = 0.5 * inverse_delta;
    // A priori bounds along the interval, which the constraints imply: x ≤ x_bound, and
    // |u| ≤ u_bound, since x_k, x_k+1 ∈ [0, x_bound] and by each acceleration limit at an end.
    const double x_bound = std::max(point[k], point[k + 1]);
    double u_bound = x_bound * out.inverse_span;
    double x_max = cap[k];
    std::array<Bernstein, 3> model;
    // Constraint 4i + j is the j-th Bernstein coefficient of cylinder i's a_i(θ): c_u u + c_x x_k.
    std::array<double, cylinder_constraints> u_coefficient, x_coefficient, limit;
    for (int i = 0; i < 3; ++i) {
      const Bernstein& b = model[i] = first_derivative_model(path_, k, i, delta);
      // a_i(θ) = p(θ) u + p'(θ) x(θ) / Δ, p the model of L_i', x(θ) = x_k + 2Δθ u: a cubic whose
      // Bernstein coefficients are those of p times u plus those of the product p' x / Δ (p' of
      // degree 2, coefficients 3 (b_j+1 − b_j)), and a_i lies within their hull.
      const double c0 = 3.0 * (b[1] - b[0]), c1 = 3.0 * (b[2] - b[1]), c2 = 3.0 * (b[3] - b[2]);
      const int c = 4 * i;
      u_coefficient[c] = b[0];
      u_coefficient[c + 1] = b[1] + 2.0 * c0 / 3.0;
      u_coefficient[c + 2] = b[2] + 4.0 * c1 / 3.0;
      u_coefficient[c + 3] = b[3] + 2.0 * c2;
      x_coefficient[c] = c0 * inverse_delta;
      x_coefficient[c + 1] = (c0 + 2.0 * c1) * inverse_delta / 3.0;
      x_coefficient[c + 2] = (2.0 * c1 + c2) * inverse_delta / 3.0;
      x_coefficient[c + 3] = c2 * inverse_delta;
      limit[c] = limit[c + 1] = limit[c + 2] = limit[c + 3] = limits_.max_acceleration[i];
    }
    // u ∈ [m x − w, m x + w], m = −c_x / c_u, w = a / |c_u|, and 1 / α = c_u / (c_u − 2Δ c_x)
    // (0 where α = 0), from one division each; written without branches, so that it vectorizes.
    // Where c_u counts as zero the constraint bounds x alone and is left unused (m = 0, w = ∞).
    bool still = false;
    for (int c = 0; c < cylinder_constraints; ++c) {
      const double u_part = u_coefficient[c];
      const bool moving = std::abs(u_part) > zero_first_;
      still = still || !moving;
      const double lead = u_part - 2.0 * delta * x_coefficient[c];
      const double lead_or_one = lead != 0.0 ? lead : 1.0;
      const double reciprocal = 1.0 / (u_part * lead_or_one);
      const double inverse = lead_or_one * reciprocal;
      out.slope[c] = moving ? -x_coefficient[c] * inverse : 0.0;
      out.half_width[c] = moving ? limit[c] * std::abs(inverse) : infinity;
      out.inverse_alpha[c] = moving ? (lead != 0.0 ? u_part * u_part * reciprocal : 0.0) : 1.0;
    }
    // |u| ≤ max_sddot: u ∈ [0·x − m, 0·x + m], α = 1.
    out.slope[cylinder_constraints] = 0.0;
    out.half_width[cylinder_constraints] = path_.max_sddot.empty() ? infinity : path_.max_sddot[k];
    out.inverse_alpha[cylinder_constraints] = 1.0;
    if (still) {
      for (int c = 0; c < cylinder_constraints; ++c) {
        if (!(std::abs(u_coefficient[c]) > zero_first_) && x_coefficient[c] != 0.0) {
          x_max = std::min(x_max, limit[c] / std::abs(x_coefficient[c]));
        }
      }
    }
    // The ends' coefficients are the exact values there: |u| ≤ (a + |c_x| x) / |c_u| = w + |m| x.
    for (int i = 0; i < 3; ++i) {
      for (const int c : {4 * i, 4 * i + 3}) {
        u_bound = std::min(u_bound, out.half_width[c] + std::abs(out.slope[c]) * x_bound);
      }
    }
    const double slope_bound = 2.0 * delta * u_bound;  // of x(θ)

    LeastRatio start_cap, end_cap;
    // The speed or pump bound p(θ)² x(θ) ≤ limit², p one cylinder's L' or the flow per unit ṡ:
    // at both ends with the margin, or, where the margin would take half the limit (a coarse
    // grid), x ≤ limit² / max p² at both (x is linear, so it is largest at an end).
    const auto bound_square = [&](const Bernstein& p, double limit_squared) {
      const CubicBounds b = bounds_of(p);
      if (const double room = limit_squared - square_margin(b, x_bound, slope_bound);
          room >= 0.5 * limit_squared) {
        start_cap.add(room, squared(p[0]));
        end_cap.add(room, squared(p[3]));
      } else {
        start_cap.add(limit_squared, squared(b.value));
        end_cap.add(limit_squared, squared(b.value));
      }
    };
    Bernstein flow{};  // an upper bound of Σ A_i |L_i'(θ)|, equal to it at both ends
    for (int i = 0; i < 3; ++i) {
      bound_square(model[i], squared(limits_.max_speed[i]));
      for (int j = 0; j < 4; ++j) flow[j] += area(i, model[i][j]) * std::abs(model[i][j]);
    }
    if (inverse_flow_ > 0.0) bound_square(flow, squared(limits_.pump_flow_m3s));
    cap[k] = std::min(cap[k], start_cap.value());
    cap[k + 1] = std::min(cap[k + 1], end_cap.value());
    out.x_max = feasible_up_to(out, std::min(x_max, cap[k]));
  }

 private:
  //! The area that the pump fills per metre of cylinder i moving at dL/dt of rate's sign.
  double area(int i, double rate) const {
    return rate > 0.0 ? limits_.extend_area[i] : limits_.retract_area[i];
  }

  const PathGrid& path_;
  const CylinderLimits& limits_;
  Vec3 inverse_speed_;
  double inverse_flow_{0.0};  //!< 1/Q, 0 without a pump limit
  double zero_first_{0.0};
};

//! The closed-form one-step set: the x in [0, x_max] for which some u satisfies every
//! constraint and x + 2Δu ∈ [target_lo, target_hi]. Empty when lo > hi.
void controllable_set(const Interval& c, double target_lo, double target_hi, double& lo_out,
                      double& hi_out) {
  // Locals, not the outputs: they may alias c's doubles for all the compiler knows, which would
  // keep them in memory through the loop.
  double lo = 0.0;
  double hi = c.x_max;
  if (c.delta == 0.0) {
    lo_out = std::max(lo, target_lo);
    hi_out = std::min(hi, target_hi);
    return;
  }
  const double span = 2.0 * c.delta;
  for (int i = 0; i < acceleration_constraints; ++i) {
    // x + 2Δ lo_i(x) ≤ target_hi and x + 2Δ hi_i(x) ≥ target_lo.
    const double reach = span * c.half_width[i];
    const double upper = target_hi + reach;  // α x ≤ upper, upper ≥ 0
    const double lower = target_lo - reach;  // α x ≥ lower
    const double inverse_alpha = c.inverse_alpha[i];
    if (inverse_alpha > 0.0) {
      hi = std::min(hi, upper * inverse_alpha);
      lo = std::max(lo, lower * inverse_alpha);
    } else if (inverse_alpha < 0.0) {
      hi = std::min(hi, lower * inverse_alpha);  // upper / α ≤ 0 bounds nothing
    } else if (lower > 0.0) {
      lo = infinity;
    }
  }
  lo_out = lo;
  hi_out = hi;
}

//! The largest admissible u at x for interval constraints c.
double largest_control(const Interval& c, double x) {
  double u_hi = infinity;
  for (int i = 0; i < acceleration_constraints; ++i) {
    u_hi = std::min(u_hi, c.slope[i] * x + c.half_width[i]);
  }
  return u_hi;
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
  require(path.max_sddot.empty() || path.max_sddot.size() + 1 == n,
          "max_sddot has {} values for {} grid intervals", path.max_sddot.size(), n - 1);
  for (std::size_t k = 0; k < n; ++k) {
    require(std::isfinite(path.s[k]) && path.first[k].allFinite() && path.second[k].allFinite(),
            "grid point {} is not finite", k);
    if (!path.max_sdot_squared.empty()) {
      require(path.max_sdot_squared[k] >= 0.0,
              "max_sdot_squared at grid point {} (s = {}) is {}, not >= 0", k, path.s[k],
              path.max_sdot_squared[k]);
    }
    if (k + 1 < n && !path.max_sddot.empty()) {
      require(path.max_sddot[k] > 0.0, "max_sddot on grid interval {} (s = {}) is {}, not > 0", k,
              path.s[k], path.max_sddot[k]);
    }
    if (k + 1 < n) {
      require(path.s[k + 1] >= path.s[k],
              "the grid decreases from s = {} (point {}) to s = {} (point {})", path.s[k], k,
              path.s[k + 1], k + 1);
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

}  // namespace

TimeLaw time_optimal(const PathGrid& path, const CylinderLimits& limits, double start_sdot,
                     double end_sdot) {
  validate(path, limits, start_sdot, end_sdot);
  const std::size_t n = path.s.size();
  const std::size_t last = n - 1;
  const Solver solver(path, limits);

  // Work arrays: the points' own bounds, their caps with the intervals' margins, K_k = [lo, hi].
  std::vector<double> point(n), cap(n), lo(n), hi(n);
  const auto intervals = std::make_unique_for_overwrite<Interval[]>(last);
  for (std::size_t k = 0; k < n; ++k) {
    point[k] = solver.point_bound(k);
    require(std::isfinite(point[k]),
            "grid point {} (s = {}): nothing bounds sdot there (dL/ds = 0 and "
            "d²L/ds² = 0 for every cylinder); give max_sdot_squared or "
            "reparametrize the path",
            k, path.s[k]);
  }
  cap = point;
  for (std::size_t k = 0; k < last; ++k) solver.prepare(k, point, cap, intervals[k]);
  const double end_x = end_sdot * end_sdot;
  require(end_x <= cap[last] * (1.0 + set_tolerance),
          "the end speed sdot = {} exceeds the largest admissible sdot = {} at the "
          "last grid point {} (s = {}) (speed, pump or max_sdot_squared limit)",
          end_sdot, std::sqrt(cap[last]), last, path.s[last]);

  // The controllable sets K_k = [lo[k], hi[k]] of x = sdot², by the backward pass.
  lo[last] = hi[last] = std::min(end_x, cap[last]);
  for (std::size_t k = last; k-- > 0;) {
    const Interval& interval = intervals[k];
    controllable_set(interval, lo[k + 1], hi[k + 1], lo[k], hi[k]);
    if (lo[k] > hi[k]) {
      require(lo[k] - hi[k] <= set_tolerance * lo[k] && std::isfinite(lo[k]),
              "the end speed sdot = {} at s = {} cannot be reached: at grid point "
              "{} (s = {}) the limits allow sdot <= {}, but grid point {} (s = {}) "
              "needs sdot >= {}, more than the acceleration limits can gain in "
              "between",
              end_sdot, path.s[last], k, path.s[k], std::sqrt(interval.x_max), k + 1, path.s[k + 1],
              std::sqrt(lo[k + 1]));
      lo[k] = hi[k];
    }
  }

  TimeLaw law;
  law.grid_ = path.s;
  law.sdot_squared_.resize(n);
  law.sddot_.resize(last);
  law.times_.resize(n);
  std::vector<double>& x = law.sdot_squared_;
  std::vector<double>& u = law.sddot_;
  x[0] = start_sdot * start_sdot;
  if (!clamp_with_tolerance(x[0], lo[0], hi[0])) {
    require(x[0] <= cap[0],
            "the start speed sdot = {} exceeds the largest admissible sdot = {} at "
            "grid point 0 (s = {}) (speed, pump or max_sdot_squared limit)",
            start_sdot, std::sqrt(cap[0]), path.s[0]);
    require(x[0] <= hi[0],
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

  // The forward greedy pass: the largest u that keeps x_k+1 in K_k+1. Every constraint holds
  // between the grid points too, so the law is final: no check, no re-solve.
  law.times_[0] = 0.0;
  double sdot = std::sqrt(x[0]);
  for (std::size_t k = 0; k < last; ++k) {
    const Interval& interval = intervals[k];
    if (interval.delta == 0.0) {  // a break or a corner: ṡ goes on, no time passes
      u[k] = 0.0;
      x[k + 1] = x[k];
      law.times_[k + 1] = law.times_[k];
      continue;
    }
    const double u_best =
        std::min(largest_control(interval, x[k]), (hi[k + 1] - x[k]) * interval.inverse_span);
    x[k + 1] =
        std::max(0.0, std::clamp(x[k] + 2.0 * interval.delta * u_best, lo[k + 1], hi[k + 1]));
    u[k] = (x[k + 1] - x[k]) * interval.inverse_span;
    const double next_sdot = std::sqrt(x[k + 1]);
    const double speeds = sdot + next_sdot;
    require(speeds > 0.0,
            "grid points {} and {} (s = {} to {}) both force sdot = 0: the path "
            "cannot be traversed between them",
            k, k + 1, path.s[k], path.s[k + 1]);
    law.times_[k + 1] = law.times_[k] + 2.0 * interval.delta / speeds;
    sdot = next_sdot;
  }
  return law;
}

}  // namespace exmo
