// Teach-in from real recordings: noise at rest at the ends, any sample rate and non-uniform
// times resampled to the sampling period, and the rows a gap or reversed time is named by.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <sstream>

#include "exmo/exmo.hpp"

namespace {

using exmo::Vec3;

exmo::Program teach_program(const exmo::Recording& recording) {
  exmo::Program program;
  program.method = exmo::TeachInProgram{};
  program.machine = exmo::load_machine("exact");
  program.limits = program.machine.hydraulics;
  program.sample_time = 0.01;
  program.teach_in().times = recording.times;
  program.teach_in().positions = recording.positions;
  return program;
}

//! Cylinder lengths at rest for `rest` s, then a cosine move of `travel` over `move` s, then at
//! rest again: slow enough for the exact arm's limits.
Vec3 rest_move_rest(double t, double rest = 0.5, double move = 2.0) {
  const Vec3 from(1.05, 1.30, 1.00), travel(0.10, -0.10, 0.12);
  const double tau = std::clamp((t - rest) / move, 0.0, 1.0);
  return from + 0.5 * (1.0 - std::cos(std::numbers::pi * tau)) * travel;
}

TEST(TeachInRecordings, NoisyRecordingAtRestAtBothEndsReplaysAtNOne) {
  std::mt19937 random(7);
  std::normal_distribution<double> noise(0.0, 0.01e-3);  // the sensors' default noise, 0.01 mm
  exmo::Recording recording;
  for (int k = 0; k <= 300; ++k) {
    recording.times.push_back(k * 0.01);
    recording.positions.push_back(rest_move_rest(k * 0.01) +
                                  Vec3(noise(random), noise(random), noise(random)));
  }
  // The sensors' noise makes the cubics through the samples bend between them, which the limits
  // hold exactly: a few short stretches are slowed, by at most a few periods in all.
  const exmo::Plan plan = exmo::plan_teach_in(teach_program(recording));
  EXPECT_GE(plan.table.rows.size(), recording.times.size());
  EXPECT_LE(plan.table.rows.size(), recording.times.size() + 10);
  for (const exmo::SetPoint& row : plan.table.rows) {
    const auto k = static_cast<std::size_t>(std::lround(row.s / 0.01));
    EXPECT_LT((row.q - recording.positions[k]).cwiseAbs().maxCoeff(), 0.5e-3) << "t = " << row.t;
  }
  EXPECT_EQ(plan.table.rows.front().q_rate, Vec3::Zero()) << "at rest within its noise";
  EXPECT_EQ(plan.table.rows.back().q_rate, Vec3::Zero());
}

TEST(TeachInRecordings, ExmosOwnNoisyRecordingReplaysAtNOne) {
  const exmo::Machine machine = exmo::load_machine("exact");
  const exmo::PlantParameters plant = exmo::recording_plant(machine);
  EXPECT_GT(plant.sensor_noise, 0.0) << "recorded with the machine's own sensor noise";
  const Vec3 start = exmo::mid_stroke(machine);
  const exmo::Recording recording = exmo::record_manual(
      plant, exmo::dig_cycle_levers(plant, exmo::CylinderLimits::from(machine), start), start,
      0.01);
  const exmo::Plan plan = exmo::plan_teach_in(teach_program(recording));
  EXPECT_GE(plan.table.rows.size(), recording.times.size());
  EXPECT_LE(plan.summary.duration, 1.1 * recording.times.back()) << plan.summary.duration;
}

TEST(TeachInRecordings, ARecordingThatStartsAtSpeedIsBroughtFromRest) {
  // No noise and a steady 0.1 m/s from the first row: not at rest, so the table gathers that
  // speed from rest along the recorded path, the stretch named by its recorded row.
  exmo::Recording recording;
  for (int k = 0; k <= 100; ++k) {
    const double t = k * 0.01;
    recording.times.push_back(t);
    recording.positions.push_back(rest_move_rest(t) + Vec3(0.1 * std::min(t, 0.5), 0.0, 0.0));
  }
  const exmo::Program program = teach_program(recording);
  const exmo::Plan plan = exmo::plan_teach_in(program);
  EXPECT_NO_THROW(exmo::validate(plan.table, program.machine, exmo::limits_of(program)));
  EXPECT_EQ(plan.table.rows.front().cylinder_rates, Vec3::Zero());
  ASSERT_FALSE(plan.summary.slowed.empty());
  EXPECT_EQ(plan.summary.slowed.front().at, "recorded row 0");
}

//! The largest cylinder distance of the table's rows from the motion sampled.
double largest_deviation(const exmo::Plan& plan, double rest, double move) {
  double largest = 0.0;
  for (const exmo::SetPoint& row : plan.table.rows) {
    largest = std::max(largest, (row.q - rest_move_rest(row.t, rest, move)).cwiseAbs().maxCoeff());
  }
  return largest;
}

TEST(TeachInRecordings, FortyMillisecondRecordingReplaysEveryTenMilliseconds) {
  exmo::Recording recording;
  for (int k = 0; k <= 75; ++k) {
    recording.times.push_back(k * 0.04);
    recording.positions.push_back(rest_move_rest(k * 0.04));
  }
  const exmo::Plan plan = exmo::plan_teach_in(teach_program(recording));
  ASSERT_EQ(plan.table.rows.size(), 301u) << "3 s every 10 ms";
  for (std::size_t k = 0; k < recording.times.size(); ++k) {
    EXPECT_LT((plan.table.rows[4 * k].q - recording.positions[k]).cwiseAbs().maxCoeff(), 1e-3)
        << "sample " << k;
  }
  EXPECT_LT(largest_deviation(plan, 0.5, 2.0), 1e-3) << "and between them";
  EXPECT_NE(plan.summary.path.find("resampled to 301 samples"), std::string::npos)
      << plan.summary.path;
}

TEST(TeachInRecordings, NonUniformTimesAreResampled) {
  std::mt19937 random(3);
  std::uniform_real_distribution<double> interval(0.005, 0.03);
  exmo::Recording recording;
  for (double t = 0.0; t < 3.0; t += interval(random)) {
    recording.times.push_back(t);
    recording.positions.push_back(rest_move_rest(t));
  }
  const exmo::Plan plan = exmo::plan_teach_in(teach_program(recording));
  EXPECT_LT(largest_deviation(plan, 0.5, 2.0), 1e-3);
  EXPECT_NEAR(plan.table.rows.back().t, recording.times.back() - recording.times.front(), 0.01);
}

std::string csv_error(const std::string& csv) {
  const exmo::Kinematics kinematics(exmo::load_machine("exact"));
  std::istringstream in(csv);
  try {
    exmo::read_recording_csv(in, "taught.csv", exmo::Space::Cylinders, kinematics);
  } catch (const exmo::ProgramError& error) {
    return error.what();
  }
  return "(no error)";
}

TEST(TeachInRecordings, AGapOrReversedTimeNamesTheRow) {
  std::string csv = "t,boom,arm,bucket\n";
  for (const double t : {0.0, 0.04, 0.08, 0.12, 0.5, 0.54}) {
    csv += fmt::format("{},1.1,1.3,1.0\n", t);
  }
  EXPECT_EQ(csv_error(csv),
            "taught.csv:6: t: a gap of 0.380000 s after the previous row's 0.120000 s, more than "
            "4 × the recording's median interval 0.040000 s");
  EXPECT_EQ(csv_error("t,boom,arm,bucket\n0,1.1,1.3,1.0\n0.04,1.1,1.3,1.0\n0.02,1.1,1.3,1.0\n"),
            "taught.csv:4: t: 0.020000 s is not after the previous row's 0.040000 s: the rows "
            "must be sorted by time");
  // The same checks when a program is given its recording through the API.
  exmo::Recording recording;
  for (const double t : {0.0, 0.04, 0.08, 0.12, 0.5, 0.54}) {
    recording.times.push_back(t);
    recording.positions.emplace_back(1.1, 1.3, 1.0);
  }
  try {
    exmo::plan_teach_in(teach_program(recording));
    FAIL() << "a gap was accepted";
  } catch (const exmo::PlanError& error) {
    EXPECT_EQ(std::string(error.what()),
              "teach-in: recorded sample 4: a gap of 0.380000 s after the previous row's "
              "0.120000 s, more than 4 × the recording's median interval 0.040000 s");
  }
}

}  // namespace
