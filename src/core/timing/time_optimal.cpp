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
//! The exact check between grid points accepts a ratio to a limit up to 1 + this (rounding).
constexpr double check_tolerance = 1e-9;
//! An interval the check finds over a limit has that limit scaled to bring its ratio to 1 − this.
constexpr double refinement_margin = 1e-6;
//! θ; a maximum found at a root this close to the true one is off by its square, ~1e-16.
constexpr double root_tolerance = 1e-8;
//! Re-solves after tightening the intervals the check found over a limit.
constexpr int max_refinements = 8;
//! The acceleration limits hold at θ = 0, 1/2, 1 of every interval: three points per cylinder.
constexpr int acceleration_points = 3;
constexpr int max_constraints = 3 * acceleration_points;
//! Interior points θ = j / interior_subdivisions of every interval at which the passes also keep
//! the linearly interpolated ṡ² under the speed and pump bounds (those bounds are curved in s).
constexpr int interior_subdivisions = 4;
constexpr int interior_points = interior_subdivisions - 1;
//! Speed and pump points per interval: the fixed ones and one the exact check may place at the
//! peak of an excess it found (an exchange step: the next solve holds the bound right there).
constexpr int speed_points = interior_points + 1;

double squared(double value) { return value * value; }

//! A polynomial c0 + c1 θ + c2 θ² + c3 θ³.
using Cubic = std::array<double, 4>;

double value_at(const Cubic& c, double t) { return c[0] + t * (c[1] + t * (c[2] + t * c[3])); }

//! The roots of c0 + c1 t + c2 t² in the open interval (lo, hi), ascending; returns how many.
int quadratic_roots(double c0, double c1, double c2, double lo, double hi,
                    std::array<double, 2>& roots) {
  int count = 0;
  const auto keep = [&](double t) {
    if (t > lo && t < hi) roots[count++] = t;
  };
  if (c2 == 0.0) {
    if (c1 != 0.0) keep(-c0 / c1);
    return count;
  }
  const double discriminant = c1 * c1 - 4.0 * c2 * c0;
  if (discriminant < 0.0) return 0;
  // The stable pair of formulas: no cancellation between −c1 and the root.
  const double q = -0.5 * (c1 + std::copysign(std::sqrt(discriminant), c1));
  double a = q / c2, b = q != 0.0 ? c0 / q : a;
  if (a > b) std::swap(a, b);
  keep(a);
  if (b != a) keep(b);
  return count;
}

//! The roots of a cubic in (lo, hi), ascending, to root_tolerance: the interval is cut where the
//! cubic turns, and each monotone piece with a change of sign is solved by regula falsi with
//! the Illinois halving, which converges superlinearly and never leaves its bracket.
int cubic_roots(const Cubic& c, double lo, double hi, std::array<double, 3>& roots) {
  // The derivative c1 + 2 c2 t + 3 c3 t²; where its Bernstein coefficients on [0, 1] share one
  // sign it has no root in [0, 1] ⊇ [lo, hi], and no square root need be taken.
  const double d0 = c[1], d_half = c[1] + c[2], d1 = c[1] + 2.0 * c[2] + 3.0 * c[3];
  const bool monotone =
      lo >= 0.0 && hi <= 1.0 &&
      ((d0 > 0.0 && d_half > 0.0 && d1 > 0.0) || (d0 < 0.0 && d_half < 0.0 && d1 < 0.0));
  std::array<double, 2> turns{};
  const int turn_count =
      monotone ? 0 : quadratic_roots(c[1], 2.0 * c[2], 3.0 * c[3], lo, hi, turns);
  std::array<double, 4> ends{lo};
  for (int j = 0; j < turn_count; ++j) ends[j + 1] = turns[j];
  ends[turn_count + 1] = hi;
  int count = 0;
  for (int piece = 0; piece <= turn_count; ++piece) {
    double a = ends[piece], b = ends[piece + 1];
    double fa = value_at(c, a), fb = value_at(c, b);
    if (fa == 0.0 || fb == 0.0 || (fa < 0.0) == (fb < 0.0)) continue;
    double t = a;
    int kept_side = 0;  // which end the last two steps kept: −1 a, +1 b
    for (int iteration = 0; iteration < 100 && b - a > root_tolerance; ++iteration) {
      const double rise = fb - fa, run = b - a;  // the secant's slope is rise / run
      t = (a * fb - b * fa) / rise;
      const double ft = value_at(c, t);
      // Zero, or within root_tolerance of the root by the secant's slope (a Newton step's
      // length); the bracket's far end may lag behind for several more steps.
      if (std::abs(ft) * run <= root_tolerance * std::abs(rise)) {
        a = b = t;
        break;
      }
      if ((ft < 0.0) == (fa < 0.0)) {
        a = t;
        fa = ft;
        if (kept_side == 1) fb *= 0.5;  // b kept twice: halve its value (Illinois)
        kept_side = 1;
      } else {
        b = t;
        fb = ft;
        if (kept_side == -1) fa *= 0.5;
        kept_side = -1;
      }
    }
    roots[count++] = 0.5 * (a + b);
  }
  return count;
}

