#include "exmo/sim/manual_control.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "exmo/core/deadline.hpp"

namespace exmo {

Vec3 LeverScript::at(double t) const {
  if (times.empty()) return Vec3::Zero();
  if (t <= times.front()) return levers.front();
  if (t >= times.back()) return levers.back();
  const auto upper = std::upper_bound(times.begin(), times.end(), t);
  const std::size_t k = static_cast<std::size_t>(upper - times.begin());
  const double share = (t - times[k - 1]) / (times[k] - times[k - 1]);
  return levers[k - 1] + share * (levers[k] - levers[k - 1]);
}

LeverScript dig_cycle_levers(const PlantParameters& plant, const CylinderLimits& limits,
                             const Vec3& start) {
  // Each phase moves some cylinders by a share of their stroke (+ extends) over a duration; the
  // levers ramp in and out over `ramp` so that the recorded motion keeps the acceleration limits.
  struct Phase {
    Vec3 stroke_share;
    double duration;  //!< s, at full lever; lengthened when a limit would break
  };
  const std::array<Phase, 4> phases{{
      {{-0.15, -0.25, 0.0}, 2.0},   // lower the boom, reach the arm out
      {{0.0, 0.35, 0.30}, 3.0},     // drag the arm in and curl the bucket: the cut
      {{0.25, 0.0, 0.10}, 2.0},     // lift with the bucket curled
      {{-0.10, -0.10, -0.40}, 2.5}  // reach out and dump
  }};
  constexpr double ramp = 0.5;  // s
  LeverScript script;
  script.times.push_back(0.0);
  script.levers.push_back(Vec3::Zero());
  double t = 0.5;
  Vec3 position = start;
  for (const Phase& phase : phases) {
    // Lever per drive for a constant speed over the phase (the ramps take half their time's
    // travel each), capped at 80% of max_speed and, together, at 90% of the pump's flow.
    const double nominal = phase.duration - ramp;
    Vec3 speed, flow;
    double stretch = 1.0;
    for (int i = 0; i < 3; ++i) {
      speed[i] = phase.stroke_share[i] * (plant.max_length[i] - plant.min_length[i]) / nominal;
      stretch = std::max(stretch, std::abs(speed[i]) / (0.8 * limits.max_speed[i]));
      flow[i] =
          std::abs(speed[i]) * (speed[i] > 0.0 ? plant.extend_area[i] : plant.retract_area[i]);
    }
    stretch = std::max(stretch, flow.sum() / (0.9 * plant.pump_flow));
    speed /= stretch;
    const double duration = nominal * stretch + ramp;
    Vec3 lever;
    for (int i = 0; i < 3; ++i) {
      const double area = speed[i] > 0.0 ? plant.extend_area[i] : plant.retract_area[i];
      const double opening = std::abs(speed[i]) * area / plant.valve_flow[i];
      lever[i] =
          speed[i] == 0.0
              ? 0.0
              : std::copysign(plant.valve_dead_band + opening * (1.0 - plant.valve_dead_band),
                              speed[i]);
    }
    script.times.push_back(t);
    script.levers.push_back(Vec3::Zero());
    script.times.push_back(t + ramp);
    script.levers.push_back(lever);
    script.times.push_back(t + duration - ramp);
    script.levers.push_back(lever);
    script.times.push_back(t + duration);
    script.levers.push_back(Vec3::Zero());
    position += speed * (duration - ramp);
    t += duration + 0.3;
  }
  script.times.push_back(t + 0.5);
  script.levers.push_back(Vec3::Zero());
  for (int i = 0; i < 3; ++i) {
    if (position[i] < plant.min_length[i] || position[i] > plant.max_length[i]) {
      throw std::invalid_argument(fmt::format(
          "dig cycle: from {:.3f} m the {} cylinder would end at {:.3f} m, outside its stroke "
          "{:.3f}–{:.3f} m; start nearer mid-stroke",
          start[i], name(drives[i]), position[i], plant.min_length[i], plant.max_length[i]));
    }
  }
  return script;
}

Recording record_manual(const PlantParameters& plant, const LeverScript& script, const Vec3& start,
                        double sample_time, unsigned seed, LeverGuard* guard) {
  const int substeps = integration_steps_per_sample(plant, sample_time);
  HydraulicPlant hydraulics(plant, start);
  PositionSensors sensors(plant, seed);
  Recording recording;
  const auto samples = static_cast<std::size_t>(std::floor(script.duration() / sample_time)) + 1;
  recording.times.reserve(samples);
  recording.positions.reserve(samples);
  for (std::size_t k = 0; k < samples; ++k) {
    check_deadline();
    const double t = static_cast<double>(k) * sample_time;
    recording.times.push_back(t);
    recording.positions.push_back(sensors.read(hydraulics.lengths()));
    if (guard) guard->sense(recording.positions.back());
    for (int step = 0; step < substeps; ++step) {
      const Vec3 levers = script.at(t + step * plant.integration_step);
      hydraulics.step(guard ? guard->levers(levers) : levers);
    }
  }
  return recording;
}

PlantParameters recording_plant(const Machine& machine) { return plant_parameters(machine); }

Vec3 mid_stroke(const Machine& machine) {
  return (machine.min_lengths() + machine.max_lengths()) / 2.0;
}

}  // namespace exmo
