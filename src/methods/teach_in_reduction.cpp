#include "methods/teach_in_reduction.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <optional>

#include "exmo/core/recording.hpp"
#include "exmo/methods/plan.hpp"

namespace exmo::detail {
namespace {

//! m or rad; rounding allowance when a reproduced sample is compared with the recorded range.
constexpr double range_slack{1e-9};
//! Passes of derivative limiting before the remaining offenders are set to zero.
constexpr int limiting_passes{100};

RecordedDrives drives_of(const Kinematics& kinematics, Space space,
                         const std::vector<Vec3>& positions) {
  RecordedDrives drives;
  drives.cylinders.resize(positions.size());
  drives.joints.resize(positions.size());
  for (std::size_t k = 0; k < positions.size(); ++k) {
    const KinematicsResult result =
        space == Space::Cylinders
            ? kinematics.joints_from_cylinders(positions[k], drives.joints[k])
            : kinematics.cylinders_from_joints(positions[k], drives.cylinders[k]);
    if (!result.ok()) {
      const auto [column, message] = stroke_failure(result, space, positions[k]);
      throw PlanError(fmt::format("recorded sample {}: {}: {}", k, column, message));
    }
    if (space == Space::Cylinders)
      drives.cylinders[k] = positions[k];
    else
      drives.joints[k] = positions[k];
  }
  return drives;
}

//! Samples the rest test fits at each end of a recording.
constexpr int rest_window{8};
//! An end rests when the straight line fitted to its rest_window samples travels no more than
//! this many times the samples' scatter about it: any trend is lost in the noise.
constexpr double rest_scatter_ratio{6.0};

//! Whether coordinate i of samples first, first + step, … (rest_window of them) rests within its
//! noise: the least-squares line through them travels over the window no more than
//! rest_scatter_ratio × their RMS scatter about it (a still, noise-free end travels 0 ≤ 0).
bool rests(const std::vector<Vec3>& q, int first, int step, int i) {
  const int count = std::min<int>(rest_window, static_cast<int>(q.size()));
  if (count < 3) return false;
  double mean_k = 0.0, mean_q = 0.0;
  for (int j = 0; j < count; ++j) {
    mean_k += j;
    mean_q += q[first + j * step][i];
  }
  mean_k /= count;
  mean_q /= count;
  double sxx = 0.0, sxy = 0.0;
  for (int j = 0; j < count; ++j) {
    sxx += (j - mean_k) * (j - mean_k);
    sxy += (j - mean_k) * (q[first + j * step][i] - mean_q);
  }
  const double slope = sxy / sxx;
  double scatter = 0.0;
  for (int j = 0; j < count; ++j) {
    const double residual = q[first + j * step][i] - mean_q - slope * (j - mean_k);
    scatter += residual * residual;
  }
  scatter = std::sqrt(scatter / count);
  return std::abs(slope) * (count - 1) <= rest_scatter_ratio * scatter;
}

//! dq/dt at every sample of a uniformly sampled recording: five-point differences (central
//! inside, one-sided at the ends), exact for polynomials up to degree four; fewer points for a
//! recording of fewer than five samples. An end that rests within its noise (rests()) gets a
//! derivative of zero: a one-sided difference would turn the noise into a start at speed.
std::vector<Vec3> estimate_derivatives(const std::vector<Vec3>& q, double h) {
  const std::size_t n = q.size();
  std::vector<Vec3> d(n, Vec3::Zero());
  if (n < 2) return d;
  if (n == 2) {
    d[0] = d[1] = (q[1] - q[0]) / h;
  } else if (n < 5) {
    d[0] = (-3.0 * q[0] + 4.0 * q[1] - q[2]) / (2.0 * h);
    for (std::size_t k = 1; k + 1 < n; ++k) d[k] = (q[k + 1] - q[k - 1]) / (2.0 * h);
    d[n - 1] = (3.0 * q[n - 1] - 4.0 * q[n - 2] + q[n - 3]) / (2.0 * h);
  } else {
    const double w = 12.0 * h;
    d[0] = (-25.0 * q[0] + 48.0 * q[1] - 36.0 * q[2] + 16.0 * q[3] - 3.0 * q[4]) / w;
    d[1] = (-3.0 * q[0] - 10.0 * q[1] + 18.0 * q[2] - 6.0 * q[3] + q[4]) / w;
    for (std::size_t k = 2; k + 2 < n; ++k) {
      d[k] = (q[k - 2] - 8.0 * q[k - 1] + 8.0 * q[k + 1] - q[k + 2]) / w;
    }
    d[n - 2] = (3.0 * q[n - 1] + 10.0 * q[n - 2] - 18.0 * q[n - 3] + 6.0 * q[n - 4] - q[n - 5]) / w;
    d[n - 1] =
        (25.0 * q[n - 1] - 48.0 * q[n - 2] + 36.0 * q[n - 3] - 16.0 * q[n - 4] + 3.0 * q[n - 5]) /
        w;
  }
  const int last = static_cast<int>(n) - 1;
  for (int i = 0; i < 3; ++i) {
    if (rests(q, 0, 1, i)) d[0][i] = 0.0;
    if (rests(q, last, -1, i)) d[last][i] = 0.0;
  }
  return d;
}

double cubic_value(const CubicCoefficients& c, double l) {
  return c.a0 + l * (c.a1 + l * (c.a2 + l * c.a3));
}

//! Eq. (3) for coordinate i between recorded samples a and b, l running over their duration.
CubicCoefficients segment_cubic(const std::vector<Vec3>& q, int a, int b, double da, double db,
                                int i, double ts) {
  return cubic_coefficients(q[a][i], q[b][i], da, db, (b - a) * ts);
}

//! The strokes (cylinder space) a reproduction must stay in between its samples; unbounded in
//! joint space, whose samples the kinematics checks.
struct Strokes {
  Vec3 low{Vec3::Constant(-std::numeric_limits<double>::infinity())};
  Vec3 high{Vec3::Constant(std::numeric_limits<double>::infinity())};
};
Strokes strokes_of(const Kinematics& kinematics, Space space) {
  if (space != Space::Cylinders) return {};
  return {kinematics.machine().min_lengths(), kinematics.machine().max_lengths()};
}

//! Whether the cubic of coordinate i keeps every sample between a and b inside the range the
//! recording spans there (the "no overshoot" of the node derivatives), and stays within the
//! stroke between the samples too, at its turning points: the timing evaluates the reproduction
//! everywhere, and a recording at an end stop would otherwise bulge past it.
bool stays_in_range(const std::vector<Vec3>& q, int a, int b, double da, double db, int i,
                    double ts, const Strokes& strokes) {
  double low = q[a][i], high = q[a][i];
  for (int k = a + 1; k <= b; ++k) {
    low = std::min(low, q[k][i]);
    high = std::max(high, q[k][i]);
  }
  const CubicCoefficients cubic = segment_cubic(q, a, b, da, db, i, ts);
  for (int k = a + 1; k < b; ++k) {
    const double value = cubic_value(cubic, (k - a) * ts);
    if (value < low - range_slack || value > high + range_slack) return false;
  }
  const auto inside = [&](double l) {
    const double value = cubic_value(cubic, l);
    return value >= strokes.low[i] - range_slack && value <= strokes.high[i] + range_slack;
  };
  // The turning points: a1 + 2 a2 l + 3 a3 l² = 0 inside (0, (b − a)·ts).
  const double span = (b - a) * ts;
  const double qa = 3.0 * cubic.a3, qb = 2.0 * cubic.a2, qc = cubic.a1;
  std::array<double, 2> roots{-1.0, -1.0};
  if (qa != 0.0) {
    const double discriminant = qb * qb - 4.0 * qa * qc;
    if (discriminant >= 0.0) {
      const double root = std::sqrt(discriminant);
      roots = {(-qb - root) / (2.0 * qa), (-qb + root) / (2.0 * qa)};
    }
  } else if (qb != 0.0) {
    roots[0] = -qc / qb;
  }
  for (const double l : roots) {
    if (l > 0.0 && l < span && !inside(l)) return false;
  }
  return true;
}

//! The largest common factor c ∈ [0, 1] of both node derivatives that keeps the segment in its
//! range. c = 0 always does: the cubic then runs monotonically from one node to the other.
double limit_factor(const std::vector<Vec3>& q, int a, int b, double da, double db, int i,
                    double ts, const Strokes& strokes) {
  if (stays_in_range(q, a, b, da, db, i, ts, strokes)) return 1.0;
  double good = 0.0, bad = 1.0;
  for (int iteration = 0; iteration < 30; ++iteration) {
    const double middle = 0.5 * (good + bad);
    (stays_in_range(q, a, b, middle * da, middle * db, i, ts, strokes) ? good : bad) = middle;
  }
  return good;
}

//! The node derivatives for the kept samples: the recording's estimates, shrunk segment by
//! segment until no segment overshoots (a node shared by two segments takes the smaller).
std::vector<Vec3> limited_derivatives(const std::vector<Vec3>& q, const std::vector<int>& kept,
                                      const std::vector<Vec3>& estimates, double ts,
                                      const Strokes& strokes) {
  std::vector<Vec3> d(kept.size());
  for (std::size_t j = 0; j < kept.size(); ++j) d[j] = estimates[kept[j]];
  for (int pass = 0;; ++pass) {
    bool changed = false;
    for (std::size_t j = 0; j + 1 < kept.size(); ++j) {
      for (int i = 0; i < 3; ++i) {
        if (stays_in_range(q, kept[j], kept[j + 1], d[j][i], d[j + 1][i], i, ts, strokes)) {
          continue;
        }
        const double factor =
            pass < limiting_passes
                ? limit_factor(q, kept[j], kept[j + 1], d[j][i], d[j + 1][i], i, ts, strokes)
                : 0.0;
        d[j][i] *= factor;
        d[j + 1][i] *= factor;
        changed = true;
      }
    }
    if (!changed) return d;
  }
}

//! The reproduction in the program's space at every recorded sample, straight from the cubics.
std::vector<Vec3> reproduce_samples(const std::vector<Vec3>& q, const std::vector<int>& kept,
                                    const std::vector<Vec3>& derivatives, double ts) {
  std::vector<Vec3> out(q.size());
  for (std::size_t j = 0; j + 1 < kept.size(); ++j) {
    const int a = kept[j], b = kept[j + 1];
    for (int i = 0; i < 3; ++i) {
      const CubicCoefficients c =
          segment_cubic(q, a, b, derivatives[j][i], derivatives[j + 1][i], i, ts);
      for (int k = a + 1; k < b; ++k) out[k][i] = cubic_value(c, (k - a) * ts);
    }
    out[a] = q[a];
    out[b] = q[b];
  }
  return out;
}

//! Cylinder lengths of a reproduced sample (it is in the program's space). False outside.
bool cylinders_of(const Kinematics& kinematics, Space space, const Vec3& position, Vec3& lengths) {
  if (space == Space::Cylinders) {
    lengths = position;
    return true;
  }
  return kinematics.cylinders_from_joints(position, lengths).ok();
}

//! The largest cylinder deviation from the recording over samples a…b of one segment reproduced
//! on its own (a cubic's derivatives limited for it alone; a linear one's chord, its corners not
//! yet rounded); infinite where it leaves the strokes.
double segment_deviation(const Kinematics& kinematics, TeachInReproduce reproduce, Space space,
                         const std::vector<Vec3>& q, const RecordedDrives& recorded,
                         const std::vector<Vec3>& estimates, int a, int b, double ts) {
  const bool linear = reproduce == TeachInReproduce::Linear;
  std::array<CubicCoefficients, 3> cubics;
  for (int i = 0; i < 3 && !linear; ++i) {
    const double da = estimates[a][i], db = estimates[b][i];
    const double factor = limit_factor(q, a, b, da, db, i, ts, strokes_of(kinematics, space));
    cubics[i] = segment_cubic(q, a, b, factor * da, factor * db, i, ts);
  }
  double deviation = 0.0;
  for (int k = a + 1; k < b; ++k) {
    Vec3 position, lengths;
    if (linear) {
      position = q[a] + (q[b] - q[a]) * (static_cast<double>(k - a) / (b - a));
    } else {
      for (int i = 0; i < 3; ++i) position[i] = cubic_value(cubics[i], (k - a) * ts);
    }
    if (!cylinders_of(kinematics, space, position, lengths)) {
      return std::numeric_limits<double>::infinity();
    }
    deviation = std::max(deviation, (lengths - recorded.cylinders[k]).cwiseAbs().maxCoeff());
  }
  return deviation;
}

//! The paper's PTP2 procedure between the kept samples, with the recording's time as s: straight
//! segments whose interior corners are rounded within `node_tolerance` (corner_half_width(), the
//! blend at most half of each adjacent segment). Each end stays at rest: a virtual node repeats
//! the end position a quarter of the end segment in, where the straight line meets it, and its
//! blend over the segment's first (last) half starts (stops) the motion at the end sample.
ConfigurationPath linear_reproduction(const std::vector<Vec3>& q, const std::vector<int>& kept,
                                      double ts, double node_tolerance) {
  const std::size_t m = kept.size();
  const auto time = [&](std::size_t j) { return kept[j] * ts; };
  const double first = time(1) - time(0), last = time(m - 1) - time(m - 2);
  std::vector<Vec3> nodes{q[kept.front()], q[kept.front()]};
  std::vector<double> knots{time(0), time(0) + 0.25 * first};
  std::vector<double> half_widths{0.0, 0.25 * first};
  for (std::size_t j = 1; j + 1 < m; ++j) {
    nodes.push_back(q[kept[j]]);
    knots.push_back(time(j));
    half_widths.push_back(0.0);
  }
  nodes.insert(nodes.end(), {q[kept.back()], q[kept.back()]});
  knots.insert(knots.end(), {time(m - 1) - 0.25 * last, time(m - 1)});
  half_widths.insert(half_widths.end(), {0.25 * last, 0.0});
  const std::size_t end_node = nodes.size() - 2;  // the virtual one
  const auto slope = [&](std::size_t i) {
    return Vec3((nodes[i + 1] - nodes[i]) / (knots[i + 1] - knots[i]));
  };
  for (std::size_t i = 2; i < end_node; ++i) {
    // Beside a virtual node the corner may take what that node's blend leaves of the segment.
    const double before =
        i == 2 ? knots[i] - knots[i - 1] - half_widths[i - 1] : 0.5 * (knots[i] - knots[i - 1]);
    const double after = i + 1 == end_node ? knots[i + 1] - knots[i] - half_widths[i + 1]
                                           : 0.5 * (knots[i + 1] - knots[i]);
    half_widths[i] =
        corner_half_width(slope(i - 1), slope(i), node_tolerance, std::min(before, after));
  }
  return ConfigurationPath::blend_on_knots(std::move(nodes), std::move(knots),
                                           std::move(half_widths));
}

//! The reproduction in the program's space at every recorded sample, and the path it is
//! sampled from, for the kept samples: the cubics at the limited derivatives, or the linear path.
struct KeptReproduction {
  std::vector<Vec3> derivatives;  //!< dq/dt at the kept samples
  std::vector<Vec3> samples;
  ConfigurationPath path;
};

KeptReproduction reproduce_kept(const TeachInProgram& teach_in, const std::vector<Vec3>& q,
                                const std::vector<int>& kept, const std::vector<Vec3>& estimates,
                                double ts, const Strokes& strokes) {
  if (teach_in.reproduce == TeachInReproduce::Cubic) {
    std::vector<Vec3> derivatives = limited_derivatives(q, kept, estimates, ts, strokes);
    std::vector<Vec3> samples = reproduce_samples(q, kept, derivatives, ts);
    std::vector<Vec3> nodes;
    for (const int k : kept) nodes.push_back(q[k]);
    ConfigurationPath path =
        ConfigurationPath::cubic_on_grid(std::move(nodes), derivatives, kept, ts);
    return {std::move(derivatives), std::move(samples), std::move(path)};
  }
  ConfigurationPath path = linear_reproduction(q, kept, ts, teach_in.node_tolerance);
  std::vector<Vec3> samples(q.size()), derivatives;
  for (std::size_t k = 0; k < q.size(); ++k) samples[k] = path.at(k * ts).q;
  for (const int k : kept) derivatives.push_back(path.at(k * ts).dq);
  samples.front() = q.front();
  samples.back() = q.back();
  return {std::move(derivatives), std::move(samples), std::move(path)};
}

//! Largest cylinder deviation per segment of a whole reproduction.
std::vector<double> segment_deviations(const Kinematics& kinematics, Space space,
                                       const std::vector<int>& kept,
                                       const std::vector<Vec3>& reproduced,
                                       const RecordedDrives& recorded) {
  std::vector<double> deviations(kept.size() - 1, 0.0);
  for (std::size_t j = 0; j + 1 < kept.size(); ++j) {
    for (int k = kept[j] + 1; k < kept[j + 1]; ++k) {
      Vec3 lengths;
      const double deviation = cylinders_of(kinematics, space, reproduced[k], lengths)
                                   ? (lengths - recorded.cylinders[k]).cwiseAbs().maxCoeff()
                                   : std::numeric_limits<double>::infinity();
      deviations[j] = std::max(deviations[j], deviation);
    }
  }
  return deviations;
}

//! Every N-th sample and the last. `merge_short_tail`: a last segment shorter than N/2 samples
//! is merged into the one before, since a short segment leaves a straight reproduction's
//! corner no room to turn in.
std::vector<int> decimated_nodes(int samples, int decimate, bool merge_short_tail) {
  std::vector<int> kept;
  for (int k = 0; k < samples - 1; k += decimate) kept.push_back(k);
  if (merge_short_tail && kept.size() > 1 && 2 * (samples - 1 - kept.back()) < decimate) {
    kept.pop_back();
  }
  kept.push_back(samples - 1);
  return kept;
}

//! The nodal points a tolerance needs: greedily, each segment as long as it stays under the
//! tolerance on its own; then, with the derivatives limited over the whole reproduction, any
//! segment still at or over it is split at its middle sample until none is.
std::vector<int> tolerance_nodes(const Kinematics& kinematics, const TeachInProgram& teach_in,
                                 const std::vector<Vec3>& q, const RecordedDrives& recorded,
                                 const std::vector<Vec3>& estimates, double ts, double tolerance) {
  const int n = static_cast<int>(q.size());
  const Space space = teach_in.space;
  std::vector<int> kept{0};
  for (int a = 0; a < n - 1;) {
    int b = a + 1;
    while (b + 1 < n && segment_deviation(kinematics, teach_in.reproduce, space, q, recorded,
                                          estimates, a, b + 1, ts) < tolerance) {
      ++b;
    }
    kept.push_back(b);
    a = b;
  }
  while (true) {
    const std::vector<double> deviations = segment_deviations(
        kinematics, space, kept,
        reproduce_kept(teach_in, q, kept, estimates, ts, strokes_of(kinematics, space)).samples,
        recorded);
    std::vector<int> refined;
    for (std::size_t j = 0; j + 1 < kept.size(); ++j) {
      refined.push_back(kept[j]);
      // A segment of one period has no sample to split at (a linear one's rounded corners
      // may still deviate, within node_tolerance).
      if (deviations[j] >= tolerance && kept[j + 1] - kept[j] >= 2) {
        refined.push_back((kept[j] + kept[j + 1]) / 2);
      }
    }
    refined.push_back(kept.back());
    if (refined.size() == kept.size()) return kept;
    kept = std::move(refined);
  }
}

void check_recording(const Program& program) {
  const TeachInProgram& teach_in = program.teach_in();
  const std::size_t n = teach_in.positions.size();
  if (teach_in.times.size() != n) {
    throw PlanError(fmt::format("teach-in: {} recorded times for {} recorded positions",
                                teach_in.times.size(), n));
  }
  if (n < 2)
    throw PlanError(fmt::format("teach-in: a recording needs at least 2 samples, got {}", n));
  if (teach_in.decimate < 1) {
    throw PlanError(
        fmt::format("teach-in: decimate must be at least 1, got {}", teach_in.decimate));
  }
  if (teach_in.tolerance && !(*teach_in.tolerance > 0.0)) {
    throw PlanError(
        fmt::format("teach-in: tolerance must be positive, got {} m", *teach_in.tolerance));
  }
  for (std::size_t k = 0; k < n; ++k) {
    if (!std::isfinite(teach_in.times[k]) || !teach_in.positions[k].allFinite()) {
      throw PlanError(fmt::format("teach-in: recorded sample {} is not finite", k));
    }
    if (k > 0 && !(teach_in.times[k] > teach_in.times[k - 1])) {
      throw PlanError(fmt::format(
          "teach-in: recorded sample {} at t = {:.6f} s is not after sample {}'s {:.6f} s", k,
          teach_in.times[k], k - 1, teach_in.times[k - 1]));
    }
  }
  if (const auto gap = recording_gap(teach_in.times)) {
    throw PlanError(fmt::format("teach-in: recorded sample {}: {}", gap->row, gap->message));
  }
}

}  // namespace

Reproduced reproduce(const Program& program, const Kinematics& kinematics) {
  check_recording(program);
  const TeachInProgram& teach_in = program.teach_in();
  const double ts = program.sample_time;
  Reproduced out;
  out.resampled = !on_sampling_grid(teach_in.times, ts);
  out.samples = out.resampled ? resample({teach_in.times, teach_in.positions}, ts).positions
                              : teach_in.positions;
  out.clamped = clamp_to_strokes(out.samples, teach_in.space, program.machine);
  const std::vector<Vec3>& q = out.samples;
  const int n = static_cast<int>(q.size());
  out.recorded = drives_of(kinematics, teach_in.space, q);
  const std::vector<Vec3> estimates = estimate_derivatives(q, ts);
  TeachInReproduction& result = out.result;
  result.kept =
      teach_in.tolerance
          ? tolerance_nodes(kinematics, teach_in, q, out.recorded, estimates, ts,
                            *teach_in.tolerance)
          : decimated_nodes(n, teach_in.decimate, teach_in.reproduce == TeachInReproduce::Linear);
  KeptReproduction reproduction = reproduce_kept(teach_in, q, result.kept, estimates, ts,
                                                 strokes_of(kinematics, teach_in.space));
  result.derivatives = std::move(reproduction.derivatives);
  result.positions = std::move(reproduction.samples);
  out.path.emplace(std::move(reproduction.path));
  for (int k = 0; k < n; ++k) {
    Vec3 lengths, joints;
    const KinematicsResult status =
        teach_in.space == Space::Cylinders
            ? kinematics.joints_from_cylinders(result.positions[k], joints)
            : kinematics.cylinders_from_joints(result.positions[k], lengths);
    if (!status.ok()) {
      throw PlanError(fmt::format(
          "teach-in: the reproduction leaves the workspace at sample {}: {}", k, describe(status)));
    }
    if (teach_in.space == Space::Cylinders)
      lengths = result.positions[k];
    else
      joints = result.positions[k];
    result.cylinder_deviation =
        result.cylinder_deviation.cwiseMax((lengths - out.recorded.cylinders[k]).cwiseAbs());
    const ToolPose tip = kinematics.tool_from_joints(joints);
    const ToolPose recorded_tip = kinematics.tool_from_joints(out.recorded.joints[k]);
    result.tool_deviation =
        std::max(result.tool_deviation, std::hypot(tip.x - recorded_tip.x, tip.y - recorded_tip.y));
  }
  return out;
}

}  // namespace exmo::detail