//! max |c(θ)| over θ ∈ [0, 1]: the ends and the turning points, in closed form.
double largest_magnitude(const Cubic& c) {
  double largest = std::max(std::abs(c[0]), std::abs(c[0] + c[1] + c[2] + c[3]));
  std::array<double, 2> turns{};
  const int count = quadratic_roots(c[1], 2.0 * c[2], 3.0 * c[3], 0.0, 1.0, turns);
  for (int j = 0; j < count; ++j) largest = std::max(largest, std::abs(value_at(c, turns[j])));
  return largest;
}

//! The Bernstein coefficients of c on [0, 1]: c lies within their hull there.
Cubic bernstein(const Cubic& c) {
  return {c[0], c[0] + c[1] / 3.0, c[0] + (2.0 * c[1] + c[2]) / 3.0, c[0] + c[1] + c[2] + c[3]};
}

//! An upper bound of max |c(θ)| over θ ∈ [0, 1], with no root: the largest Bernstein
//! coefficient. A screen: where it clears a limit, largest_magnitude need not run.
double magnitude_bound(const Cubic& c) {
  const Cubic b = bernstein(c);
  return std::max(std::max(std::abs(b[0]), std::abs(b[1])),
                  std::max(std::abs(b[2]), std::abs(b[3])));
}

//! True when c keeps one strict sign on [0, 1] (all its Bernstein coefficients do), so it has no
//! root there; false does not mean it has one.
bool keeps_sign(const Cubic& c) {
  const Cubic b = bernstein(c);
  return (b[0] > 0.0 && b[1] > 0.0 && b[2] > 0.0 && b[3] > 0.0) ||
         (b[0] < 0.0 && b[1] < 0.0 && b[2] < 0.0 && b[3] < 0.0);
}

//! max p(θ)² x(θ) over θ ∈ [lo, hi], x(θ) = x0 + slope θ ≥ 0, and where (`peak`): at the ends,
//! or where d(p² x)/dθ = p (2 p' x + p x') vanishes with p ≠ 0, the roots of a cubic.
double largest_square_times_linear(const Cubic& p, double x0, double slope, double lo, double hi,
                                   double& peak) {
  const auto at = [&](double t) { return squared(value_at(p, t)) * std::max(0.0, x0 + slope * t); };
  double largest = at(lo);
  peak = lo;
  const auto consider = [&](double t) {
    if (const double value = at(t); value > largest) {
      largest = value;
      peak = t;
    }
  };
  consider(hi);
  const Cubic h{2.0 * p[1] * x0 + slope * p[0], 4.0 * p[2] * x0 + 3.0 * p[1] * slope,
                6.0 * p[3] * x0 + 5.0 * p[2] * slope, 7.0 * p[3] * slope};
  std::array<double, 3> roots{};
  const int count = cubic_roots(h, lo, hi, roots);
  for (int j = 0; j < count; ++j) consider(roots[j]);
  return largest;
}

