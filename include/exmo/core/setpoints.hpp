// Set-point tables: a trajectory sampled at the sampling period (the paper's "set point
// tables"), and the validator that every table passes before it leaves exmo.
#pragma once

#include <iosfwd>
#include <stdexcept>
#include <string>
#include <vector>

#include "exmo/core/error.hpp"
#include "exmo/core/path.hpp"
#include "exmo/core/timing.hpp"

namespace exmo {

//! One sampling instant: what the cylinders' position controllers get, and what it means.
struct SetPoint {
  double t{0.0};                      //!< s
  double s{0.0};                      //!< path parameter
  Vec3 q{Vec3::Zero()};               //!< generalized coordinates (the table's space)
  Vec3 q_rate{Vec3::Zero()};          //!< dq/dt
  Vec3 q_acceleration{Vec3::Zero()};  //!< (q_rate − the row before's) / sample time
  Vec3 cylinders{Vec3::Zero()};       //!< m, pin to pin; a joint machine's joint angles
  Vec3 cylinder_rates{Vec3::Zero()};  //!< m/s
  //! m/s², (cylinder_rates − the row before's) / sample time, from rest before the first row:
  //! the accelerations validate() holds to the limits
  Vec3 cylinder_accelerations{Vec3::Zero()};
  Vec3 joints{Vec3::Zero()};  //!< rad
  ToolPose tool{};            //!< tip and bucket angle
  double cutting_angle{0.0};  //!< rad, velocity direction to teeth direction; held at rest
  double pump_flow{0.0};      //!< m³/s, Σ area·|v| with the piston area extending
};

//! A trajectory sampled every `sample_time`, starting at t = 0.
struct SetPointTable {
  Space space{Space::Cylinders};
  //! The machine's own coordinates: a joint machine's table has no cylinder-length columns.
  Space drives{Space::Cylinders};
  double sample_time{0.01};  //!< s
  std::vector<SetPoint> rows;
  double duration() const { return rows.empty() ? 0.0 : rows.back().t; }
};

//! Samples a path under a time law at t = 0, Ts, 2Ts, … up to the first sample at or past the
//! law's end (where it rests). Throws std::invalid_argument if the path leaves the workspace, and
//! when the sample time is longer than a quarter of the law's shortest move between rests (so
//! coarse that the rows could hide a move), naming the largest sample_time allowed.
SetPointTable sample_table(const Kinematics& kinematics, const DrivePath& path, const TimeLaw& law,
                           double sample_time);
//! The same from the path parameter's state at each sample (the online stepper's output).
SetPointTable sample_table(const Kinematics& kinematics, const DrivePath& path,
                           const std::vector<TimeLaw::Sample>& law, double sample_time);

//! A table that breaks a limit: which sample, when, which drive, what value and which limit.
class ValidationError : public Error {
 public:
  ValidationError(int sample, double time, Drive drive, std::string quantity, double value,
                  double limit, const std::string& message)
      : Error(ErrorKind::Limit, message, ErrorContext::of_value(value, limit)),
        sample(sample),
        time(time),
        drive(drive),
        quantity(std::move(quantity)),
        value(value),
        limit(limit) {}
  int sample;
  double time;  //!< s
  Drive drive;
  //! "length", "speed", "acceleration", "pump flow", "step", "rate", "time", "finite"
  std::string quantity;
  double value;
  double limit;
};

//! Checks every row: cylinder lengths within their strokes; speeds, accelerations (the change
//! of velocity between samples, from rest before the first and to rest after the last) and the
//! pump flow within `limits`; position steps no longer than the speed limit allows; positions
//! that a motion within the acceleration limit makes (their second difference, and each period's
//! move against the trapezoid of its rates); uniform time; finite values. Throws ValidationError
//! for a broken time or value at once; otherwise, after every row, for the worst break (a stroke
//! first, then the largest ratio of value to limit), its message listing every drive and quantity
//! that breaks with its worst ratio.
void validate(const SetPointTable& table, const Machine& machine, const CylinderLimits& limits);

//! Relative slack the validator allows for rounding, on speed, acceleration and pump limits.
constexpr double validation_tolerance{1e-6};

}  // namespace exmo
