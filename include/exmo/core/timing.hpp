// Time parametrization of a path (the paper's section 3): laws s(t) for every timing mode
// (docs/formats.md "Timing modes", docs/planning.md). PTP2's online stepper is in
// timing/online_stepper.hpp.
#pragma once

#include <optional>
#include <vector>

#include "exmo/core/path.hpp"

namespace exmo {

struct PathGrid;

//! Cylinder limits the time law must respect (SI). Speeds and accelerations must be > 0.
struct CylinderLimits {
  Vec3 max_speed{Vec3::Zero()};         //!< m/s per cylinder
  Vec3 max_acceleration{Vec3::Zero()};  //!< m/s² per cylinder
  double pump_flow_m3s{0.0};            //!< m³/s, the pump's output; 0 = no pump limit
  Vec3 extend_area{Vec3::Zero()};       //!< m², oil-fed area when extending (piston side)
  Vec3 retract_area{Vec3::Zero()};      //!< m², oil-fed area when retracting (annulus side)

  //! The machine's `hydraulics` and cylinder areas. Throws std::invalid_argument without them.
  static CylinderLimits from(const Machine& machine);
  //! Only the machine's cylinder areas (every limit zero), for measuring the pump flow.
  static CylinderLimits areas_of(const Machine& machine);
  //! m³/s, the pump flow that cylinder rates draw: Σ area·|v|, the piston area extending and
  //! the annulus retracting.
  double flow(const Vec3& rates) const;
};

//! The caps of a straight segment in cylinder lengths, L(s) = L0 + s·chord: the speed and
//! pump limits cap ṡ, the acceleration limits s̈ (both infinite when the chord is zero).
struct StraightCaps {
  double max_sdot{0.0};   //!< 1/s, min(v_i / |d_i|, Q / Σ A_i |d_i|)
  double max_sddot{0.0};  //!< 1/s², min(a_i / |d_i|)
};
StraightCaps straight_caps(const Vec3& chord, const CylinderLimits& limits);

//! A time law s(t) on a grid: ṡ² at every grid point, constant s̈ within every interval.
class TimeLaw {
 public:
  //! The state of the path parameter at one time.
  struct Sample {
    double s{0.0};      //!< path parameter
    double sdot{0.0};   //!< ds/dt, 1/s
    double sddot{0.0};  //!< d²s/dt², 1/s², that of the interval containing t
  };

  //! s, ṡ, s̈ at time t, clamped to [0, duration()]. O(log n), no allocation.
  Sample evaluate(double t) const;
  //! s, total time from the first to the last grid point.
  double duration() const { return times_.empty() ? 0.0 : times_.back(); }
  //! The grid s_k.
  const std::vector<double>& grid() const { return grid_; }
  //! ṡ² at each grid point, 1/s².
  const std::vector<double>& sdot_squared() const { return sdot_squared_; }
  //! s̈ within each interval [s_k, s_k+1], 1/s²; one fewer than grid points.
  const std::vector<double>& sddot() const { return sddot_; }
  //! s, the time at which each grid point is reached.
  const std::vector<double>& times() const { return times_; }

  //! A law with ṡ² given at grid points and constant s̈ between them (an interval of zero length
  //! lets ṡ jump). Throws std::invalid_argument for a malformed grid, a negative ṡ², or an
  //! interval of positive length with ṡ = 0 at both ends.
  static TimeLaw from_grid(std::vector<double> grid, std::vector<double> sdot_squared);

 private:
  friend TimeLaw time_optimal(const PathGrid&, const CylinderLimits&, double, double);
  std::vector<double> grid_, sdot_squared_, sddot_, times_;
};

// The offline laws below. `proportional` moves at one pace from start to end; every other mode
// is the shared pipeline of timing/timed_path.hpp, the method's speed program timed under the
// limits, of which `time_optimal` is the program with no cap.

//! `proportional`: s = S·t/T, the paper's "proportional dependence between parameter l and t".
TimeLaw proportional_law(const DrivePath& path, double total_time);

//! `time_optimal` on a DrivePath. A path straight in cylinder lengths (straight_in_cylinders())
//! gets each section's optimum in closed form: rest-to-rest bang–coast–bang at the
//! straight_caps() of its chord. Any other gets a grid of about `grid_points` along s with two
//! points at each stop (ṡ = 0) and at each break (the incoming and the outgoing derivatives),
//! then the reachability solver of timing/time_optimal.hpp.
TimeLaw time_optimal_law(const DrivePath& path, const CylinderLimits& limits, int grid_points);

}  // namespace exmo
