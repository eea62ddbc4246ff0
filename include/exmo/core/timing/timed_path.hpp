// The timing pipeline every method shares (docs/planning.md "One timing pipeline"): a path in the
// drives' space, the method's speed program as caps along it, and the shortest time law under
// the cylinder limits and those caps, from the time-optimal solver of timing/time_optimal.hpp.
//
// A method says how fast it would like to go (PTP1's conventional speeds, CPC's set speed, a
// trapezoid's speed and acceleration, a recording's own pace); the solver then goes as fast as
// that program and the limits allow, point by point. A corner, an attitude kink or a stretch of a
// recording too fast for the cylinders slows only the stretch around it: the law rejoins the
// program as soon as the limits let it. The law holds every limit between its grid points too,
// so a plan's duration does not depend on the sample time it is sampled at.
#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "exmo/core/timing.hpp"
#include "exmo/core/timing/time_optimal.hpp"

namespace exmo {

//! A method's speed program along a path: caps on ṡ and |s̈| that one common factor c scales
//! (ṡ by c, s̈ by c²), so that a total time can be met by the shape the method gives.
struct SpeedProgram {
  //! s at each knot, from 0 to the path's length, non-decreasing: a repeated knot is a step.
  std::vector<double> knots;
  //! 1/s, the cap on ṡ at each knot, ≥ 0 (infinity: none); ṡ² is linear in s between knots, as
  //! under constant s̈ (the paper's conventional law, in which speed changes linearly in time).
  std::vector<double> sdot;
  //! 1/s², the cap on |s̈| on each stretch between knots (one fewer), > 0; empty: none.
  std::vector<double> sddot;

  //! No cap at all: the time-optimal law.
  static SpeedProgram none(double length);
  //! One speed (and acceleration) cap over the whole path.
  static SpeedProgram constant(double length, double sdot, double sddot);
  //! The paper's conventional law as a program: ṡ at each node, with a value for either side
  //! (they differ where the path's rate |dq/ds| jumps), changing linearly in time between nodes
  //! (ṡ² linear in s); from rest over `ramp_in` at the start to node 0's speed, and from the last
  //! node's speed back to rest over `ramp_out`. A node speed of 0 is a stop there; at an end it
  //! needs no ramp. `node_knots` are the nodes' s, from 0 to the path's length.
  static SpeedProgram conventional(const std::vector<double>& node_knots,
                                   const std::vector<double>& sdot_before,
                                   const std::vector<double>& sdot_after, double ramp_in,
                                   double ramp_out);
  //! The cap on ṡ² at s (`side` chooses at a step), unscaled.
  double sdot_squared_at(double s, Side side) const;
  //! The cap on |s̈| on the stretch containing s, unscaled.
  double sddot_at(double s) const;
};

//! A stretch the limits slowed below the method's speed program: where it is, which limit binds
//! there, and how much longer it takes than the program asked.
struct SlowedStretch {
  double from_s{0.0}, to_s{0.0};        //!< path parameter
  double from_time{0.0}, to_time{0.0};  //!< s, in the law
  double worst_s{0.0};                  //!< where the law falls furthest below the program
  std::string limit;                    //!< "arm acceleration", "boom speed", "pump flow"
  double added_time{0.0};               //!< s, the law's time over the stretch minus the program's
};

//! A path timed under the limits and a speed program. The path is evaluated once, on a grid with
//! points at its stops (ṡ = 0), at its breaks and at the program's knots (both one-sided
//! derivatives), so that each law() is one solve of the time-optimal solver.
class TimedPath {
 public:
  //! Throws exmo::Error (Unreachable) naming s where the path leaves the workspace, and
  //! (Value) for a program that does not fit the path.
  TimedPath(const DrivePath& path, const CylinderLimits& limits, SpeedProgram program,
            int grid_points = 1000);

  //! The shortest law within the limits and `factor` × the program (infinity: the program's
  //! shape is dropped but for its zeros, which stay stops), from ṡ = start_sdot to ṡ = end_sdot
  //! (a path that is itself at rest at an end may start or end it at speed: teach-in's recording).
  TimeLaw law(double factor = 1.0, double start_sdot = 0.0, double end_sdot = 0.0) const;
  //! The fastest the limits allow along the path (factor infinity): the shortest total time.
  TimeLaw fastest() const { return law(infinity_factor); }

  //! A law and the factor it was solved at.
  struct Fitted {
    TimeLaw law;
    double factor{1.0};
  };
  //! The law that takes `total_time` (to a relative 1e-7, never longer but within that of the
  //! fastest): the program scaled as a whole by c, slowed locally where the limits bind, c found
  //! by bisection. None when total_time is below fastest()'s duration. Where no limit binds it
  //! is the program itself, scaled: the paper's division of the time. A program with no cap on
  //! some stretch has no shape to scale there: its fit is the fastest law, which may be shorter.
  std::optional<Fitted> fit(double total_time) const;

  //! The stretches where `law` (solved at `factor`) falls below factor × the program by more
  //! than 1% (the path's stops count as rests of the program), each with the limit that binds
  //! most where it falls furthest: a cylinder's speed or acceleration, or the pump. Those only
  //! the program's own acceleration binds (its ramps to and from rest) are not slowed.
  std::vector<SlowedStretch> slowed(const TimeLaw& law, double factor) const;

  const PathGrid& grid() const { return grid_; }

  static constexpr double infinity_factor = std::numeric_limits<double>::infinity();

 private:
  //! The limit that binds most at grid point k under `law` at `factor` (x there, u on either
  //! side): "arm acceleration", "pump flow", or the program's own "programmed acceleration".
  std::string binding_limit(const TimeLaw& law, std::size_t k, double factor) const;

  CylinderLimits limits_;
  PathGrid grid_;                  //!< the path; its caps are set per law()
  std::vector<double> program_x_;  //!< the program's ṡ² cap per grid point, unscaled
  std::vector<double> program_u_;  //!< the program's |s̈| cap per interval, unscaled
  std::vector<bool> stop_;         //!< grid points where the path stops (ṡ = 0)
};

}  // namespace exmo
