#include "exmo/core/setpoints.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include "exmo/core/deadline.hpp"
#include "exmo/core/error.hpp"

namespace exmo {
namespace {

//! m/s; below this tool speed the cutting angle is undefined and the last one is held.
constexpr double resting_tool_speed = 1e-6;
//! m; rounding allowance on the stroke ends.
constexpr double length_slack = 1e-9;
//! m; rounding allowance on the positions' agreement with the rates and the acceleration limit.
constexpr double position_slack = 1e-12;
//! A move between rests is shown to the validator with at least this many sample periods.
constexpr int periods_per_move = 4;
constexpr double two_pi = 2.0 * std::numbers::pi;
constexpr double inverse_two_pi = 1.0 / two_pi;

//! s, the time of the shortest move between two rests of the motion: the path's stops and its
//! ends (the law need not rest elsewhere where it reaches ṡ = 0 for a moment, at a point where
//! the cylinders hardly move); the whole duration when the path has no stop.
double shortest_move(const TimeLaw& law, const DrivePath& path) {
  const std::vector<double>& grid = law.grid();
  const std::vector<double>& times = law.times();
  double shortest = law.duration();
  double rest_time = 0.0;
  for (const double stop : path.stops()) {
    // The time the law reaches the stop: at its first grid point there.
    const auto at = std::lower_bound(grid.begin(), grid.end(), stop);
    if (at == grid.end()) break;
    const double time = times[static_cast<std::size_t>(at - grid.begin())];
    if (time > rest_time) shortest = std::min(shortest, time - rest_time);
    rest_time = time;
  }
  if (law.duration() > rest_time) shortest = std::min(shortest, law.duration() - rest_time);
  return shortest;
}

}  // namespace

SetPointTable sample_table(const Kinematics& kinematics, const DrivePath& path, const TimeLaw& law,
                           double sample_time) {
  if (!(sample_time > 0.0)) {
    throw Error(ErrorKind::Value, fmt::format("sample_time {} s must be positive", sample_time));
  }
  // Coarser periods would hide a move between two rows at rest, and with it whatever it breaks.
  const double shortest = shortest_move(law, path);
  const double largest_period = shortest / periods_per_move;
  if (sample_time > largest_period) {
    throw Error(ErrorKind::Value,
                fmt::format("sample_time {} s is too coarse for this motion: its shortest move "
                            "between rests takes {:.4f} s and must span {} sample periods; the "
                            "largest sample_time allowed is {:.6f} s",
                            sample_time, shortest, periods_per_move,
                            std::floor(largest_period * 1e6) / 1e6));
  }
  const auto samples = static_cast<std::size_t>(std::ceil(law.duration() / sample_time - 1e-9));
  std::vector<TimeLaw::Sample> states;
  states.reserve(samples + 1);
  // TimeLaw::evaluate at ascending times, its interval found by walking on from the last
  // sample's instead of a binary search per sample.
  const std::vector<double>& times = law.times();
  const std::vector<double>& grid = law.grid();
  const std::vector<double>& x = law.sdot_squared();
  const std::vector<double>& u = law.sddot();
  std::size_t interval = 0;
  for (std::size_t k = 0; k <= samples; ++k) {
    const double t = std::clamp(k * sample_time, 0.0, law.duration());
    while (interval + 1 < u.size() && times[interval + 1] <= t) ++interval;
    const double tau = t - times[interval];
    const double sdot_start = std::sqrt(x[interval]);
    states.push_back({std::clamp(grid[interval] + sdot_start * tau + 0.5 * u[interval] * tau * tau,
                                 grid[interval], grid[interval + 1]),
                      std::max(0.0, sdot_start + u[interval] * tau), u[interval]});
  }
  return sample_table(kinematics, path, states, sample_time);
}

SetPointTable sample_table(const Kinematics& kinematics, const DrivePath& path,
                           const std::vector<TimeLaw::Sample>& law, double sample_time) {
  const Machine& machine = kinematics.machine();
  const CylinderLimits areas = CylinderLimits::areas_of(machine);
  SetPointTable table;
  // A joint machine's generalized coordinates are its joint angles whatever the path's space.
  table.space = machine.coordinates == Space::Joints ? Space::Joints : path.space();
  table.drives = machine.coordinates;
  table.sample_time = sample_time;
  // Each row is built where it is stored, once: a resize would write the whole table twice.
  table.rows.reserve(law.size());
  int first_defined_angle = -1;
  for (std::size_t k = 0; k < law.size(); ++k) {
    check_deadline();
    const TimeLaw::Sample& state = law[k];
    DrivePoint point;
    if (const KinematicsResult result = path.evaluate(state.s, point); !result.ok()) {
      throw Error(ErrorKind::Unreachable,
                  fmt::format("the path leaves the workspace at s = {:.6f}: {}", state.s,
                              describe(result)));
    }
    const PathPoint& q = table.space == Space::Cylinders ? point.cylinders : point.joints;
    SetPoint& row = table.rows.emplace_back();
    row.t = k * sample_time;
    row.s = state.s;
    row.q = q.q;
    row.q_rate = q.dq * state.sdot;
    row.cylinders = point.cylinders.q;
    row.cylinder_rates = point.cylinders.dq * state.sdot;
    row.joints = point.joints.q;
    row.tool = point.tool;
    row.pump_flow = areas.flow(row.cylinder_rates);
    const Vec3 tool_rate = point.tool_rate * state.sdot;
    if (tool_rate.head<2>().squaredNorm() > resting_tool_speed * resting_tool_speed) {
      const double teeth = row.tool.phi + machine.teeth_angle;
      // Wrapped into [−π, π] by the nearest multiple of 2π (std::remainder's result, faster).
      const double angle = teeth - std::atan2(tool_rate.y(), tool_rate.x());
      row.cutting_angle = angle - two_pi * std::nearbyint(angle * inverse_two_pi);
      if (first_defined_angle < 0) first_defined_angle = static_cast<int>(k);
    } else if (k > 0) {
      row.cutting_angle = table.rows[k - 1].cutting_angle;
    }
    // The acceleration columns are what validate() holds to the limits: the change of velocity
    // from the row before over one period (from rest before the first row).
    const SetPoint* before = k > 0 ? &table.rows[k - 1] : nullptr;
    row.q_acceleration = (row.q_rate - (before ? before->q_rate : Vec3::Zero())) / sample_time;
    row.cylinder_accelerations =
        (row.cylinder_rates - (before ? before->cylinder_rates : Vec3::Zero())) / sample_time;
  }
  // Before the tool first moves, hold the angle it will start cutting at.
  for (int k = 0; k < first_defined_angle; ++k) {
    table.rows[k].cutting_angle = table.rows[first_defined_angle].cutting_angle;
  }
  return table;
}

namespace {

//! The breaks of one table: the worst of each drive and quantity, and which is worst of all. A
//! stroke break outranks every ratio (no time scaling cures it); the rest rank by value / limit.
class Breaks {
 public:
  //! Notes a break; `describe` words it, and is called only when it is its kind's worst so far.
  template <typename Describe>
  void note(std::size_t sample, double time, Drive drive, const char* quantity, double value,
            double limit, Describe&& describe) {
    const bool stroke = std::string_view(quantity) == "length";
    const double rank = stroke ? std::numeric_limits<double>::infinity() : value / limit;
    for (Break& known : breaks_) {
      if (known.drive == drive && known.quantity == quantity) {
        if (rank > known.rank)
          known = {sample, time, drive, quantity, value, limit, rank, describe()};
        return;
      }
    }
    breaks_.push_back({sample, time, drive, quantity, value, limit, rank, describe()});
  }

