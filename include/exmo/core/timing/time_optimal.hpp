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
// Constraints of grid interval [s_k, s_k+1] (u is constant on it, x is linear in s), on the
// interval's model of L': the cubic Hermite interpolant of (L', L'') at its ends, exact for a
// path whose L' is a polynomial of degree ≤ 3 there (linear, blend and cubic paths in cylinder
// space, with grid points at their breaks). Each is written so that it holds at every s of the
// interval, not only at the grid points:
//  - acceleration: |L_i'(θ) u + L_i''(θ) x(θ)| ≤ a_i is a cubic in θ whose four Bernstein
//    coefficients are linear in (u, x_k); all of them within ±a_i bounds it everywhere;
//  - speed |L_i'| √x ≤ v_i, and pump √x Σ_i A_i |L_i'| ≤ Q (A_i the piston area when L_i' > 0,
//    extending since ṡ ≥ 0, the annulus area when L_i' < 0): p(θ)² x(θ) ≤ limit² at both ends,
//    with the limit narrowed by how far p² x can rise over its chord between them;
//  - the optional extra bounds: x ≤ max_sdot_squared at every grid point, and |u| ≤ max_sddot
//    on every interval (a method's speed program: a trapezoid's acceleration).
// The law is the optimum of its grid under these constraints: no check and no re-solve follow.
// docs/time_optimal.md has the method and its measured accuracy.
#pragma once

#include <cstddef>
#include <vector>

#include "exmo/core/timing.hpp"

namespace exmo {

//! A path in cylinder-length space sampled on a grid along its parameter s.
//! Where the derivatives jump (a node of a cubic, a blend's end) put two grid points with the
//! same s, the incoming then the outgoing derivatives: ṡ goes on through that zero-length
//! interval and each side's interval holds its own limits. A corner of a linear path is such a
//! pair with max_sdot_squared = 0 at both.
struct PathGrid {
  std::vector<double> s;                 //!< grid, non-decreasing, at least 2 points
  std::vector<Vec3> first;               //!< m per unit s, dL/ds at each grid point
  std::vector<Vec3> second;              //!< m per unit s², d²L/ds² at each grid point
  std::vector<double> max_sdot_squared;  //!< extra upper bound on ṡ² per point; empty = none
  std::vector<double> max_sddot;  //!< extra bound on |s̈| per interval (one fewer); empty = none
};

//! The shortest time law along `path` under `limits`, from ṡ = start_sdot to ṡ = end_sdot
//! (1/s). Throws std::invalid_argument on a malformed grid or limits, and when no law exists
//! (a boundary speed above the limits, or one the acceleration limits cannot reach or leave),
//! naming the grid point, its s and the reason. Allocates the result and its work arrays up
//! front; the passes do not allocate.
TimeLaw time_optimal(const PathGrid& path, const CylinderLimits& limits, double start_sdot = 0.0,
                     double end_sdot = 0.0);

}  // namespace exmo