//! Interval k's model of dL_i/ds: the cubic Hermite interpolant in θ = (s − s_k)/Δ of the grid's
//! (L', L'') at its two ends (one-sided at a break, so exact for a path whose L' is a polynomial
//! of degree ≤ 3 between grid points: linear, blend and cubic paths in cylinder space).
Cubic first_derivative_model(const PathGrid& path, std::size_t k, int i, double delta) {
  const double f0 = path.first[k][i];
  const double f1 = path.first[k + 1][i];
  const double c1 = delta * path.second[k][i];
  const double d1 = delta * path.second[k + 1][i];
  return {f0, c1, 3.0 * (f1 - f0) - 2.0 * c1 - d1, 2.0 * (f0 - f1) + c1 + d1};
}

//! The constraints of one grid interval in (u, x_k): u ∈ [slope·x − half_width,
//! slope·x + half_width] for each acceleration constraint, x ≤ x_max, and
//! x + 2Δθ_j u ≤ interior[j] at the interval's interior points θ_j.
struct IntervalConstraints {
  std::array<double, max_constraints> slope{};
  std::array<double, max_constraints> half_width{};
  int count{0};
  double x_max{infinity};
  double x_end_max{infinity};  //!< on x_k+1, where the check tightened the interval's speed
  std::array<double, speed_points> theta{};
  std::array<double, speed_points> interior{};
  // From the model (its reciprocals are taken once per interval, not per re-solve), so that
  // the passes multiply instead of dividing:
  //! 1 / α, α = 1 + 2Δ slope (its sign is α's), 0 where α = 0
  std::array<double, max_constraints> inverse_alpha{};
  std::array<double, max_constraints> reach{};      //!< 2Δ half_width
  std::array<double, speed_points> inverse_lead{};  //!< 1 / (1 − θ_j)
  std::array<double, speed_points> inverse_step{};  //!< 1 / (2Δθ_j)
};

constexpr double interior_theta(int j) {
  return static_cast<double>(j + 1) / interior_subdivisions;
}

//! One interval's acceleration constraints, −a_i ≤ c_u u + c_x x_k ≤ a_i at θ = 0, 1/2, 1 (with
//! x(θ) = x_k + 2Δθ u: c_u = L'(θ) + 2Δθ L''(θ), c_x = L''(θ)), and its interior speed bounds.
struct IntervalModel {
  std::array<double, max_constraints> x_coefficient{};
  //! 1 / c_u, 0 where |c_u| counts as zero (the constraint then bounds x alone).
  std::array<double, max_constraints> inverse_u{};
  //! 1 / α, α = 1 + 2Δ m, m = −c_x / c_u (0 where α = 0): what the passes multiply by.
  std::array<double, max_constraints> inverse_alpha{};
  //! θ_j = (j + 1) / interior_subdivisions, and a last one unused (bound ∞) until the check
  //! places it.
  std::array<double, speed_points> theta{};
  std::array<double, speed_points> interior{};
  std::array<double, speed_points> inverse_lead{};  //!< 1 / (1 − θ_j)
  std::array<double, speed_points> inverse_step{};  //!< 1 / (2Δθ_j)

  //! Puts speed and pump point j at θ with bound B on x there.
  void place(int j, double t, double bound, double delta) {
    theta[j] = t;
    interior[j] = bound;
    inverse_lead[j] = 1.0 / (1.0 - t);
    inverse_step[j] = 1.0 / (2.0 * delta * t);
  }
};

