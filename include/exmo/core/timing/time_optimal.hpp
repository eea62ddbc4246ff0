// Time-optimal parametrization of a path in cylinder-length space (docs/time_optimal.md, mode
// `time_optimal`): the paper's time parametrization "by some functional minimization" under the
// "maximum permissible velocities for the individual fixture cylinders" and "the hydraulic pump
// characteristics" (section 3), plus cylinder acceleration limits.
//
// Method: reachability analysis (TOPP-RA) on a grid along s, with u = s̈ and x = ṡ². A backward
// pass computes the controllable set K_k = [lo, hi] of x at every grid point; a forward pass
// takes the largest u that keeps x in the next set. Each grid point's 2-variable LP is solved
// in closed form: for fixed x the acceleration limits give u in [max_i lo_i(x), min_j hi_j(x)],
// lines in x, so K_k follows from a handful of linear inequalities in x alone, with no
// iteration and no LP library.
//
// Constraints of grid interval [s_k, s_k+1] (u is constant on it, x is linear in s):
//  - speed: |L_i'| √x ≤ v_i;
//  - pump: √x Σ_i A_i |L_i'| ≤ Q, A_i the piston area when L_i' > 0 (extending, since ṡ ≥ 0)
//    and the annulus area when L_i' < 0;
//    both at every grid point and at the interior points s_k + θΔ, θ = 1/4, 1/2, 3/4, where
//    they read x + 2θΔ u ≤ bound (still linear in u and x);
//  - acceleration, at both ends of the interval: |L_i' u + L_i'' x| ≤ a_i;
//  - the optional extra bound x ≤ max_sdot_squared at every grid point.
//
// Safety between grid points. Between grid points the path is taken to be the cubic Hermite
// interpolant of L' (values L', slopes L'' at the grid points; L'' its derivative), which
// matches a smooth path to O(Δs³) in L''. After the passes the law is checked against every
// limit at θ = 1/8, 3/8, 5/8, 7/8 of every interval, where an excess between enforced points
// peaks. If any ratio to its limit exceeds 1 − 1e-5, the whole law is slowed by a uniform time
// dilation c ≥ 1 (ṡ scales by 1/c, s̈ by 1/c², durations by c) that brings the largest ratio
// to 1 − 1e-5; the margin covers what the check points miss. The optimum rides its limits, so
// c ≈ 1 + 1e-5 on most paths; over 200 random paths on 500-point grids c − 1 stayed below
// 6e-4, far below the 0.5% accuracy target. Being uniform, the dilation also divides the
// boundary speeds by c; dilation() reports c. The check is only as good as the grid: sample the
// real path densely enough that it and the Hermite model agree (relative error in L'' well
// under 1e-5).
#pragma once

#include <cstddef>
#include <vector>

#include "exmo/core/timing.hpp"

namespace exmo {

//! A path in cylinder-length space sampled on a grid along its parameter s.
//! A corner of a linear path is two grid points with the same s (incoming then outgoing
//! derivatives), both with max_sdot_squared = 0; a zero-length interval needs that.
struct PathGrid {
  std::vector<double> s;                 //!< grid, non-decreasing, at least 2 points
  std::vector<Vec3> first;               //!< m per unit s, dL/ds at each grid point
  std::vector<Vec3> second;              //!< m per unit s², d²L/ds² at each grid point
  std::vector<double> max_sdot_squared;  //!< extra upper bound on ṡ² per point; empty = none
};

//! The shortest time law along `path` under `limits`, from ṡ = start_sdot to ṡ = end_sdot
//! (1/s). Throws std::invalid_argument on a malformed grid or limits, and when no law exists
//! (a boundary speed above the limits, or one the acceleration limits cannot reach or leave),
//! naming the grid point, its s and the reason. Allocates the result and four work arrays, all up
//! front; the passes themselves do not allocate.
TimeLaw time_optimal(const PathGrid& path, const CylinderLimits& limits, double start_sdot = 0.0,
                     double end_sdot = 0.0);

}  // namespace exmo
