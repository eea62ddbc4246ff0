// Planning a program end to end: machine + program → path → time law → validated set-point
// table, and the files that carry it out of exmo (DESIGN.md "Outputs").
#pragma once

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "exmo/program.hpp"
#include "exmo/setpoints.hpp"

namespace exmo {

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
  CylinderLimits limits{};                //!< the limits the table was timed and checked against
  double tool_deviation_from_chord{
      0.0};  //!< m, largest distance of the tip from the start–end line
  double tool_deviation_from_nodes{0.0};  //!< m, from the polyline through the nodes' tip positions
  double dilation{1.0};                   //!< time_optimal's safety slow-down factor (1 = none)
  std::vector<std::string> warnings;
};

struct Plan {
  SetPointTable table;
  PlanSummary summary;
  Machine machine;  //!< the machine it was planned on (for drawing it)
};

//! A program that cannot be planned: which input, and which limit it broke.
class PlanError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

//! The cylinder limits of a program: its machine's areas with its (tightened) hydraulics.
CylinderLimits limits_of(const Program& program);

//! How far a law goes past the limits, evaluated at 2,000 instants: the largest of |v|/v_max,
//! √(|a|/a_max) and Q/Q_max. Stretched in time by this factor, the law just meets them, which
//! is how a too-short total_time is turned into the minimum feasible one.
double limit_ratio(const TimeLaw& law, const DrivePath& path, const CylinderLimits& limits);

//! Throws PlanError naming `key`, the time and the minimum feasible time when a law timed to
//! `total_time` breaks the limits; `what` says for what ("timing mode proportional").
void require_feasible_total_time(const TimeLaw& law, const DrivePath& path,
                                 const CylinderLimits& limits, double total_time,
                                 std::string_view key, std::string_view what);

//! Plans any program by its method. Throws PlanError.
Plan plan(const Program& program, const std::optional<Vec3>& current = std::nullopt);

//! Fills the table's statistics into the summary (peaks, duration, tool-path deviation).
void summarize_table(const SetPointTable& table, const std::vector<Vec2>& node_tips,
                     PlanSummary& summary);

//! `summary.json` text.
std::string summary_json(const PlanSummary& summary);

//! Writes DIR/setpoints.csv, DIR/summary.json and DIR/report.html, creating DIR.
void write_plan(const Plan& plan, const std::filesystem::path& directory);

}  // namespace exmo