//! What the exact check asks of the next solve: per interval, factors ≤ 1 on each cylinder's
//! acceleration limit and on the speed and pump bounds of ṡ².
struct Tightening {
  std::vector<Vec3> acceleration;
  std::vector<double> sdot_squared;
};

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

  //! Interval k's acceleration coefficients and interior speed and pump bounds, from its model.
  void model(std::size_t k, IntervalModel& out) const {
    const double delta = path_.s[k + 1] - path_.s[k];
    if (delta == 0.0) return;  // a break: x is continuous, u means nothing
    std::array<Cubic, 3> first;
    for (int i = 0; i < 3; ++i) first[i] = first_derivative_model(path_, k, i, delta);
    for (int point = 0; point < acceleration_points; ++point) {
      const double t = 0.5 * point;
      for (int i = 0; i < 3; ++i) {
        const Cubic& c = first[i];
        const double second = (c[1] + t * (2.0 * c[2] + 3.0 * t * c[3])) / delta;
        const double u_coefficient = value_at(c, t) + 2.0 * delta * t * second;
        const int constraint = 3 * point + i;
        out.x_coefficient[constraint] = second;
        out.inverse_u[constraint] = 0.0;
        out.inverse_alpha[constraint] = 0.0;
        if (std::abs(u_coefficient) > zero_first_) {
          const double inverse = 1.0 / u_coefficient;
          const double alpha = 1.0 + 2.0 * delta * (-second * inverse);
          out.inverse_u[constraint] = inverse;
          out.inverse_alpha[constraint] = alpha != 0.0 ? 1.0 / alpha : 0.0;
        }
      }
    }
    out.place(interior_points, 0.5, infinity, delta);
    for (int j = 0; j < interior_points; ++j) {
      const double t = interior_theta(j);
      out.place(
          j, t,
          speed_pump_bound({value_at(first[0], t), value_at(first[1], t), value_at(first[2], t)}),
          delta);
    }
  }

  //! The bound on x at grid point k from speed, pump, the extra bound, and the acceleration
  //! limits of cylinders that do not move there (L' = 0: |L''| x ≤ a, as at a cusp).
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

  //! Interval k's constraints under the tightening factors: its acceleration limits, `x_max`
  //! (the point bound at s_k) and the interior bounds.
  void interval_constraints(std::size_t k, const IntervalModel& model, double x_max,
                            double x_end_max, const Tightening& tightening,
                            IntervalConstraints& out) const {
    const double speed_factor = tightening.sdot_squared[k];
    out.count = 0;
    out.x_max = x_max * speed_factor;
    out.x_end_max = speed_factor < 1.0 ? x_end_max * speed_factor : infinity;
    out.theta = model.theta;
    out.inverse_lead = model.inverse_lead;
    out.inverse_step = model.inverse_step;
    for (int j = 0; j < speed_points; ++j) out.interior[j] = model.interior[j] * speed_factor;
    const double delta = path_.s[k + 1] - path_.s[k];
    if (delta == 0.0) return;
    for (int c = 0; c < max_constraints; ++c) {
      const int i = c % 3;
      const double inverse = model.inverse_u[c];
      const double x_coefficient = model.x_coefficient[c];
      const double limit = limits_.max_acceleration[i] * tightening.acceleration[k][i];
      if (inverse != 0.0) {
        out.slope[out.count] = -x_coefficient * inverse;
        out.half_width[out.count] = limit * std::abs(inverse);
        out.inverse_alpha[out.count] = model.inverse_alpha[c];
        out.reach[out.count] = 2.0 * delta * out.half_width[out.count];
        ++out.count;
      } else if (x_coefficient != 0.0) {
        out.x_max = std::min(out.x_max, limit / std::abs(x_coefficient));
      }
    }
  }

  //! The exact largest ratios to their limits along interval k of the law (x_k, u), on the
  //! interval's model of L': per cylinder acceleration, and the speed or pump ratio of ṡ².
  void interval_ratios(std::size_t k, double x, double u, Vec3& acceleration, double& sdot_squared,
                       double& peak) const {
    acceleration.setZero();
    sdot_squared = 0.0;
    peak = 0.5;
    const double delta = path_.s[k + 1] - path_.s[k];
    if (delta == 0.0) return;
    const double slope = 2.0 * u * delta;  // dx/dθ
    std::array<Cubic, 3> first;
    for (int i = 0; i < 3; ++i) first[i] = first_derivative_model(path_, k, i, delta);
    const double x_end = std::max(0.0, x + slope);
    const double x_largest = std::max(x, x_end);
    double pump_screen = 0.0;  // an upper bound of Σ A_i |L_i'|
    for (int i = 0; i < 3; ++i) {
      const Cubic& c = first[i];
      // a_i(θ) = L' u + L'' x(θ), L'' = (dL'/dθ)/Δ: a cubic in θ.
      const double r = x / delta;
      const Cubic a{u * c[0] + r * c[1], 3.0 * u * c[1] + 2.0 * r * c[2],
                    5.0 * u * c[2] + 3.0 * r * c[3], 7.0 * u * c[3]};
      // Exact where the screen does not clear the limit; below 1 either way where it does.
      const double limit = limits_.max_acceleration[i];
      const double screen = magnitude_bound(a);
      acceleration[i] = (screen <= limit ? screen : largest_magnitude(a)) / limit;
      const double largest_first = magnitude_bound(c);
      pump_screen += std::max(limits_.extend_area[i], limits_.retract_area[i]) * largest_first;
      // The speed: exact only where the cheap bound (max|L'|)² · max x does not clear the limit.
      const double v2 = squared(limits_.max_speed[i]);
      double speed = squared(largest_first) * x_largest / v2;
      double at = 0.5;
      if (speed > 1.0) speed = largest_square_times_linear(c, x, slope, 0.0, 1.0, at) / v2;
      if (speed > sdot_squared) {
        sdot_squared = speed;
        peak = at;
      }
    }
    if (inverse_flow_ > 0.0 && squared(pump_screen * inverse_flow_) * x_largest > 1.0) {
      double at = 0.5;
      if (const double flow = pump_ratio(first, x, slope, at); flow > sdot_squared) {
        sdot_squared = flow;
        peak = at;
      }
    }
  }

  //! The speed and pump bound on x at θ of interval k, on its model.
  double bound_at(std::size_t k, double theta) const {
    const double delta = path_.s[k + 1] - path_.s[k];
    Vec3 first;
    for (int i = 0; i < 3; ++i) {
      first[i] = value_at(first_derivative_model(path_, k, i, delta), theta);
    }
    return speed_pump_bound(first);
  }

  const PathGrid& path_;
  const CylinderLimits& limits_;
  Vec3 inverse_speed_;
  double inverse_flow_{0.0};  //!< 1/Q, 0 without a pump limit
  double zero_first_{0.0};

 private:
  //! max (Σ A_i |L_i'(θ)|)² x(θ) / Q² on θ ∈ [0, 1]: between the sign changes of the L_i' the
  //! flow per unit ṡ is one cubic.
  double pump_ratio(const std::array<Cubic, 3>& first, double x, double slope, double& peak) const {
    std::array<double, 11> cuts{0.0};
    int count = 1;
    for (const Cubic& c : first) {
      if (keeps_sign(c)) continue;
      std::array<double, 3> roots{};
      const int found = cubic_roots(c, 0.0, 1.0, roots);
      for (int j = 0; j < found; ++j) cuts[count++] = roots[j];
    }
    cuts[count++] = 1.0;
    std::sort(cuts.begin(), cuts.begin() + count);
    double largest = 0.0;
    for (int piece = 0; piece + 1 < count; ++piece) {
      const double lo = cuts[piece], hi = cuts[piece + 1];
      if (!(hi > lo)) continue;
      const double middle = 0.5 * (lo + hi);
      Cubic flow{};
      for (int i = 0; i < 3; ++i) {
        const bool extending = value_at(first[i], middle) > 0.0;
        const double area =
            (extending ? limits_.extend_area[i] : limits_.retract_area[i]) * (extending ? 1 : -1);
        for (int j = 0; j < 4; ++j) flow[j] += area * first[i][j];
      }
      double at = middle;
      if (const double value = largest_square_times_linear(flow, x, slope, lo, hi, at);
          value > largest) {
        largest = value;
        peak = at;
      }
    }
    return largest * squared(inverse_flow_);
  }
};

