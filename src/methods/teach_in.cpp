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

}  // namespace

TeachInReproduction reproduce_teach_in(const Program& program) {
  const Kinematics kinematics(program.machine);
  return detail::reproduce(program, kinematics).result;
}

Plan plan_teach_in(const Program& program) {
  const TeachInProgram& teach_in = program.teach_in();
  const Kinematics kinematics(program.machine);
  const CylinderLimits limits = planning_limits_of(program);
  const double ts = program.sample_time;
  const detail::Reproduced reproduced = detail::reproduce(program, kinematics);
  const TeachInReproduction& result = reproduced.result;
  const std::vector<Vec3>& samples = reproduced.samples;
  const int n = static_cast<int>(samples.size());

  Plan plan = detail::begin_plan(program, limits, "recorded");
  PlanSummary& summary = plan.summary;
  summary.path =
      reproduced.resampled
          ? fmt::format(
                "recording of {} rows resampled to {} samples at {} s, {} kept as nodal "
                "points",
                teach_in.times.size(), n, ts, result.kept.size())
          : fmt::format("recording of {} samples, {} kept as nodal points", n, result.kept.size());
  summary.space = teach_in.space;
  const bool linear = teach_in.reproduce == TeachInReproduce::Linear;
  summary.interpolation = linear ? Interpolation::Linear : Interpolation::Cubic;
  summary.nodal_points = static_cast<int>(result.kept.size());

  if (reproduced.clamped > 0) {
    summary.warnings.push_back(fmt::format(
        "teach-in: {} samples with a reading up to {:g} mm past a stroke end (the sensors' noise "
        "at an end stop) clamped to it",
        reproduced.clamped, end_stop_noise * 1e3));
  }
  int closing_rows = 0;
  std::size_t recorded_rows = 0;  // the table's rows before the close_cycle supplement
  // The recorded row at path parameter s (the recording's own time, from its first sample).
  const auto recorded_row = [ts, n](double s) {
    return std::clamp(static_cast<int>(std::lround(s / ts)), 0, n - 1);
  };
  try {
    // Between kept samples the reproduction with s = the recorded time (the cubics of eq. (3),
    // or straight segments with rounded corners). Its speed program is the recording's own pace,
    // ṡ ≤ 1: the shared pipeline keeps it wherever the limits allow and slows only the stretches
    // the recording took faster than the cylinders may, so the path stays the recorded one.
    const ConfigurationDrivePath path(kinematics, *reproduced.path, teach_in.space);
    detail::require_table_rows(n, program, "recording");
    const double length = reproduced.path->length();
    const TimedPath timed(path, limits, SpeedProgram{{0.0, length}, {1.0, 1.0}, {}}, 1000);
    // A recording at rest at an end (within what one period at the acceleration limit gathers,
    // as the validator holds a table's first and last rows) keeps its own pace there; one at
    // speed is brought from and to rest. Where the limits cannot take the recording's pace at an
    // end, it starts from rest too.
    const auto pace_at = [&](double s) {
      DrivePoint point;
      const bool rests =
          path.evaluate(s, point).ok() &&
          (point.cylinders.dq.cwiseAbs().array() <= (limits.max_acceleration * ts).array()).all();
      return rests ? 1.0 : 0.0;
    };
    const TimeLaw law = [&] {
      const double start = pace_at(0.0), end = pace_at(length);
      if (start > 0.0 || end > 0.0) {
        try {
          return timed.law(1.0, start, end);
        } catch (const Error&) {
          // The recording's pace cannot be held from its first row: from rest instead.
        }
      }
      return timed.law();
    }();
    detail::require_table_rows(detail::table_rows(law.duration(), ts), program, "recording");
    detail::note_slowed(timed.slowed(law, 1.0), plan,
                        [&](double s) { return fmt::format("recorded row {}", recorded_row(s)); });
    plan.table = sample_table(kinematics, path, law, ts);
    recorded_rows = plan.table.rows.size();
    const Vec3& last = samples.back();
    const Vec3& first = samples.front();
    if (teach_in.close_cycle && (last - first).cwiseAbs().maxCoeff() <= closed_cycle_gap) {
      summary.warnings.push_back(
          "close_cycle: the recording already ends at its first position; nothing was added");
    } else if (teach_in.close_cycle) {
      const ConfigurationDrivePath closing(kinematics, ConfigurationPath::linear({last, first}),
                                           teach_in.space);
      const TimeLaw law = time_optimal_law(closing, limits, 1000);
      detail::require_table_rows(
          static_cast<double>(recorded_rows) + detail::table_rows(law.duration(), ts), program,
          "close_cycle");
      const SetPointTable supplement = sample_table(kinematics, closing, law, ts);
      for (SetPoint row : supplement.rows) {
        row.t = static_cast<double>(recorded_rows + closing_rows) * ts;
        row.s += reproduced.path->length();
        plan.table.rows.push_back(row);
        ++closing_rows;
      }
      summary.warnings.push_back(
          fmt::format("close_cycle: {} supplementary set points ({:.3f} s, as fast as the limits "
                      "allow) from the last back "
                      "to the first position, starting at rest one period after the recording",
                      closing_rows, closing_rows * ts));
    }
  } catch (const std::invalid_argument& error) {
    throw PlanError(fmt::format("teach-in: {}", error.what()), error);
  }

  std::vector<Vec2> node_tips;
  for (const int k : result.kept) {
    const ToolPose tip = kinematics.tool_from_joints(reproduced.recorded.joints[k]);
    node_tips.emplace_back(tip.x, tip.y);
  }
  if (closing_rows > 0) node_tips.push_back(node_tips.front());  // the closing segment's chord
  const auto describe = [&](const ValidationError& error) {
    const auto sample = static_cast<std::size_t>(error.sample);
    const bool recorded_part = sample < recorded_rows;
    const int row = recorded_part ? recorded_row(plan.table.rows[sample].s) : 0;
    const std::string where =
        !recorded_part ? closing_rows > 0 ? "in the close_cycle set points"
                                          : "after the recording's last sample"
        : reproduced.resampled
            ? fmt::format("at resampled sample {} (t = {:.3f} s of the recording)", row,
                          teach_in.times.front() + row * ts)
        : program.teach_in().recording.empty()
            ? fmt::format("at recorded sample {}", row)
            : fmt::format("at recorded sample {} (line {} of {})", row, row + 2, csv_name(program));
    const std::string hint =
        !recorded_part ? ""
        : result.kept.size() == static_cast<std::size_t>(n)
            ? " (every sample is kept, so the recording itself breaks it)"
            : fmt::format(
                  " (reproduced from {} kept samples; a smaller decimate or tolerance "
                  "follows the recording more closely{})",
                  result.kept.size(),
                  linear ? ", and a larger node_tolerance rounds its corners more gently" : "");
    return PlanError(
        fmt::format("the teach-in table breaks a limit {}: {}{}", where, error.what(), hint),
        error);
  };
  detail::finish_plan(plan, limits_of(program), describe, node_tips);
  if (closing_rows > 0) {
    plan.marks.stretches.push_back({static_cast<double>(recorded_rows - 1) * ts,
                                    plan.table.duration(),
                                    "close_cycle supplement, back to the first position"});
  }
  const std::string reduction =
      teach_in.tolerance
          ? fmt::format("the nodes a tolerance of {:.3f} mm needs", *teach_in.tolerance * 1e3)
      : teach_in.decimate > 1 ? fmt::format("every {}th and the last", teach_in.decimate)
                              : std::string("all: the recording is the table");
  summary.warnings.push_back(
      fmt::format("teach-in: {} of {} recorded samples kept as nodal points ({}), reproduced {}",
                  result.kept.size(), n, reduction,
                  linear ? fmt::format("by straight segments with their corners rounded within "
                                       "{:g} {} (reproduce: linear)",
                                       teach_in.node_tolerance * 1e3,
                                       teach_in.space == Space::Cylinders ? "mm" : "mrad")
                         : std::string("by the cubics of eq. (1)-(3)")));
  summary.warnings.push_back(fmt::format(
      "teach-in: largest deviation from the recording: boom {:.3f}, arm {:.3f}, bucket {:.3f} mm "
      "of cylinder; tool tip {:.3f} mm",
      result.cylinder_deviation[0] * 1e3, result.cylinder_deviation[1] * 1e3,
      result.cylinder_deviation[2] * 1e3, result.tool_deviation * 1e3));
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
