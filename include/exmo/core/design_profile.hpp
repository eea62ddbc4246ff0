// The design profile: a TIN design surface cut by the arm plane, a polyline in the machine's
// x-y frame with gaps where the plane leaves the surface or crosses a face with no design.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

#include "exmo/core/design_surface.hpp"
#include "exmo/core/machine.hpp"
#include "exmo/core/site.hpp"

namespace exmo {

//! One unbroken stretch of the profile: its vertices (x, y), m in the machine frame, x rising.
//! Every vertex is where the plane crosses an edge or a point of the TIN.
struct ProfileRun {
  std::vector<Vec2> points;
};

//! The cut: its runs by rising x, with a gap between each and the next.
struct DesignProfile {
  std::vector<ProfileRun> runs;

  bool empty() const { return runs.empty(); }
  //! x of the first and the last vertex, m; 0 for an empty profile.
  double start_x() const;
  double end_x() const;
  //! The profile's y at `x`, m; none in a gap or outside the runs.
  std::optional<double> height_at(double x) const;
};

//! Pieces closer than this along x are joined into one run, m.
inline constexpr double profile_join_tolerance_m{1e-9};

//! The vertical plane through the boom foot along `pose.heading`, cut through `surface`: a point at
//! machine x lies at easting + x·sin(heading), northing + x·cos(heading), and its machine y is the
//! surface's elevation − pose.elevation. Throws exmo::Error (Value) naming the surface, the two
//! faces (1-based, as the file lists them) and the station when two faces overlap in plan there.
DesignProfile cut_profile(const DesignSurface& surface, const SitePose& pose);

//! One station of a sampled profile, m in the machine frame.
struct ProfileStation {
  double x{0.0};
  std::optional<double> design;    //!< none: no design here
  std::optional<double> existing;  //!< none: no existing surface, or none here
};

//! Most stations sample_profile gives.
inline constexpr std::size_t max_profile_stations{1000000};

//! Stations from `from_x` to `to_x` every `step` (and `to_x` itself), with the design's and, when
//! given, the existing ground's y. Throws exmo::Error (Value) for from_x >= to_x, a step that is
//! not positive, or more than max_profile_stations stations, naming `--from`, `--to` or `--step`.
std::vector<ProfileStation> sample_profile(const DesignProfile& design,
                                           const DesignProfile* existing, double from_x,
                                           double to_x, double step);

}  // namespace exmo