//! Folds into c.x_max the bounds on x of interval c that do not depend on the next set, once
//! per interval (not per pass): lo_i(x) ≤ hi_j(x) for every pair, |m_i − m_j| x ≤ w_i + w_j
//! (the other side of each pair only bounds x from below by a negative number, and a zero gap
//! gives +inf), and x + 2Δθ lo_i(x) ≤ B at every interior point. Each bound is divided out only
//! when it is tighter than x_max so far.
void fold_static_bounds(IntervalConstraints& c, double delta) {
  if (delta == 0.0) return;
  double x_max = c.x_max;  // a local, as in controllable_set
  for (int i = 0; i < c.count; ++i) {
    for (int j = 0; j < i; ++j) {
      const double gap = std::abs(c.slope[i] - c.slope[j]);
      const double width = c.half_width[i] + c.half_width[j];
      if (width < x_max * gap) x_max = width / gap;
    }
  }
  for (int j = 0; j < speed_points; ++j) {
    const double bound = c.interior[j];
    const double reach = 2.0 * delta * c.theta[j];
    if (!(bound < infinity)) continue;
    for (int i = 0; i < c.count; ++i) {
      const double alpha = 1.0 + reach * c.slope[i];
      const double numerator = bound + reach * c.half_width[i];
      if (alpha > 0.0 && numerator < x_max * alpha) x_max = numerator / alpha;
    }
  }
  c.x_max = x_max;
}

