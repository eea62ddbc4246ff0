// Teach-in's `reproduce: linear`, the paper's PTP2 procedure for a decimated recording: straight
// segments in time between the kept samples, each corner rounded within node_tolerance, at rest
// at both ends. A hand-worked reproduction, the kept samples passed within the tolerance, the
// table at 10 ms and at 1 ms, the decimation study for both reproductions, and the reader's
// errors.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <numbers>

#include "exmo/exmo.hpp"
#include "teach_in_programs.hpp"

namespace {

using exmo::Vec3;

const std::filesystem::path example_dir = std::filesystem::path(EXMO_SOURCE_DIR) / "examples";

exmo::Program linear_program(exmo::Program program, int decimate, double node_tolerance) {
  exmo::TeachInProgram& teach_in = program.teach_in();
  teach_in.reproduce = exmo::TeachInReproduce::Linear;
  teach_in.node_tolerance = node_tolerance;
  teach_in.decimate = decimate;
  teach_in.tolerance.reset();
  teach_in.close_cycle = false;
  return program;
}

TEST(TeachInLinear, HandWorkedCornerAndStart) {
  // Kept samples 0, 4 and 8 of a 10 ms recording (decimate 4): A, B, C. The samples between
  // them do not matter to a linear reproduction.
  const Vec3 a(1.000, 1.300, 1.000);
  const Vec3 b = a + Vec3(0.006, -0.003, 0.004);
  const Vec3 c = b + Vec3(0.003, 0.006, -0.002);
  std::vector<Vec3> positions(9, a);
  for (int k = 4; k < 8; ++k) positions[k] = b;
  positions[8] = c;
  const exmo::TeachInReproduction fit =
      exmo::reproduce_teach_in(linear_program(recorded_program(positions), 4, 0.001));
  ASSERT_EQ(fit.kept, (std::vector<int>{0, 4, 8}));
  // The lines meet the end positions a quarter of the end segments in (t = 0.01 and 0.07 s),
  // so each runs 0.03 s: v0 = (B − A)/0.03, v1 = (C − B)/0.03.
  const Vec3 v0 = (b - a) / 0.03, v1 = (c - b) / 0.03;
  // The corner at B: b = 4·tolerance/|v1 − v0| = 0.0107 s (under the 0.02 s of room), and the
  // parabola passes B + (v1 − v0)·b/4, 1 mm from it.
  const double half_width = 4.0 * 0.001 / (v1 - v0).norm();
  ASSERT_LT(half_width, 0.02);
  const Vec3 expected_corner = b + (v1 - v0) * half_width / 4.0;
  EXPECT_LT((fit.positions[4] - expected_corner).norm(), 1e-12);
  EXPECT_NEAR((fit.positions[4] - b).norm(), 0.001, 1e-12);
  // The start: at rest at A, a parabola over [0, 0.02] s onto the first line: at 0.01 s it is
  // A + v0·0.01/4, at 0.02 s on the line, A + v0·0.01.
  EXPECT_EQ(fit.positions[0], a);
  EXPECT_LT((fit.positions[1] - (a + v0 * 0.0025)).norm(), 1e-12);
  EXPECT_LT((fit.positions[2] - (a + v0 * 0.01)).norm(), 1e-12);
  EXPECT_EQ(fit.positions[8], c);
  EXPECT_EQ(fit.derivatives.front(), Vec3::Zero());
  EXPECT_LT((fit.derivatives[1] - 0.5 * (v0 + v1)).norm(), 1e-9) << "mid-blend: the mean slope";
  EXPECT_EQ(fit.derivatives.back(), Vec3::Zero());
}

TEST(TeachInLinear, ASharpCornerIsRefusedAndTheHintNamesTheTolerance) {
  // A corner taken at speed with node_tolerance 0 keeps its velocity jump: the validator
  // refuses it, and the message says what rounds it.
  std::vector<Vec3> positions;
  const Vec3 from(1.05, 1.30, 1.00);
  for (int k = 0; k <= 120; ++k) {
    const double tau = std::clamp((k - 10) / 100.0, 0.0, 1.0);
    const double ramp = 0.5 * (1.0 - std::cos(std::numbers::pi * tau));
    positions.push_back(from + Vec3(0.08 * ramp, 0.0, 0.04 * std::sin(std::numbers::pi * ramp)));
  }
  const std::string error =
      teach_in_plan_error(linear_program(recorded_program(positions), 8, 0.0));
  EXPECT_NE(error.find("a larger node_tolerance rounds its corners more gently"), std::string::npos)
      << error;
  EXPECT_EQ(teach_in_plan_error(linear_program(recorded_program(positions), 8, 0.001)),
            "(no error)");
}

//! The largest distance of a reproduction's interior kept samples from the recording's, in the
//! program's space (the Euclidean norm node_tolerance bounds).
double largest_node_miss(const exmo::TeachInReproduction& fit, const std::vector<Vec3>& samples) {
  double miss = 0.0;
  for (std::size_t j = 1; j + 1 < fit.kept.size(); ++j) {
    const int k = fit.kept[j];
    miss = std::max(miss, (fit.positions[k] - samples[k]).norm());
  }
  return miss;
}

TEST(TeachInLinear, EveryKeptSampleIsPassedWithinTheToleranceAtTenAndOneMillisecond) {
  const exmo::Program example = exmo::load_program(example_dir / "teach-in-cycle.yaml");
  for (const double ts : {0.01, 0.001}) {
    exmo::Program program = example;
    program.sample_time = ts;  // a 10 ms recording is resampled to 1 ms
    const int decimate = ts == 0.01 ? 4 : 40;
    for (const double tolerance : {0.0005, 0.001, 0.002}) {
      const exmo::Program linear = linear_program(program, decimate, tolerance);
      const exmo::TeachInReproduction fit = exmo::reproduce_teach_in(linear);
      const exmo::Plan plan = exmo::plan_teach_in(linear);
      const std::string where = fmt::format("Ts {} s, tolerance {} m", ts, tolerance);
      // The recording on the sampling grid is what the kept samples are taken from.
      const std::vector<Vec3> samples =
          exmo::resample({program.teach_in().times, program.teach_in().positions}, ts).positions;
      ASSERT_EQ(samples.size(), plan.table.rows.size()) << where;
      EXPECT_LE(largest_node_miss(fit, samples), tolerance * (1.0 + 1e-9)) << where;
      EXPECT_NO_THROW(exmo::validate(plan.table, program.machine, exmo::limits_of(program)))
          << where;
      EXPECT_EQ(plan.table.rows.front().q_rate, Vec3::Zero()) << where;
      EXPECT_EQ(plan.table.rows.back().q_rate, Vec3::Zero()) << where;
      EXPECT_EQ(plan.summary.interpolation, exmo::Interpolation::Linear);
    }
  }
}

TEST(TeachInLinear, TheToleranceModeKeepsTheChordsAndCornersWithinIt) {
  // The chords decide which samples are kept, and segments are split until the assembled
  // reproduction, corners rounded, stays under the tolerance.
  const exmo::Program example = exmo::load_program(example_dir / "teach-in-cycle.yaml");
  std::size_t previous_kept = 0;
  for (const double tolerance : {0.2e-3, 0.05e-3}) {
    exmo::Program program = linear_program(example, 1, 0.001);
    program.teach_in().tolerance = tolerance;
    const exmo::TeachInReproduction fit = exmo::reproduce_teach_in(program);
    EXPECT_LT(fit.cylinder_deviation.maxCoeff(), tolerance) << tolerance << " m";
    EXPECT_GT(fit.kept.size(), previous_kept) << "a tighter tolerance keeps more";
    previous_kept = fit.kept.size();
    EXPECT_NO_THROW(exmo::plan_teach_in(program)) << tolerance << " m";
  }
}

//! exmo's own recording of a dig cycle under manual control, with the machine's sensor noise.
exmo::Program noisy_dig_cycle() {
  const exmo::Machine machine = exmo::load_machine("exact");
  const exmo::PlantParameters plant = exmo::recording_plant(machine);
  const Vec3 start = exmo::mid_stroke(machine);
  const exmo::Recording recording = exmo::record_manual(
      plant, exmo::dig_cycle_levers(plant, exmo::CylinderLimits::from(machine), start), start,
      0.01);
  exmo::Program program = recorded_program(recording.positions);
  program.teach_in().times = recording.times;
  return program;
}

TEST(TeachInLinear, DecimationStudyOfBothReproductions) {
  const std::array<int, 6> factors{1, 2, 4, 8, 16, 32};
  const std::array<std::pair<const char*, exmo::Program>, 2> recordings{
      std::pair{"the example's smooth recording",
                exmo::load_program(example_dir / "teach-in-cycle.yaml")},
      std::pair{"exmo teach's noisy dig cycle", noisy_dig_cycle()}};
  for (const auto& [name, program] : recordings) {
    const auto cubic = exmo::decimation_study(program, factors);
    const auto linear = exmo::decimation_study(linear_program(program, 1, 0.001), factors);
    std::cout << name << ", reproduce: cubic\n"
              << study_table(cubic) << name << ", reproduce: linear, node_tolerance 1 mm\n"
              << study_table(linear);
    ASSERT_EQ(linear.size(), factors.size());
    // With every sample kept, the linear reproduction only rounds its corners: within 1 mm.
    EXPECT_LE(linear[0].cylinder_deviation.maxCoeff(), 0.001 * (1.0 + 1e-9)) << name;
    EXPECT_EQ(cubic[0].cylinder_deviation.maxCoeff(), 0.0) << name;
    EXPECT_TRUE(cubic[0].valid) << name << ": " << cubic[0].error;
  }
}

}  // namespace
