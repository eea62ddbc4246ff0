// Programs (docs/formats.md "Program file"): what to plan, on which machine, under which limits,
// by which of the methods. The readers of program files are in io/program_file.hpp.
#pragma once

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "exmo/core/fences.hpp"
#include "exmo/core/design_profile.hpp"
#include "exmo/core/machine.hpp"
#include "exmo/core/path.hpp"
#include "exmo/core/site.hpp"
#include "exmo/core/timing.hpp"

namespace exmo {

//! How a path is parametrized in time (docs/formats.md "Timing modes", docs/planning.md).
enum class TimingMode {
  Proportional,   //!< s ∝ t over total_time
  Conventional,   //!< total_time shared by the segments by their conventional speeds at the nodes
  Trapezoid,      //!< rectangular acceleration, trapezoidal velocity in s
  CylinderSpeed,  //!< each segment as fast as its slowest cylinder allows, all arriving together
  Pump,           //!< online: each sampling period the permissible advance under the pump output
  TimeOptimal     //!< the shortest time under speed, acceleration and pump-flow limits
};
std::string_view name(TimingMode mode);

struct TimingSpec {
  TimingMode mode{TimingMode::TimeOptimal};
  std::optional<double> total_time;  //!< s; required by proportional and conventional
  std::vector<double> node_speeds;   //!< conventional speeds at the nodes, coordinate units/s
  double ramp_fraction{0.25};        //!< trapezoid with total_time: share of it spent ramping up
  int grid_points{1000};             //!< time_optimal: grid size along s
};

//! How far from an interior nodal point the motion may pass by default, in the program's own
//! units (m of cylinder, rad of joint, m of tool position), so that it need not stop there
//! (docs/planning.md, "Through nodal points", says how it was chosen).
inline constexpr double default_node_tolerance{0.001};

//! A PTP2 program: nodal points in configuration space (the paper's 4.1, Fig. 3–4).
struct Ptp2Program {
  Space space{Space::Cylinders};
  std::vector<Vec3> points;  //!< m or rad
  Interpolation interpolation{Interpolation::Linear};
  std::vector<Vec3> derivatives;                   //!< cubic: dq/dl at the nodes; empty = chosen
  double blend{ConfigurationPath::default_blend};  //!< blend half-width, share of a segment
  //! m or rad: every interior node is passed within it (0: exactly, stopping on a linear path)
  double node_tolerance{default_node_tolerance};
  bool start_current{false};  //!< the fixture's present position is the first node
  TimingSpec timing;
};

//! A PTP1 nodal point (the paper's 4.1, Fig. 1): the tool's (x, y), the conventional velocity's
//! module r and angle g against the horizontal, and the cutting angle f.
struct Ptp1Node {
  double x{0.0}, y{0.0};      //!< m, machine frame
  double speed{0.0};          //!< m/s, r
  double heading{0.0};        //!< rad, g
  double cutting_angle{0.0};  //!< rad, f
};

//! How PTP1 times the tool along its polyline (`timing: {mode: …}`).
enum class Ptp1Timing {
  Conventional,  //!< the paper's law: the nodes' speeds, scaled together to total_time
  Trapezoid,     //!< the tool at `speed`, changing it at `acceleration` (m/s, m/s² along the path)
  TimeOptimal    //!< as fast as the limits allow
};
//! "conventional", "trapezoid" or "time_optimal".
std::string_view name(Ptp1Timing timing);

//! A PTP1 program: nodal points in the work space and the motion's total time.
struct Ptp1Program {
  std::vector<Ptp1Node> points;
  Ptp1Timing timing{Ptp1Timing::Conventional};
  double speed{0.0};         //!< m/s, trapezoid
  double acceleration{0.0};  //!< m/s², trapezoid
  double total_time{0.0};    //!< s, conventional
  bool minimum_time{false};  //!< `total_time: min`: the shortest time the limits allow
  //! m of tool position: each interior node is passed within it, its corner rounded
  double node_tolerance{default_node_tolerance};
};

//! A teach-in program (the paper's 4.2): a recorded table of positions at the sampling period.
//! How teach-in reproduces a reduced recording between its kept samples.
enum class TeachInReproduce {
  Cubic,  //!< eq. (1)–(3) in time through every kept sample, at the recording's derivatives
  Linear  //!< the paper's PTP2 procedure: straight in time, corners rounded within node_tolerance
};
//! "cubic" or "linear", as in program files.
std::string_view name(TeachInReproduce reproduce);

struct TeachInProgram {
  std::filesystem::path recording;  //!< the CSV it came from
  Space space{Space::Cylinders};    //!< what the recorded columns are
  std::vector<double> times;        //!< s, one per recorded row
  std::vector<Vec3> positions;      //!< m or rad, one per recorded row
  int decimate{1};                  //!< keep every N-th sample
  std::optional<double> tolerance;  //!< m: keep only nodes so that the deviation stays under it
  bool close_cycle{false};          //!< add set points from the last back to the first position
  TeachInReproduce reproduce{TeachInReproduce::Cubic};
  //! m or rad, `reproduce: linear` only: each interior kept sample is passed within it
  double node_tolerance{default_node_tolerance};
};

//! How CPC times the tool along its path: the paper's section 3 laws for a work-space path.
enum class CpcTiming {
  ConstantSpeed,  //!< `speed`, gathered from rest over 5 cm and lost over as much
  Trapezoid,      //!< the trapezoid in l(t): `speed`, its ramps at `acceleration`
  TimeOptimal     //!< as fast as the cylinders' speed, acceleration and pump limits allow
};
//! "constant speed", "trapezoid" or "time_optimal", as the summary's timing names it.
std::string_view name(CpcTiming timing);

//! A CPC program (the paper's 4.3): a work-space path followed at a speed, cutting angle held.
struct CpcProgram {
  std::optional<ToolPath> path;
  CpcTiming timing{CpcTiming::ConstantSpeed};
  double speed{0.0};                //!< m/s along the path; none for time_optimal
  double acceleration{0.0};         //!< m/s² along the path, for the trapezoid
  double cutting_angle{0.0};        //!< rad, δ₀
  double cutting_angle_step{0.05};  //!< rad, Δδ of eq. (7)
  double min_cutting_angle{0.0};    //!< rad, the allowed range of δ
  double max_cutting_angle{0.0};
  bool close_cycle{false};
};

//! What a work cycle digs: a trench (a level bottom) or a slope (a face at a grade).
enum class CycleKind { Trench, Slope };
//! The surface a cycle's depths are measured from: "ground" (trench) or "face" (slope).
std::string_view name(CycleKind kind);

//! A work cycle (the paper's section 2): CPC passes along a design line, deeper by
//! depth_per_pass each, repeated at `stations` places with travel of the machine between them.
struct CycleProgram {
  CycleKind kind{CycleKind::Trench};
  double depth{0.0};            //!< m, the last pass's depth below the ground (slope: the face)
  double depth_per_pass{0.0};   //!< m, how much deeper each pass cuts
  double grade{0.0};            //!< rad, the face's angle from horizontal, + rising away; slope
  double from_x{0.0};           //!< m, machine frame; where each pass starts (the far end)
  double to_x{0.0};             //!< m, where it ends, nearer the machine; the face meets the ground
  double clearance{0.2};        //!< m, the tip's height over the surface between passes
  CpcProgram cut;               //!< speed and cutting angle of every pass (path unset)
  double travel_distance{0.0};  //!< m, how far the machine moves back between stations
  double travel_speed{0.0};     //!< m/s
  int stations{1};              //!< how many places the passes are cut at
  //! m of cylinder: the moves between passes round their corners within it (docs/formats.md)
  double node_tolerance{default_node_tolerance};
};

//! m; the default grade_tolerance: how far below the design a grade's teeth may go.
inline constexpr double default_grade_tolerance{0.005};

//! Grading to a design (docs/site.md): passes from the existing ground down to the design
//! profile between from_x and to_x, each at most depth_per_pass deeper than the last, the last
//! one along the design itself; cut, lifted out and carried as a work cycle's.
struct GradeProgram {
  Site site;                              //!< the design's file and surfaces, the machine on it
  DesignProfile design;                   //!< the design surface in the arm plane
  std::optional<DesignProfile> existing;  //!< the existing ground's; none: the machine's ground_y
  double depth_per_pass{0.0};             //!< m, how much deeper each pass cuts at most
  double from_x{0.0};                     //!< m, machine frame; where each pass starts
  double to_x{0.0};                       //!< m, where it ends, nearer the machine
  double grade_tolerance{default_grade_tolerance};  //!< m, the deepest a sample may go below
  double clearance{0.2};  //!< m, the tip's height over the existing ground between passes
  CpcProgram cut;         //!< speed and cutting angle of every pass (path unset)
  //! m of cylinder: the moves between passes round their corners within it
  double node_tolerance{default_node_tolerance};
};

//! What a program's method plans: one of the paper's four methods, a work cycle or a grade.
using MethodProgram =
    std::variant<Ptp1Program, Ptp2Program, TeachInProgram, CpcProgram, CycleProgram, GradeProgram>;

//! The method's name as a program file gives it: "ptp1", "ptp2", "teach_in", "cpc", "cycle" or
//! "grade".
std::string_view method_name(const MethodProgram& method);

//! How much of the machine's limits a plan may use (a program's `utilization`): plans are timed
//! against the machine's limits times these shares, and the rest is the position controllers'
//! reserve to recover a lag (docs/planning.md says how the defaults were measured). The
//! validator still holds every table to the machine's full limits. Each share is in (0, 1].
struct Utilization {
  double pump{0.9};
  double speed{0.95};
  double acceleration{0.9};
};

//! A program as planned: its machine, its limits and its method's content. What a program file
//! says about simulating it is not part of it (io/program_file.hpp: ProgramFile), so that the
//! methods know nothing of the simulation.
//! The most rows a plan's table may have by default: 2.8 h of motion at 10 ms (a row is 224
//! bytes in memory and about 230 in setpoints.csv).
inline constexpr double default_max_table_rows{1e6};

struct Program {
  std::filesystem::path file;  //!< where it came from; empty for one given as text
  Machine machine;
  double sample_time{0.01};  //!< s
  //! The planners refuse a table of more rows before they sample it (the server lowers it to
  //! what it answers with).
  double max_table_rows{default_max_table_rows};
  Hydraulics limits;        //!< the machine's hydraulics, tightened by the program's `limits`
  Utilization utilization;  //!< the share of `limits` that planning may use
  Fences fences;            //!< what no guarded part may cross (docs/fences.md)
  MethodProgram method{Ptp2Program{}};