//! The closed-form one-step set: the x in [0, x_max] for which some u satisfies every
//! constraint and x + 2Δu ∈ [target_lo, target_hi]. Empty when lo > hi.
void controllable_set(const IntervalConstraints& c, double delta, double target_lo,
                      double target_hi, double& lo_out, double& hi_out) {
  target_hi = std::min(target_hi, c.x_end_max);
  // Locals, not the outputs: they may alias c's doubles for all the compiler knows, which would
  // keep them in memory through the loops.
  double lo = 0.0;
  double hi = c.x_max;
  if (delta == 0.0) {
    lo_out = std::max(lo, target_lo);
    hi_out = std::min(hi, target_hi);
    return;
  }
  for (int i = 0; i < c.count; ++i) {
    // x + 2Δ lo_i(x) ≤ target_hi and x + 2Δ hi_i(x) ≥ target_lo.
    const double upper = target_hi + c.reach[i];  // α x ≤ upper, upper ≥ 0
    const double lower = target_lo - c.reach[i];  // α x ≥ lower
    if (c.inverse_alpha[i] > 0.0) {
      hi = std::min(hi, upper * c.inverse_alpha[i]);
      lo = std::max(lo, lower * c.inverse_alpha[i]);
    } else if (c.inverse_alpha[i] < 0.0) {
      hi = std::min(hi, lower * c.inverse_alpha[i]);  // upper / α ≤ 0 bounds nothing
    } else if (lower > 0.0) {
      lo = infinity;
    }
  }
  // x + 2Δθ u ≤ B at interior point θ with the greatest u, x + 2Δ u ≥ target_lo, so that
  // (1 − θ) x ≤ B − θ target_lo (the least u's side is folded in already).
  for (int j = 0; j < speed_points; ++j) {
    const double bound = c.interior[j];
    if (!(bound < infinity)) continue;
    hi = std::min(hi, (bound - c.theta[j] * target_lo) * c.inverse_lead[j]);
  }
  lo_out = lo;
  hi_out = hi;
}

