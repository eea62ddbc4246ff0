#include "exmo/methods/teach_in.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "exmo/core/timing/timed_path.hpp"
#include "methods/planning.hpp"
#include "methods/teach_in_reduction.hpp"

namespace exmo {
namespace {

//! m or rad; a last position this close to the first needs no closing segment.
constexpr double closed_cycle_gap{1e-9};

std::string csv_name(const Program& program) {
  return program.teach_in().recording.empty() ? std::string("the recording")
                                              : program.teach_in().recording.string();
}

//! The recorded row at path parameter s (the recording's own time, from its first sample).
int recorded_row(double s, double sample_time, int samples) {
  return std::clamp(static_cast<int>(std::lround(s / sample_time)), 0, samples - 1);
}

//! The table's rows: the recording's, then close_cycle's supplement.
struct TableRows {
  std::size_t recorded{0};
  int closing{0};
};

void describe_recording(const Program& program, const detail::Reproduced& reproduced,
                        PlanSummary& summary) {
  const TeachInProgram& teach_in = program.teach_in();
  const std::size_t n = reproduced.samples.size(), kept = reproduced.result.kept.size();
  summary.path = reproduced.resampled
                     ? fmt::format(
                           "recording of {} rows resampled to {} samples at {} s, {} kept as nodal "
                           "points",
                           teach_in.times.size(), n, program.sample_time, kept)
                     : fmt::format("recording of {} samples, {} kept as nodal points", n, kept);
  summary.space = teach_in.space;
  summary.interpolation =
      teach_in.reproduce == TeachInReproduce::Linear ? Interpolation::Linear : Interpolation::Cubic;
  summary.nodal_points = static_cast<int>(kept);
  if (reproduced.clamped > 0) {
    summary.warnings.push_back(fmt::format(
        "teach-in: {} samples with a reading up to {:g} mm past a stroke end (the sensors' noise "
        "at an end stop) clamped to it",
        reproduced.clamped, end_stop_noise * 1e3));
  }
}

//! Whether the path is at rest at s: within what one period at the acceleration limit gathers,
//! as the validator holds a table's first and last rows.
bool rests_at(const DrivePath& path, double s, const CylinderLimits& limits, double sample_time) {
  DrivePoint point;
  return path.evaluate(s, point).ok() &&
         (point.cylinders.dq.cwiseAbs().array() <= (limits.max_acceleration * sample_time).array())
             .all();
}

//! A recording at rest at an end keeps its own pace there; one at speed is brought from and to
//! rest. Where the limits cannot take the recording's pace at an end, it starts from rest too.
TimeLaw recorded_pace_law(const TimedPath& timed, const DrivePath& path,
                          const CylinderLimits& limits, double sample_time) {
  const double start = rests_at(path, 0.0, limits, sample_time) ? 1.0 : 0.0;
  const double end = rests_at(path, path.length(), limits, sample_time) ? 1.0 : 0.0;
  if (start > 0.0 || end > 0.0) {
    try {
      return timed.law(1.0, start, end);
    } catch (const Error&) {
      // The recording's pace cannot be held from its first row: from rest instead.
    }
  }
  return timed.law();
}

//! Between kept samples the reproduction with s = the recorded time (the cubics of eq. (3), or
//! straight segments with rounded corners). Its speed program is the recording's own pace,
//! ṡ ≤ 1: the shared pipeline keeps it wherever the limits allow and slows only the stretches the
//! recording took faster than the cylinders may, so the path stays the recorded one.
SetPointTable recording_table(const Program& program, const Kinematics& kinematics,
                              const CylinderLimits& limits, const detail::Reproduced& reproduced,
                              Plan& plan) {
  const double ts = program.sample_time;
  const int n = static_cast<int>(reproduced.samples.size());
  const ConfigurationDrivePath path(kinematics, *reproduced.path, program.teach_in().space);
  detail::require_table_rows(n, program, "recording");
  const double length = reproduced.path->length();
  const TimedPath timed(path, limits, SpeedProgram{{0.0, length}, {1.0, 1.0}, {}}, 1000);
  const TimeLaw law = recorded_pace_law(timed, path, limits, ts);
  detail::note_slowed(timed.slowed(law, 1.0), plan, [ts, n](double s) {
    return fmt::format("recorded row {}", recorded_row(s, ts, n));
  });
  return detail::sample_law(kinematics, path, law, program, "recording");
}

//! close_cycle: the supplementary set points from the last position back to the first, as fast
//! as the limits allow, after the recording's; how many.
int append_closing(const Program& program, const Kinematics& kinematics,
                   const CylinderLimits& limits, const detail::Reproduced& reproduced, Plan& plan) {
  const double ts = program.sample_time;
  const Vec3& last = reproduced.samples.back();
  const Vec3& first = reproduced.samples.front();
  if ((last - first).cwiseAbs().maxCoeff() <= closed_cycle_gap) {
    plan.summary.notes.push_back(
        "close_cycle: the recording already ends at its first position; nothing was added");
    return 0;
  }
  const std::size_t recorded_rows = plan.table.rows.size();
  const ConfigurationDrivePath closing(kinematics, ConfigurationPath::linear({last, first}),
                                       program.teach_in().space);
  const TimeLaw law = time_optimal_law(closing, limits, 1000);
  detail::require_table_rows(
      static_cast<double>(recorded_rows) + detail::table_rows(law.duration(), ts), program,
      "close_cycle");
  const SetPointTable supplement = sample_table(kinematics, closing, law, ts);
  int closing_rows = 0;
  for (SetPoint row : supplement.rows) {
    row.t = static_cast<double>(recorded_rows + closing_rows) * ts;
    row.s += reproduced.path->length();
    plan.table.rows.push_back(row);
    ++closing_rows;
  }
  plan.summary.notes.push_back(
      fmt::format("close_cycle: {} supplementary set points ({:.3f} s, as fast as the limits "
                  "allow) from the last back "
                  "to the first position, starting at rest one period after the recording",
                  closing_rows, closing_rows * ts));
  return closing_rows;
}

//! The table: the recording retimed, then close_cycle's supplement.
TableRows teach_in_table(const Program& program, const Kinematics& kinematics,
                         const CylinderLimits& limits, const detail::Reproduced& reproduced,
                         Plan& plan) {
  plan.table = recording_table(program, kinematics, limits, reproduced, plan);
  TableRows rows{plan.table.rows.size(), 0};
  if (program.teach_in().close_cycle) {
    rows.closing = append_closing(program, kinematics, limits, reproduced, plan);
  }
  return rows;
}

std::vector<Vec2> node_tips(const Kinematics& kinematics, const detail::Reproduced& reproduced,
                            const TableRows& rows) {
  std::vector<Vec2> tips;
  for (const int k : reproduced.result.kept) {
    const ToolPose tip = kinematics.tool_from_joints(reproduced.recorded.joints[k]);
    tips.emplace_back(tip.x, tip.y);
  }
  if (rows.closing > 0) tips.push_back(tips.front());  // the closing segment's chord
  return tips;
}

PlanError limit_break(const ValidationError& error, const Program& program,
                      const detail::Reproduced& reproduced, const SetPointTable& table,
                      const TableRows& rows) {
  const TeachInProgram& teach_in = program.teach_in();
  const double ts = program.sample_time;
  const int n = static_cast<int>(reproduced.samples.size());
  const std::size_t kept = reproduced.result.kept.size();
  const auto sample = static_cast<std::size_t>(error.sample);
  const bool recorded_part = sample < rows.recorded;
  const int row = recorded_part ? recorded_row(table.rows[sample].s, ts, n) : 0;
  const std::string where =
      !recorded_part
          ? rows.closing > 0 ? "in the close_cycle set points" : "after the recording's last sample"
      : reproduced.resampled ? fmt::format("at resampled sample {} (t = {:.3f} s of the recording)",
                                           row, teach_in.times.front() + row * ts)
      : teach_in.recording.empty()
          ? fmt::format("at recorded sample {}", row)
          : fmt::format("at recorded sample {} (line {} of {})", row, row + 2, csv_name(program));
  const std::string hint =
      !recorded_part ? ""
      : kept == static_cast<std::size_t>(n)
          ? " (every sample is kept, so the recording itself breaks it)"
          : fmt::format(
                " (reproduced from {} kept samples; a smaller decimate or tolerance "
                "follows the recording more closely{})",
                kept,
                teach_in.reproduce == TeachInReproduce::Linear
                    ? ", and a larger node_tolerance rounds its corners more gently"
                    : "");
  return PlanError(
      fmt::format("the teach-in table breaks a limit {}: {}{}", where, error.what(), hint), error);
}

//! How the recording was reduced and reproduced, and how far the reproduction is from it.
void describe_reproduction(const TeachInProgram& teach_in, const detail::Reproduced& reproduced,
                           PlanSummary& summary) {
  const TeachInReproduction& result = reproduced.result;
  const std::string reduction =
      teach_in.tolerance
          ? fmt::format("the nodes a tolerance of {:.3f} mm needs", *teach_in.tolerance * 1e3)
      : teach_in.decimate > 1 ? fmt::format("every {}th and the last", teach_in.decimate)
                              : std::string("all: the recording is the table");
  summary.notes.push_back(
      fmt::format("teach-in: {} of {} recorded samples kept as nodal points ({}), reproduced {}",
                  result.kept.size(), reproduced.samples.size(), reduction,
                  teach_in.reproduce == TeachInReproduce::Linear
                      ? fmt::format("by straight segments with their corners rounded within "
                                    "{:g} {} (reproduce: linear)",
                                    teach_in.node_tolerance * 1e3,
                                    teach_in.space == Space::Cylinders ? "mm" : "mrad")
                      : std::string("by the cubics of eq. (1)-(3)")));
  summary.notes.push_back(fmt::format(
      "teach-in: largest deviation from the recording: boom {:.3f}, arm {:.3f}, bucket {:.3f} mm "
      "of cylinder; tool tip {:.3f} mm",
      result.cylinder_deviation[0] * 1e3, result.cylinder_deviation[1] * 1e3,
      result.cylinder_deviation[2] * 1e3, result.tool_deviation * 1e3));
}

}  // namespace

TeachInReproduction reproduce_teach_in(const Program& program) {
  const Kinematics kinematics(program.machine);
  return detail::reproduce(program, kinematics).result;
}

Plan plan_teach_in(const Program& program) {
  const TeachInProgram& teach_in = program.teach_in();
  const Kinematics kinematics(program.machine);
  const CylinderLimits limits = planning_limits_of(program);
  const detail::Reproduced reproduced = detail::reproduce(program, kinematics);
  Plan plan = detail::begin_plan(program, limits, "recorded");
  describe_recording(program, reproduced, plan.summary);
  const TableRows rows = detail::as_plan_error(
      [&] { return teach_in_table(program, kinematics, limits, reproduced, plan); }, "teach-in: ");
  detail::finish_plan(
      plan, limits_of(program),
      [&](const ValidationError& error) {
        return limit_break(error, program, reproduced, plan.table, rows);
      },
      node_tips(kinematics, reproduced, rows));
  if (rows.closing > 0) {
    plan.marks.stretches.push_back({static_cast<double>(rows.recorded - 1) * program.sample_time,
                                    plan.table.duration(),
                                    "close_cycle supplement, back to the first position"});
  }
  describe_reproduction(teach_in, reproduced, plan.summary);
  return plan;
}

std::vector<DecimationResult> decimation_study(const Program& program,
                                               std::span<const int> factors) {
  std::vector<DecimationResult> results;
  for (const int factor : factors) {
    Program decimated = program;
    decimated.teach_in().decimate = factor;
    decimated.teach_in().tolerance.reset();
    decimated.teach_in().close_cycle = false;
    DecimationResult line;
    line.decimate = factor;
    try {
      const TeachInReproduction reproduction = reproduce_teach_in(decimated);
      line.recorded_samples = static_cast<int>(reproduction.positions.size());
      line.kept_samples = static_cast<int>(reproduction.kept.size());
      line.cylinder_deviation = reproduction.cylinder_deviation;
      line.tool_deviation = reproduction.tool_deviation;
      plan_teach_in(decimated);
      line.valid = true;
    } catch (const PlanError& error) {
      line.error = error.what();
    }
    results.push_back(line);
  }
  return results;
}

}  // namespace exmo