  std::string_view method_name() const { return exmo::method_name(method); }
  //! The space its positions are given in (PTP2's and teach-in's own; else the machine's), and
  //! so the space of `start: current`'s present position.
  Space space() const;
  //! The method's content; std::bad_variant_access when the program is of another method.
  const Ptp1Program& ptp1() const { return std::get<Ptp1Program>(method); }
  Ptp1Program& ptp1() { return std::get<Ptp1Program>(method); }
  const Ptp2Program& ptp2() const { return std::get<Ptp2Program>(method); }
  Ptp2Program& ptp2() { return std::get<Ptp2Program>(method); }
  const TeachInProgram& teach_in() const { return std::get<TeachInProgram>(method); }
  TeachInProgram& teach_in() { return std::get<TeachInProgram>(method); }
  const CpcProgram& cpc() const { return std::get<CpcProgram>(method); }
  CpcProgram& cpc() { return std::get<CpcProgram>(method); }
  const CycleProgram& cycle() const { return std::get<CycleProgram>(method); }
  CycleProgram& cycle() { return std::get<CycleProgram>(method); }
  const GradeProgram& grade() const { return std::get<GradeProgram>(method); }
  GradeProgram& grade() { return std::get<GradeProgram>(method); }
};

//! The cylinder limits of a program: its machine's areas with its (tightened) hydraulics. Every
//! table is validated against these.
CylinderLimits limits_of(const Program& program);
//! The limits a program is planned to: limits_of(program) times its utilization.
CylinderLimits planning_limits_of(const Program& program);

}  // namespace exmo