//! The admissible u at x for interval constraints c.
void control_range(const IntervalConstraints& c, double delta, double x, double& u_lo_out,
                   double& u_hi_out) {
  double u_lo = -infinity;  // locals, as in controllable_set
  double u_hi = infinity;
  for (int i = 0; i < c.count; ++i) {
    u_lo = std::max(u_lo, c.slope[i] * x - c.half_width[i]);
    u_hi = std::min(u_hi, c.slope[i] * x + c.half_width[i]);
  }
  if (delta > 0.0) {
    for (int j = 0; j < speed_points; ++j) {
      u_hi = std::min(u_hi, (c.interior[j] - x) * c.inverse_step[j]);
    }
  }
  u_lo_out = u_lo;
  u_hi_out = u_hi;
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

  // Work arrays: point bounds, interval models, K_k = [lo, hi], the check's tightening.
  std::vector<double> bound(n), lo(n), hi(n);
  // Each interval's model and its constraints under the tightening, with its static bounds
  // folded in, side by side in one allocation.
  struct Interval {
    IntervalModel model;
    IntervalConstraints constraints;
    double inverse_span{0.0};  //!< 1 / (2Δ), so that the forward pass multiplies
  };
  std::vector<Interval> intervals(last);
  Tightening tightening{std::vector<Vec3>(last, Vec3::Ones()), std::vector<double>(last, 1.0)};
  for (std::size_t k = 0; k < n; ++k) {
    if (k < last) {
      solver.model(k, intervals[k].model);
      const double delta = path.s[k + 1] - path.s[k];
      if (delta > 0.0) intervals[k].inverse_span = 1.0 / (2.0 * delta);
    }
    bound[k] = solver.point_bound(k);
    require(std::isfinite(bound[k]),
            "grid point {} (s = {}): nothing bounds sdot there (dL/ds = 0 and "
            "d²L/ds² = 0 for every cylinder); give max_sdot_squared or "
            "reparametrize the path",
            k, path.s[k]);
  }
  const double end_x = end_sdot * end_sdot;
  const double end_bound = bound[last];
  require(end_x <= end_bound * (1.0 + set_tolerance),
          "the end speed sdot = {} exceeds the largest admissible sdot = {} at the "
          "last grid point {} (s = {}) (speed, pump or max_sdot_squared limit)",
          end_sdot, std::sqrt(end_bound), last, path.s[last]);

  TimeLaw law;
  law.grid_ = path.s;
  law.sdot_squared_.resize(n);
  law.sddot_.resize(last);
  law.times_.resize(n);
  std::vector<double>& x = law.sdot_squared_;
  std::vector<double>& u = law.sddot_;
  const auto prepare = [&](std::size_t k) {
    solver.interval_constraints(k, intervals[k].model, bound[k], bound[k + 1], tightening,
                                intervals[k].constraints);
    fold_static_bounds(intervals[k].constraints, path.s[k + 1] - path.s[k]);
  };
  for (std::size_t k = 0; k < last; ++k) prepare(k);
  // A re-solve redoes only what the tightened intervals can change: K_k where K_k+1 or interval
  // k changed, x_k+1 where x_k, interval k or K_k+1 changed, and the check where x or the
  // interval changed. All of them the first time.
  std::vector<char> tightened(last, 1), set_changed(n, 1), x_changed(n, 1);
  lo[last] = hi[last] = std::min(end_x, end_bound);
  for (int refinement = 0;; ++refinement) {
    // The controllable sets K_k = [lo[k], hi[k]] of x = sdot², by the backward pass.
    for (std::size_t k = last; k-- > 0;) {
      if (!tightened[k] && !set_changed[k + 1]) {
        set_changed[k] = 0;
        continue;
      }
      const double old_lo = lo[k], old_hi = hi[k];
      const IntervalConstraints& constraints = intervals[k].constraints;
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
      set_changed[k] = refinement == 0 || lo[k] != old_lo || hi[k] != old_hi;
    }

    if (set_changed[0]) {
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
      x_changed[0] = refinement == 0 || x0 != x[0];
      x[0] = x0;
    } else {
      x_changed[0] = 0;
    }

    // The forward greedy pass: the largest u that keeps x_k+1 in K_k+1.
    for (std::size_t k = 0; k < last; ++k) {
      if (!x_changed[k] && !tightened[k] && !set_changed[k + 1]) {
        x_changed[k + 1] = 0;
        continue;
      }
      const double delta = path.s[k + 1] - path.s[k];
      const double old_next = x[k + 1];
      if (delta == 0.0) {  // a break or a corner: ṡ goes on, no time passes
        u[k] = 0.0;
        x[k + 1] = x[k];
      } else {
        const IntervalConstraints& constraints = intervals[k].constraints;
        double u_lo = 0.0;
        double u_hi = 0.0;
        control_range(constraints, delta, x[k], u_lo, u_hi);
        const double target_hi = std::min(hi[k + 1], constraints.x_end_max);
        const double inverse_span = intervals[k].inverse_span;
        const double u_best = std::min(u_hi, (target_hi - x[k]) * inverse_span);
        x[k + 1] = std::max(0.0, std::clamp(x[k] + 2.0 * delta * u_best, lo[k + 1], hi[k + 1]));
        u[k] = (x[k + 1] - x[k]) * inverse_span;
        require(x[k] > 0.0 || x[k + 1] > 0.0,
                "grid points {} and {} (s = {} to {}) both force sdot = 0: the path "
                "cannot be traversed between them",
                k, k + 1, path.s[k], path.s[k + 1]);
      }
      x_changed[k + 1] = refinement == 0 || x[k + 1] != old_next;
    }

    // The exact check between grid points, on the intervals whose law or limits changed: an
    // interval over a limit has that limit tightened on it alone, and the passes run again. The
    // law is then the optimum of its grid under constraints that hold everywhere on the grid's
    // model.
    bool exceeded = false;
    // The largest ratio of ṡ² to what the limits allow (its square root is taken once, if needed).
    double worst_squared = 0.0;
    for (std::size_t k = 0; k < last; ++k) {
      const bool recheck = x_changed[k] || x_changed[k + 1] || tightened[k];
      tightened[k] = 0;
      if (!recheck) continue;
      Vec3 acceleration;
      double sdot_squared = 0.0, peak = 0.5;
      solver.interval_ratios(k, x[k], u[k], acceleration, sdot_squared, peak);
      bool over = false;
      for (int i = 0; i < 3; ++i) {
        worst_squared = std::max(worst_squared, acceleration[i]);
        if (acceleration[i] > 1.0 + check_tolerance) {
          tightening.acceleration[k][i] *= (1.0 - refinement_margin) / acceleration[i];
          over = true;
        }
      }
      worst_squared = std::max(worst_squared, sdot_squared);
      if (sdot_squared > 1.0 + check_tolerance) {
        // The first excess gets a point of its own at its peak; a second scales the bounds.
        IntervalModel& model = intervals[k].model;
        if (!(model.interior[interior_points] < infinity) && peak > 0.0 && peak < 1.0) {
          model.place(interior_points, peak, solver.bound_at(k, peak) * (1.0 - refinement_margin),
                      path.s[k + 1] - path.s[k]);
        } else {
          tightening.sdot_squared[k] *= (1.0 - refinement_margin) / sdot_squared;
        }
        over = true;
      }
      if (over) {
        prepare(k);
        exceeded = true;
        tightened[k] = 1;
      }
    }
    law.refinements_ = refinement;
    if (!exceeded) break;
    if (refinement == max_refinements) {
      // Not settled (never seen in the tests): a uniform slow-down keeps the guarantee.
      const double c = std::sqrt(worst_squared) / (1.0 - refinement_margin);
      const double inverse_c2 = 1.0 / (c * c);
      for (double& value : x) value *= inverse_c2;
      for (double& value : u) value *= inverse_c2;
      law.dilation_ = c;
      break;
    }
  }

  law.times_[0] = 0.0;
  for (std::size_t k = 0; k < last; ++k) {
    const double delta = path.s[k + 1] - path.s[k];
    law.times_[k + 1] =
        law.times_[k] + (delta > 0.0 ? 2.0 * delta / (std::sqrt(x[k]) + std::sqrt(x[k + 1])) : 0.0);
  }
  return law;
}

}  // namespace exmo
