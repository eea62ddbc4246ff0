// What every method's planner shares (not installed): the program's limits, the feasibility of a
// total time, and the summary of a sampled table.
#pragma once

#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>
#include <vector>

#include "exmo/core/timing.hpp"
#include "exmo/core/timing/timed_path.hpp"
#include "exmo/methods/plan.hpp"
#include "exmo/methods/program.hpp"

namespace exmo::detail {

//! How far a law goes past the limits, evaluated at 2,000 instants: the largest of |v|/v_max,
//! √(|a|/a_max) and Q/Q_max. Stretched in time by this factor, the law just meets them, which
//! is how a too-short total_time is turned into the minimum feasible one.
double limit_ratio(const TimeLaw& law, const DrivePath& path, const CylinderLimits& limits);

//! Throws PlanError naming `key`, the time and the minimum feasible time when a law timed to
//! `total_time` breaks the limits; `what` says for what ("timing mode proportional").
void require_feasible_total_time(const TimeLaw& law, const DrivePath& path,
                                 const CylinderLimits& limits, double total_time,
                                 std::string_view key, std::string_view what);

//! The rows of a table of `duration` sampled every `sample_time`: t = 0, Ts, … up to the first
//! sample at or past the end.
double table_rows(double duration, double sample_time);

//! Throws PlanError (ErrorKind::Limit) when a table of `rows` rows is more than the program's
//! max_table_rows; called before the table is sampled or put together, so that a too-long
//! motion is refused before it takes the memory. It names `key`, what makes the motion long
//! ("timing.total_time", "speed"), unless the motion would fit at 10 ms, when it names
//! `sample_time`.
void require_table_rows(double rows, const Program& program, std::string_view key);

//! A plan begun for `program` by method `method`: its summary's method, machine, timing, sample
//! time and limits filled in (the machine's, and `planning_limits`, which the method times to).
Plan begin_plan(const Program& program, const CylinderLimits& planning_limits, std::string timing);

//! How a method reports a table that breaks a limit: the validator's message in the method's
//! words, with where it happened and a hint, as the PlanError to throw (usually
//! PlanError(message, error), which keeps the validator's kind, value and limit).
using BreakDescription = std::function<PlanError(const ValidationError&)>;

//! The tail every method's planner ends with: the table checked against the machine's limits,
//! `limits_of(program)` (a break is
//! thrown as the method describes it), then its statistics summarized; `node_tips` are the
//! nodes' tip positions for the deviations, and the report's nodes (`plan.marks`).
void finish_plan(Plan& plan, const CylinderLimits& limits, const BreakDescription& describe,
                 const std::vector<Vec2>& node_tips = {});

//! The law of `timed` that takes `total_time` (TimedPath::fit). A time below the fastest the
//! limits allow is refused: PlanError naming `key`, the time and the minimum, rounded up to the
//! millisecond so that it plans itself: "{key} 3.000 s is shorter than the limits allow {what}:
//! the minimum feasible time is 4.120 s{hint}".
TimedPath::Fitted fit_total_time(const TimedPath& timed, double total_time, std::string_view key,
                                 std::string_view what, std::string_view hint = "");

//! The index of the knot nearest to s (a node's s, for naming where a stretch is).
std::size_t nearest_knot(const std::vector<double>& knots, double s);

//! The length along a polyline at each of its points, from 0.
std::vector<double> polyline_knots(const std::vector<Vec2>& points);

//! Notes the stretches a TimedPath's law was slowed on: in the summary (`slowed`, with `where`
//! naming each by its s: "node 2"), as one warning each, and as the report's stretches.
void note_slowed(const std::vector<SlowedStretch>& stretches, Plan& plan,
                 const std::function<std::string(double)>& where);
//! The same, each stretch named by the node nearest to it ("node 2"); `node_knots` are the
//! nodes' s.
void note_slowed(const std::vector<SlowedStretch>& stretches, Plan& plan,
                 const std::vector<double>& node_knots);

//! The table of `law` on `path` at the program's sample time, the tail of every timed method;
//! refused before it is sampled when it would be too long (require_table_rows, naming `key`).
SetPointTable sample_law(const Kinematics& kinematics, const DrivePath& path, const TimeLaw& law,
                         const Program& program, std::string_view key);

//! Says where a planning step's refusal happened in the method's words (PTP1: the node nearest
//! to where its path leaves the workspace), or nothing, when it is reported as it is.
using Locate = std::function<std::optional<PlanError>(const std::invalid_argument&)>;

//! Throws `error`, a planning step's refusal, as a PlanError: the one `locate` gives, else its
//! message after `prefix`, with its kind and context.
[[noreturn]] void throw_plan_error(const std::invalid_argument& error, std::string_view prefix,
                                   const Locate& locate);

//! What `step` (a path, a law, a table) returns; a std::invalid_argument it throws (a path off
//! the workspace, a law the limits cannot make) is thrown as a PlanError (throw_plan_error).
template <typename Step>
std::invoke_result_t<Step> as_plan_error(Step&& step, std::string_view prefix = {},
                                         const Locate& locate = {}) {
  try {
    return std::forward<Step>(step)();
  } catch (const std::invalid_argument& error) {
    throw_plan_error(error, prefix, locate);
  }
}

//! Fills the table's statistics into the summary (peaks, duration, tool-path deviation).
void summarize_table(const SetPointTable& table, const std::vector<Vec2>& node_tips,
                     PlanSummary& summary);

}  // namespace exmo::detail