  //! Throws the worst break, its message listing every drive and quantity that breaks.
  void throw_worst() const {
    if (breaks_.empty()) return;
    const auto worst =
        std::max_element(breaks_.begin(), breaks_.end(),
                         [](const Break& a, const Break& b) { return a.rank < b.rank; });
    std::string message =
        fmt::format("set point {} at t = {:.3f} s: {}", worst->sample, worst->time, worst->what);
    if (breaks_.size() > 1) {
      message += "; every break:";
      for (const Break& known : breaks_) {
        message += &known == &breaks_.front() ? " " : ", ";
        if (known.quantity != "pump flow") message += fmt::format("{} ", name(known.drive));
        message += known.quantity;
        if (known.quantity != "length") message += fmt::format(" {:.3g}×", known.rank);
        message += fmt::format(" at t = {:.3f} s", known.time);
      }
    }
    throw ValidationError(static_cast<int>(worst->sample), worst->time, worst->drive,
                          worst->quantity, worst->value, worst->limit, message);
  }

 private:
  struct Break {
    std::size_t sample;
    double time;
    Drive drive;
    std::string quantity;
    double value, limit, rank;
    std::string what;
  };
  std::vector<Break> breaks_;
};

}  // namespace

void validate(const SetPointTable& table, const Machine& machine, const CylinderLimits& limits) {
  const double ts = table.sample_time;
  // A joint machine's drives are checked as joints, in rad.
  const bool joints = machine.coordinates == Space::Joints;
  const char* drive_kind = joints ? "joint" : "cylinder";
  const char* unit = joints ? "rad" : "m";
  const Vec3 low = machine.min_coordinates(), high = machine.max_coordinates();
  const auto time_of = [&](std::size_t k) {
    return k < table.rows.size() ? table.rows[k].t : table.duration() + ts;
  };
  // A table whose times or values are broken is refused at once; the limits are all checked.
  const auto refuse = [&](std::size_t k, const char* quantity, double value, double limit,
                          const std::string& what) {
    throw ValidationError(static_cast<int>(k), time_of(k), Drive::Boom, quantity, value, limit,
                          fmt::format("set point {} at t = {:.3f} s: {}", k, time_of(k), what));
  };
  // Whether the rate columns change by more than the acceleration limit allows from row k − 1 to
  // row k (from rest before the first row, to rest after the last).
  const auto rates_jump = [&](std::size_t k, int i) {
    const double from = k > 0 ? table.rows[k - 1].cylinder_rates[i] : 0.0;
    const double to = k < table.rows.size() ? table.rows[k].cylinder_rates[i] : 0.0;
    return std::abs(to - from) / ts > limits.max_acceleration[i] * (1.0 + validation_tolerance);
  };
  Breaks breaks;
  Vec3 previous_rates = Vec3::Zero();
  for (std::size_t k = 0; k <= table.rows.size(); ++k) {
    const bool after_end = k == table.rows.size();
    const double time = time_of(k);
    // After the last row the fixture must be able to stop within one period.
    const Vec3 rates = after_end ? Vec3::Zero() : table.rows[k].cylinder_rates;
    for (const Drive drive : drives) {
      const int i = index(drive);
      const double change = std::abs(rates[i] - previous_rates[i]) / ts;
      if (change > limits.max_acceleration[i] * (1.0 + validation_tolerance)) {
        breaks.note(k, time, drive, "acceleration", change, limits.max_acceleration[i], [&] {
          return fmt::format(
              "{} {} velocity changes by {:.6f} {}/s in one period: {:.4f} {}/s² "
              "exceeds its acceleration limit {:.4f} {}/s²{}",
              name(drive), drive_kind, rates[i] - previous_rates[i], unit, change, unit,
              limits.max_acceleration[i], unit,
              k == 0      ? " (the table must start at rest)"
              : after_end ? " (the table must end at rest)"
                          : "");
        });
      }
    }
    if (after_end) break;
    const SetPoint& row = table.rows[k];
    if (std::abs(row.t - k * ts) > 1e-9) {
      refuse(k, "time", row.t, k * ts,
             fmt::format("time {:.9f} s is not {} × the sample time {} s", row.t, k, ts));
    }
    const bool finite = row.q.allFinite() && row.q_rate.allFinite() &&
                        row.q_acceleration.allFinite() && row.cylinders.allFinite() &&
                        row.cylinder_rates.allFinite() && row.cylinder_accelerations.allFinite() &&
                        row.joints.allFinite() && std::isfinite(row.tool.x) &&
                        std::isfinite(row.tool.y) && std::isfinite(row.tool.phi) &&
                        std::isfinite(row.cutting_angle) && std::isfinite(row.pump_flow);
    if (!finite) refuse(k, "finite", NAN, 0.0, "a value is not finite");
    for (const Drive drive : drives) {
      const int i = index(drive);
      const double length = row.cylinders[i];
      if (length < low[i] - length_slack || length > high[i] + length_slack) {
        breaks.note(k, time, drive, "length", length, length < low[i] ? low[i] : high[i], [&] {
          return joints ? fmt::format(
                              "{} joint angle {:.6f} rad is outside its limits [{:.6f}, "
                              "{:.6f}] rad",
                              name(drive), length, low[i], high[i])
                        : fmt::format(
                              "{} cylinder length {:.6f} m is outside its stroke "
                              "[{:.6f}, {:.6f}] m",
                              name(drive), length, low[i], high[i]);
        });
      }
      const double speed = std::abs(row.cylinder_rates[i]);
      const bool too_fast = speed > limits.max_speed[i] * (1.0 + validation_tolerance);
      if (too_fast) {
        breaks.note(k, time, drive, "speed", speed, limits.max_speed[i], [&] {
          return fmt::format("{} {} speed {:.6f} {}/s exceeds its limit {:.6f} {}/s", name(drive),
                             drive_kind, speed, unit, limits.max_speed[i], unit);
        });
      }
      // A step too long for the speed limit is its own break only where the stated speed is
      // within it: otherwise it is the same break, already noted as the speed.
      if (k > 0 && !too_fast) {
        const double step = std::abs(length - table.rows[k - 1].cylinders[i]);
        const double max_step = limits.max_speed[i] * ts;
        if (step > max_step * (1.0 + validation_tolerance) + 1e-12) {
          breaks.note(k, time, drive, "step", step, max_step, [&] {
            return fmt::format(
                "{} {} moves {:.6f} {} in one period, more than its speed limit "
                "allows ({:.6f} {})",
                name(drive), drive_kind, step, unit, max_step, unit);
          });
        }
      }
      const double max_acceleration = limits.max_acceleration[i];
      // The positions themselves, not only the rate columns, must be a motion within the
      // acceleration limit: their second difference over Ts² is a weighted mean of the
      // acceleration around the row (rest before the first row and after the last), and no motion
      // whose acceleration stays within the limit moves farther from the trapezoid of its end
      // rates in one period than a·Ts²/4. Each is its own break only where the rate columns are
      // within the limit: otherwise it is the same break, already noted as the acceleration.
      const double before = table.rows[k > 0 ? k - 1 : 0].cylinders[i];
      const double after = table.rows[std::min(k + 1, table.rows.size() - 1)].cylinders[i];
      const double implied = std::abs(after - 2.0 * length + before) / (ts * ts);
      if (!rates_jump(k, i) && !rates_jump(k + 1, i) &&
          implied > max_acceleration * (1.0 + validation_tolerance) + position_slack / (ts * ts)) {
        breaks.note(k, time, drive, "acceleration", implied, max_acceleration, [&] {
          return fmt::format(
              "{} {} positions around this row imply {:.4f} {}/s² (their second difference "
              "over the sample time squared), more than its acceleration limit {:.4f} {}/s²",
              name(drive), drive_kind, implied, unit, max_acceleration, unit);
        });
      }
      if (k > 0 && !rates_jump(k, i)) {
        const double moved = length - before;
        const double trapezoid =
            0.5 * ts * (row.cylinder_rates[i] + table.rows[k - 1].cylinder_rates[i]);
        const double off = std::abs(moved - trapezoid);
        const double max_off = max_acceleration * ts * ts / 4.0;
        if (off > max_off * (1.0 + validation_tolerance) + position_slack) {
          breaks.note(k, time, drive, "rate", off, max_off, [&] {
            return fmt::format(
                "{} {} moves {:.6f} {} in one period, but its rate column ({:.6f} and "
                "{:.6f} {}/s) implies {:.6f} ± {:.6f} {} within its acceleration limit",
                name(drive), drive_kind, moved, unit, table.rows[k - 1].cylinder_rates[i],
                row.cylinder_rates[i], unit, trapezoid, max_off, unit);
          });
        }
      }
    }
    if (limits.pump_flow_m3s > 0.0) {
      const double flow = limits.flow(row.cylinder_rates);
      if (flow > limits.pump_flow_m3s * (1.0 + validation_tolerance)) {
        breaks.note(k, time, Drive::Boom, "pump flow", flow, limits.pump_flow_m3s, [&] {
          return fmt::format("pump flow {:.3f} l/min exceeds the pump's output {:.3f} l/min",
                             flow * 60e3, limits.pump_flow_m3s * 60e3);
        });
      }
    }
    previous_rates = rates;
  }
  breaks.throw_worst();
}

}  // namespace exmo
