// A plan: what every method makes of a program, a validated set-point table and what
// summary.json says of it. methods/planner.hpp plans any program by its method; io/plan_files.hpp
// writes a plan's files.
#pragma once

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "exmo/core/error.hpp"
#include "exmo/core/setpoints.hpp"
#include "exmo/methods/program.hpp"

namespace exmo {

//! m; a path whose last node's tip is this close to its first's is closed, and has no chord.
inline constexpr double closed_path_tolerance{1e-3};

//! A stretch of the motion a local obstacle slowed below the method's speed program: a corner,
//! an attitude kink, a tight blend, a stretch of a recording too fast for the cylinders.
struct SlowedSummary {
  double from{0.0}, to{0.0};  //!< s, the stretch's times in the table
  std::string at;             //!< where: "node 2", "recorded row 153", "0.412 m along the path"
  std::string limit;          //!< what binds there: "arm acceleration", "boom speed", "pump flow"
  double added{0.0};          //!< s, the time it takes beyond what the program asked
};

//! How a grade's passes met the design (summary.json's `grade`).
struct GradeSummary {
  double tolerance{0.0};           //!< m, the program's grade_tolerance
  double max_deviation{0.0};       //!< m, the last pass's largest |tip y − design y|
  double rms_deviation{0.0};       //!< m, over the last pass's samples
  double max_overdig{0.0};         //!< m, the deepest any sample goes below the design; 0: none
  std::vector<double> pass_areas;  //!< m², the area of the arm plane each pass cuts
};

//! What `summary.json` says of a plan.
struct PlanSummary {
  std::string method;
  std::string machine;
  std::string timing;  //!< the timing mode's name
  std::string path;    //!< what was planned, in words ("work-space polyline through 8 nodes")
  Space space{Space::Cylinders};
  Interpolation interpolation{Interpolation::Linear};
  int nodal_points{0};
  double sample_time{0.01};  //!< s
  double duration{0.0};      //!< s
  int samples{0};
  Vec3 peak_speeds{Vec3::Zero()};         //!< m/s per cylinder
  Vec3 peak_accelerations{Vec3::Zero()};  //!< m/s² per cylinder, from the sampled velocities
  double peak_pump_flow{0.0};             //!< m³/s
  CylinderLimits limits{};           //!< the machine's limits, which the table was checked against
  CylinderLimits planning_limits{};  //!< the limits it was timed to: `limits` × utilization
  //! m, the tip's largest distance from the line from the first node's tip to the last's; none
  //! on a closed path (the last node within closed_path_tolerance of the first) or without nodes.
  std::optional<double> tool_deviation_from_chord;
  //! m, from the polyline through the nodes' tip positions; none without nodes (cycles).
  std::optional<double> tool_deviation_from_nodes;
  std::vector<SlowedSummary> slowed;  //!< the stretches the limits slowed, in time order
  //! Each of the program's fences' closest approach by the motion, in the fences' order.
  std::vector<FenceApproach> fences;
  //! What the user should act on: a stretch slowed below the program, a heading or a reading
  //! that was not taken as given, a cut that departs from its programmed angle.
  std::vector<std::string> warnings;
  //! What the planner did that needs no action: the minimum time found, the samples a
  //! reproduction kept and how close it came, a cycle closed or a supplement added.
  std::vector<std::string> notes;
  std::optional<GradeSummary> grade;  //!< a grade's
};

//! A stretch of the table that is not the motion as programmed, marked in the report.
struct PlanStretch {
  double start_time{0.0}, end_time{0.0};  //!< s
  std::string what;  //!< "close_cycle supplement", "eq. (7): δ 0.300 → 0.500 rad"
};

//! What the report draws over the table: the program's nodes and line, and the stretches added
//! or changed by the planner.
struct PlanMarks {
  std::vector<Vec2> node_tips;        //!< m, the nodes' tips in order (PTP1, PTP2, teach-in)
  std::vector<Vec2> node_velocities;  //!< m/s, PTP1's programmed velocity (r, g) at each node
  std::vector<Vec2> planned_path;     //!< m, CPC's programmed path
  //! m, a grade's design profile, its unbroken runs, and the existing ground's (or ground_y)
  std::vector<std::vector<Vec2>> design;
  std::vector<std::vector<Vec2>> existing;
  std::vector<PlanStretch> stretches;
};

struct Plan {
  SetPointTable table;
  PlanSummary summary;
  Machine machine;  //!< the machine it was planned on (for drawing it)
  PlanMarks marks;
  Fences fences;  //!< the program's fences, which the report draws
};

//! A program that cannot be planned: which input, and which limit it broke.
class PlanError : public Error {
 public:
  explicit PlanError(const std::string& message, ErrorKind kind = ErrorKind::Limit,
                     ErrorContext context = {})
      : Error(kind, message, std::move(context)) {}
  //! A plan that failed on `cause` (a validation, a path off the workspace): the message says
  //! what was being planned; the kind and context are the cause's when it is an exmo::Error.
  PlanError(const std::string& message, const std::exception& cause)
      : PlanError(message, dynamic_cast<const Error*>(&cause)) {}

 private:
  PlanError(const std::string& message, const Error* cause)
      : Error(cause ? cause->kind() : ErrorKind::Limit, message,
              cause ? cause->context() : ErrorContext{}) {}
};

}  // namespace exmo
