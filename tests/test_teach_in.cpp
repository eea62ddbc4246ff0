// Teach-in (the paper's 4.2): known answers of the reproduction, close_cycle, the tolerance mode,
// the decimation study on the example's dig cycle, every bad-input error, and random recordings
// that must plan into a valid table or be refused with a message.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <sstream>

#include "exmo/exmo.hpp"
#include "teach_in_programs.hpp"

namespace {

using exmo::Vec3;

constexpr double ts = 0.01;

exmo::Program teach_program(std::vector<Vec3> positions, int decimate = 1) {
  exmo::Program program = recorded_program(std::move(positions), ts);
  program.teach_in().decimate = decimate;
  return program;
}

//! 3τ² − 2τ³: the cubic of eq. (3) from 0 to 1 with zero end derivatives.
double smoothstep(double tau) { return tau * tau * (3.0 - 2.0 * tau); }

//! A recording that is a cubic in time in each cylinder, at rest at both ends.
std::vector<Vec3> cubic_recording(double duration = 4.0) {
  const Vec3 from(1.00, 1.40, 0.90), to(1.20, 1.20, 1.10);
  std::vector<Vec3> positions;
  const int samples = static_cast<int>(std::lround(duration / ts));
  for (int k = 0; k <= samples; ++k) {
    positions.push_back(from + smoothstep(static_cast<double>(k) / samples) * (to - from));
  }
  return positions;
}

// ---------------------------------------------------------------------------------------------
// The example's recording and its generator.
//
// No operator recording exists yet, so examples/teach-in-cycle.csv is synthetic: a dig cycle
// planned by exmo itself (PTP2, the cubic of eq. (1)–(3) through six nodes, time_optimal under
// 70% of the eXact arm's limits), plus a slow operator-like wobble of each cylinder (2–3 mm at
// 0.7–1.6 Hz, faded in and out by sin²(πt/T) so the cycle starts and ends at rest), written with
// 1 µm resolution. EXMO_WRITE_EXAMPLES=1 rewrites the file from this generator.

std::string dig_cycle_csv() {
  exmo::Program program;
  program.method = exmo::Ptp2Program{};
  program.machine = exmo::load_machine("exact");
  program.limits = program.machine.hydraulics;
  program.limits.pump_flow_m3s *= 0.7;
  program.limits.max_speed *= 0.7;
  program.limits.max_acceleration *= 0.7;
  program.ptp2().points = {
      {1.202496, 1.286704, 1.001872},  // tip (2.6, -0.2), bucket angle -1.2: above the cut
      {1.102384, 1.201781, 1.056119},  // (2.6, -1.0), -1.6: penetrated
      {1.097240, 1.316954, 1.087222},  // (1.9, -1.1), -2.2: dragging
      {1.089290, 1.359463, 1.171132},  // (1.5, -0.8), -3.0: filling
      {1.165269, 1.368172, 1.225801},  // (1.6, 0.0), -3.4: lifting
      {1.180340, 1.321675, 1.247716}   // (1.8, 0.3), -3.6: lifted, bucket curled
  };
  program.ptp2().interpolation = exmo::Interpolation::Cubic;
  program.ptp2().timing.mode = exmo::TimingMode::TimeOptimal;
  const exmo::Plan plan = exmo::plan_ptp2(program);
  const double duration = plan.table.duration();
  const Vec3 amplitude(0.002, 0.003, 0.002), frequency(0.7, 1.1, 1.6), phase(0.0, 1.0, 2.0);
  std::string csv = "t,boom,arm,bucket\n";
  for (const exmo::SetPoint& row : plan.table.rows) {
    const double fade = std::pow(std::sin(std::numbers::pi * row.t / duration), 2);
    Vec3 position = row.cylinders;
    for (int i = 0; i < 3; ++i) {
      position[i] +=
          fade * amplitude[i] * std::sin(2.0 * std::numbers::pi * frequency[i] * row.t + phase[i]);
    }
    csv +=
        fmt::format("{:.2f},{:.6f},{:.6f},{:.6f}\n", row.t, position[0], position[1], position[2]);
  }
  return csv;
}

const std::filesystem::path example_dir = std::filesystem::path(EXMO_SOURCE_DIR) / "examples";

TEST(TeachInExample, RecordingIsWhatItsGeneratorWrites) {
  const std::string generated = dig_cycle_csv();
  const auto file = example_dir / "teach-in-cycle.csv";
  if (const char* write = std::getenv("EXMO_WRITE_EXAMPLES"); write && std::string(write) == "1") {
    std::ofstream(file) << generated;
  }
  std::ifstream in(file);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_EQ(text.str(), generated) << "regenerate with EXMO_WRITE_EXAMPLES=1";
}

TEST(TeachInExample, PlansIntoAValidClosedTable) {
  const exmo::Program program = exmo::load_program(example_dir / "teach-in-cycle.yaml");
  EXPECT_EQ(program.method_name(), "teach_in");
  EXPECT_EQ(program.teach_in().decimate, 4);
  EXPECT_TRUE(program.teach_in().close_cycle);
  const exmo::Plan plan = exmo::plan(program);
  EXPECT_NO_THROW(exmo::validate(plan.table, program.machine, exmo::limits_of(program)));
  EXPECT_EQ(plan.summary.method, "teach_in");
  EXPECT_EQ(plan.summary.timing, "recorded");
  const std::size_t recorded = program.teach_in().positions.size();
  EXPECT_GT(plan.table.rows.size(), recorded);
  EXPECT_LT((plan.table.rows.back().cylinders - program.teach_in().positions.front()).norm(), 1e-9);
  const auto out = std::filesystem::path(testing::TempDir()) / "teach-in-cycle";
  exmo::write_plan(plan, out);
  EXPECT_TRUE(std::filesystem::exists(out / "setpoints.csv"));
}

// ---------------------------------------------------------------------------------------------
// The paper's claim (4.2): "For the sampling period of the order of 10 ms, even drastic
// reduction (by several times) of the recording frequency should not cause considerable
// deviations of the reproduced trajectory from the planned one."

TEST(TeachInStudy, DecimationOfTheDigCycle) {
  const exmo::Program program = exmo::load_program(example_dir / "teach-in-cycle.yaml");
  const std::array<int, 6> factors{1, 2, 4, 8, 16, 32};
  const auto results = exmo::decimation_study(program, factors);
  ASSERT_EQ(results.size(), factors.size());
  double previous_cylinder = -1.0, previous_tool = -1.0;
  for (const exmo::DecimationResult& result : results) {
    const double cylinder = result.cylinder_deviation.maxCoeff();
    EXPECT_GE(cylinder, previous_cylinder) << "N = " << result.decimate;
    EXPECT_GE(result.tool_deviation, previous_tool) << "N = " << result.decimate;
    previous_cylinder = cylinder;
    previous_tool = result.tool_deviation;
    const int expected_kept = (result.recorded_samples - 2) / result.decimate + 2;
    EXPECT_EQ(result.kept_samples, expected_kept);
  }
  std::cout << study_table(results);
  EXPECT_EQ(results[0].cylinder_deviation.maxCoeff(), 0.0);
  EXPECT_EQ(results[0].tool_deviation, 0.0);
  for (int j = 0; j < 3; ++j) {  // N = 1, 2, 4: the paper's "no considerable deviation"
    EXPECT_TRUE(results[j].valid) << results[j].error;
    EXPECT_LT(results[j].cylinder_deviation.maxCoeff(), 0.05e-3) << "N = " << results[j].decimate;
    // 0.25 mm: the recording's generator is a time-optimal plan, which since the node-aware
    // grid runs at its limits and makes N = 4 deviate 0.2004 mm at the tip.
    EXPECT_LT(results[j].tool_deviation, 0.25e-3) << "N = " << results[j].decimate;
  }
}

// ---------------------------------------------------------------------------------------------
// Known answers of the reproduction.

TEST(TeachInReproduction, WithoutDecimationTheRecordingIsTheTable) {
  const exmo::Program program = exmo::load_program(example_dir / "teach-in-cycle.yaml");
  exmo::Program every = program;
  every.teach_in().decimate = 1;
  every.teach_in().close_cycle = false;
  const exmo::Plan plan = exmo::plan_teach_in(every);
  ASSERT_EQ(plan.table.rows.size(), program.teach_in().positions.size());
  for (std::size_t k = 0; k < plan.table.rows.size(); ++k) {
    EXPECT_EQ(plan.table.rows[k].cylinders, program.teach_in().positions[k]) << "sample " << k;
    EXPECT_NEAR(plan.table.rows[k].t, k * ts, 1e-12);
  }
  EXPECT_EQ(plan.summary.nodal_points, plan.summary.samples);
  EXPECT_NE(plan.summary.notes.back().find("boom 0.000, arm 0.000, bucket 0.000 mm of "
                                           "cylinder; tool tip 0.000 mm"),
            std::string::npos)
      << plan.summary.notes.back();
}

TEST(TeachInReproduction, ACubicInTimeIsReproducedExactlyByDecimation) {
  // Five-point differences give a cubic's derivatives exactly, and eq. (3) with l over the
  // segment's duration then is that cubic: decimation loses nothing, even with a short last
  // segment (N = 7 does not divide 400).
  for (const int decimate : {2, 7, 16, 50, 400}) {
    const exmo::Program program = teach_program(cubic_recording(), decimate);
    const exmo::TeachInReproduction reproduction = exmo::reproduce_teach_in(program);
    EXPECT_LT(reproduction.cylinder_deviation.maxCoeff(), 1e-12) << "N = " << decimate;
    EXPECT_LT(reproduction.tool_deviation, 1e-11) << "N = " << decimate;
    const exmo::Plan plan = exmo::plan_teach_in(program);
    EXPECT_EQ(plan.summary.nodal_points, 400 / decimate + (400 % decimate ? 2 : 1));
  }
  // A cubic that turns back inside a segment is no overshoot: the recording turns there too.
  std::vector<Vec3> turning;
  for (int k = 0; k <= 200; ++k) {
    const double t = k * ts - 1.0;
    turning.push_back(Vec3(1.1 + 0.05 * (t * t * t - t), 1.3 - 0.02 * t * t, 1.0 + 0.01 * t));
  }
  const auto reproduction = exmo::reproduce_teach_in(teach_program(turning, 40));
  EXPECT_LT(reproduction.cylinder_deviation.maxCoeff(), 1e-12);
}

TEST(TeachInReproduction, HandWorkedSmoothstepBetweenRestingNodes) {
  // 17 samples at rest at 1.00 m for k ≤ 6, a ramp, at rest at 1.01 m for k ≥ 10. Decimated by
  // 16, the nodes are samples 0 and 16 with zero derivatives (five points at rest), so eq. (3)
  // gives Q(l) = 1.00 + 0.01·(3τ² − 2τ³), τ = l / 0.16 s: at k = 4, 1.0015625 m; at k = 8,
  // 1.005 m.
  std::vector<Vec3> positions;
  for (int k = 0; k <= 16; ++k) {
    const double step = std::clamp((k - 6) / 4.0, 0.0, 1.0);
    positions.push_back(Vec3(1.0 + 0.01 * step, 1.3, 1.0));
  }
  const auto reproduction = exmo::reproduce_teach_in(teach_program(positions, 16));
  ASSERT_EQ(reproduction.kept, (std::vector<int>{0, 16}));
  EXPECT_NEAR(reproduction.positions[4][0], 1.0015625, 1e-15);
  EXPECT_NEAR(reproduction.positions[8][0], 1.005, 1e-15);
  EXPECT_NEAR(reproduction.positions[12][0], 1.0084375, 1e-15);
  // The most it is from the recording is at k = 6 (and 10), where the ramp starts: τ = 0.375,
  // 0.01·(3τ² − 2τ³) = 0.0031640625 m.
  EXPECT_NEAR(reproduction.cylinder_deviation[0], 0.0031640625, 1e-12);
  EXPECT_LT(reproduction.cylinder_deviation.tail<2>().maxCoeff(), 1e-15);
}

TEST(TeachInReproduction, NodeDerivativesAreLimitedSoNothingOvershoots) {
  // A quick rise, then rest: the node at 0 sees the steep rise, and with N = 40 its cubic would
  // shoot far past 1.05 m; the derivative is shrunk until every reproduced sample stays in the
  // range the recording spans.
  std::vector<Vec3> positions;
  for (int k = 0; k <= 40; ++k) {
    positions.push_back(Vec3(1.0 + 0.05 * std::min(k / 5.0, 1.0), 1.3, 1.0));
  }
  const exmo::Program program = teach_program(positions, 40);
  const auto reproduction = exmo::reproduce_teach_in(program);
  ASSERT_EQ(reproduction.kept, (std::vector<int>{0, 40}));
  EXPECT_LT(reproduction.derivatives[0][0], 0.05 / 0.05);  // below the recorded 1 m/s
  EXPECT_GT(reproduction.derivatives[0][0], 0.0);
  for (const Vec3& position : reproduction.positions) {
    EXPECT_GE(position[0], 1.0 - 1e-9);
    EXPECT_LE(position[0], 1.05 + 1e-9);
  }
}

TEST(TeachInReproduction, JointSpaceRecordingsAreReproducedInJoints) {
  const exmo::Program cylinders = teach_program(cubic_recording(), 8);
  exmo::Program joints = cylinders;
  joints.teach_in().space = exmo::Space::Joints;
  const exmo::Kinematics kinematics(cylinders.machine);
  for (Vec3& position : joints.teach_in().positions) {
    Vec3 angles;
    ASSERT_TRUE(kinematics.joints_from_cylinders(position, angles).ok());
    position = angles;
  }
  const exmo::Plan plan = exmo::plan_teach_in(joints);
  EXPECT_EQ(plan.table.space, exmo::Space::Joints);
  EXPECT_EQ(plan.table.rows[8].q, joints.teach_in().positions[8]);
  EXPECT_LT((plan.table.rows[8].cylinders - cylinders.teach_in().positions[8]).norm(), 1e-12);
  // Joint angles are not cubic in time here, so decimation deviates, but little.
  const auto reproduction = exmo::reproduce_teach_in(joints);
  EXPECT_GT(reproduction.cylinder_deviation.maxCoeff(), 0.0);
  EXPECT_LT(reproduction.cylinder_deviation.maxCoeff(), 1e-5);
}

// ---------------------------------------------------------------------------------------------
// close_cycle.

TEST(TeachInCloseCycle, EndsAtTheFirstPositionAtRest) {
  exmo::Program program = teach_program(cubic_recording(), 4);
  program.teach_in().close_cycle = true;
  const exmo::Plan plan = exmo::plan_teach_in(program);
  const std::size_t recorded = program.teach_in().positions.size();
  ASSERT_GT(plan.table.rows.size(), recorded + 2);
  EXPECT_NO_THROW(exmo::validate(plan.table, program.machine, exmo::limits_of(program)));
  // The recorded part is untouched, the supplement starts at rest at the last position one
  // period later and ends at rest at the first.
  EXPECT_EQ(plan.table.rows[recorded - 1].cylinders, program.teach_in().positions.back());
  EXPECT_LT((plan.table.rows[recorded].cylinders - program.teach_in().positions.back()).norm(),
            1e-12);
  EXPECT_EQ(plan.table.rows[recorded].cylinder_rates, Vec3::Zero());
  const exmo::SetPoint& last = plan.table.rows.back();
  EXPECT_LT((last.cylinders - program.teach_in().positions.front()).norm(), 1e-9);
  EXPECT_LT(last.cylinder_rates.norm(), 1e-12);
  for (std::size_t k = 0; k < plan.table.rows.size(); ++k) {
    EXPECT_NEAR(plan.table.rows[k].t, k * ts, 1e-9);
  }
  // The closing segment is straight in cylinder space: each cylinder moves monotonically.
  for (std::size_t k = recorded + 1; k < plan.table.rows.size(); ++k) {
    for (int i = 0; i < 3; ++i) {
      const double step = plan.table.rows[k].cylinders[i] - plan.table.rows[k - 1].cylinders[i];
      const double way =
          program.teach_in().positions.front()[i] - program.teach_in().positions.back()[i];
      EXPECT_GE(step * way, -1e-15);
    }
  }
  EXPECT_NE(plan.summary.notes.front().find("close_cycle: "), std::string::npos);
}

TEST(TeachInCloseCycle, AClosedRecordingNeedsNoSupplement) {
  std::vector<Vec3> there = cubic_recording(), back = there;
  std::reverse(back.begin(), back.end());
  there.insert(there.end(), back.begin() + 1, back.end());
  exmo::Program program = teach_program(there, 4);
  program.teach_in().close_cycle = true;
  const exmo::Plan plan = exmo::plan_teach_in(program);
  EXPECT_EQ(plan.table.rows.size(), there.size());
  EXPECT_EQ(plan.summary.notes.front(),
            "close_cycle: the recording already ends at its first position; nothing was added");
}

// ---------------------------------------------------------------------------------------------
// Tolerance mode.

TEST(TeachInTolerance, KeepsTheDeviationUnderTheTolerance) {
  exmo::Program program = exmo::load_program(example_dir / "teach-in-cycle.yaml");
  program.teach_in().close_cycle = false;
  int previous_kept = static_cast<int>(program.teach_in().positions.size()) + 1;
  for (const double tolerance : {0.01e-3, 0.05e-3, 0.2e-3, 1e-3, 5e-3}) {
    program.teach_in().tolerance = tolerance;
    const auto reproduction = exmo::reproduce_teach_in(program);
    EXPECT_LT(reproduction.cylinder_deviation.maxCoeff(), tolerance) << tolerance;
    const int kept = static_cast<int>(reproduction.kept.size());
    EXPECT_LT(kept, previous_kept) << tolerance;
    previous_kept = kept;
    std::cout << fmt::format(
        "tolerance {:.3f} mm: {} kept, largest cylinder deviation {:.4f} mm, "
        "tool tip {:.4f} mm\n",
        tolerance * 1e3, kept, reproduction.cylinder_deviation.maxCoeff() * 1e3,
        reproduction.tool_deviation * 1e3);
    // A coarse reproduction may overshoot an acceleration limit between its few nodes; it is
    // then refused, pointing back at the tolerance (fine ones always plan).
    try {
      const exmo::Plan plan = exmo::plan_teach_in(program);
      EXPECT_EQ(plan.summary.nodal_points, kept);
    } catch (const exmo::PlanError& error) {
      EXPECT_GE(tolerance, 1e-3) << error.what();
      EXPECT_NE(std::string(error.what()).find("a smaller decimate or tolerance"),
                std::string::npos)
          << error.what();
    }
  }
  // Fewer nodes than every 4th sample for the same deviation: 1 mm needs far fewer than 125.
  program.teach_in().tolerance = 1e-3;
  EXPECT_LT(exmo::reproduce_teach_in(program).kept.size(), 40u);
}

TEST(TeachInTolerance, ACubicNeedsOnlyItsEnds) {
  exmo::Program program = teach_program(cubic_recording());
  program.teach_in().tolerance = 1e-6;
  EXPECT_EQ(exmo::reproduce_teach_in(program).kept, (std::vector<int>{0, 400}));
}

// ---------------------------------------------------------------------------------------------
// Bad input: every error names the row (the file's line; the header is line 1) and the column.

//! A valid CSV of `rows` samples at rest, with line `line` (2 = first sample) replaced.
std::string csv_with(int line, const std::string& replacement, int rows = 20) {
  std::string csv = "t,boom,arm,bucket\n";
  for (int k = 0; k < rows; ++k) {
    csv += (k + 2 == line) ? replacement + "\n"
                           : fmt::format("{:.2f},1.100000,1.300000,1.000000\n", k * ts);
  }
  return csv;
}

std::string csv_error(const std::string& csv, exmo::Space space = exmo::Space::Cylinders) {
  const exmo::Kinematics kinematics(exmo::load_machine("exact"));
  std::istringstream in(csv);
  try {
    exmo::read_recording_csv(in, "taught.csv", space, kinematics);
  } catch (const exmo::ProgramError& error) {
    return error.what();
  }
  return "(no error)";
}

TEST(TeachInErrors, ReadsAValidRecording) {
  const exmo::Kinematics kinematics(exmo::load_machine("exact"));
  std::istringstream in("t, boom, arm, bucket, note\n0.50,1.1,1.3,1.0,x\n0.51,1.1,1.3,1.0,y\n\n");
  const exmo::Recording recording =
      exmo::read_recording_csv(in, "taught.csv", exmo::Space::Cylinders, kinematics);
  ASSERT_EQ(recording.times.size(), 2u);
  EXPECT_EQ(recording.times[1], 0.51);
  EXPECT_EQ(recording.positions[1], Vec3(1.1, 1.3, 1.0));
  EXPECT_EQ(csv_error(csv_with(5, "0.0300005,1.1,1.3,1.0")), "(no error)");
}

TEST(TeachInErrors, MissingColumn) {
  EXPECT_EQ(csv_error("t,boom,bucket\n0,1.1,1.0\n"),
            "taught.csv:1: arm: missing column (the header must name t, boom, arm and bucket; it "
            "names t, boom, bucket)");
  EXPECT_EQ(csv_error("t,boom,arm,arm,bucket\n"),
            "taught.csv:1: arm: the column is named twice in the header");
  EXPECT_EQ(csv_error(csv_with(5, "0.03,1.1,1.3")),
            "taught.csv:5: bucket: missing value (the row has 3 fields, the header 4)");
  EXPECT_EQ(csv_error(csv_with(5, "0.03,1.1,1.3,1.0,7")),
            "taught.csv:5: column 5: the row has 5 fields, the header 4");
  EXPECT_EQ(csv_error(""),
            "taught.csv:1: the recording is empty (expected a header t,boom,arm,bucket)");
  EXPECT_EQ(csv_error("t,boom,arm,bucket\n0,1.1,1.3,1.0\n\n0.01,1.1,1.3,1.0\n"),
            "taught.csv:3: a blank line inside the recording (every row is one sample)");
  EXPECT_EQ(csv_error("t,boom,arm,bucket\n0,1.1,1.3,1.0\n"),
            "taught.csv:2: a recording needs at least 2 rows of samples, got 1");
}

TEST(TeachInErrors, UnsortedTime) {
  EXPECT_EQ(csv_error(csv_with(4, "0.01,1.1,1.3,1.0")),
            "taught.csv:4: t: 0.010000 s is not after the previous row's 0.010000 s: the rows "
            "must be sorted by time");
  EXPECT_EQ(csv_error(csv_with(4, "0.00,1.1,1.3,1.0"))
                .rfind("taught.csv:4: t: 0.000000 s is not after", 0),
            0u);
}

TEST(TeachInErrors, NonUniformTimeIsReadAndAGapNamed) {
  // Non-uniform times are read (teach-in resamples them); a lost sample is no gap at 10 ms.
  EXPECT_EQ(csv_error(csv_with(5, "0.035,1.1,1.3,1.0")), "(no error)");
  std::string lost = csv_with(0, "");
  const auto at = lost.find("0.05,");
  lost.erase(at, lost.find('\n', at) - at + 1);
  EXPECT_EQ(csv_error(lost), "(no error)");
  EXPECT_EQ(csv_error(csv_with(5, "0.9,1.1,1.3,1.0")),
            "taught.csv:6: t: 0.040000 s is not after the previous row's 0.900000 s: the rows "
            "must be sorted by time");
  EXPECT_EQ(csv_error(csv_with(21, "0.9,1.1,1.3,1.0")),
            "taught.csv:21: t: a gap of 0.720000 s after the previous row's 0.180000 s, more "
            "than 4 × the recording's median interval 0.010000 s");
}

TEST(TeachInErrors, NonNumber) {
  EXPECT_EQ(csv_error(csv_with(3, "0.01,1.1,1.2x,1.0")),
            "taught.csv:3: arm: '1.2x' is not a finite number");
  EXPECT_EQ(csv_error(csv_with(3, "0.01,nan,1.3,1.0")),
            "taught.csv:3: boom: 'nan' is not a finite number");
  EXPECT_EQ(csv_error(csv_with(3, "0.01,1.1,,1.0")),
            "taught.csv:3: arm: '' is not a finite number");
  EXPECT_EQ(csv_error(csv_with(3, "ten,1.1,1.3,1.0")),
            "taught.csv:3: t: 'ten' is not a finite number");
}

TEST(TeachInErrors, PositionOutsideTheStrokes) {
  EXPECT_EQ(csv_error(csv_with(14, "0.12,1.1,1.3,1.3")),
            "taught.csv:14: bucket: 1.300000 m is outside its stroke [0.840000, 1.260000] m");
  EXPECT_EQ(csv_error(csv_with(2, "0.00,0.9,1.3,1.0")),
            "taught.csv:2: boom: 0.900000 m is outside its stroke [0.905000, 1.305000] m");
  // In joint angles: the angle, the cylinder length it needs, and the stroke.
  const std::string joints = "t,boom,arm,bucket\n0,0.3,-1.4,-1.0\n0.01,0.3,-3.0,-1.0\n";
  EXPECT_EQ(csv_error(joints, exmo::Space::Joints),
            "taught.csv:3: arm: -3.000000 rad needs a cylinder length of 1.594339 m, outside its "
            "stroke [1.046000, 1.556000] m");
}

//! A program file and its recording in a fresh directory; returns load_program's error.
std::string program_error(const std::string& yaml, const std::string& csv = csv_with(0, "")) {
  const auto dir = std::filesystem::path(testing::TempDir()) / "teach-in-errors";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "taught.csv") << csv;
  std::ofstream(dir / "prog.yaml") << yaml;
  try {
    exmo::load_program(dir / "prog.yaml");
  } catch (const exmo::ProgramError& error) {
    const std::string message = error.what();
    const std::string prefix = dir.string() + "/";
    std::string relative = message;
    for (auto at = relative.find(prefix); at != std::string::npos; at = relative.find(prefix)) {
      relative.erase(at, prefix.size());
    }
    return relative;
  }
  return "(no error)";
}

const std::string program_text = "machine: exact\nmethod: teach_in\nrecording: taught.csv\n";

TEST(TeachInErrors, ProgramFile) {
  EXPECT_EQ(program_error(program_text), "(no error)");
  EXPECT_EQ(program_error(program_text, csv_with(14, "0.12,1.1,1.3,1.3")),
            "prog.yaml:3: recording: taught.csv:14: bucket: 1.300000 m is outside its stroke "
            "[0.840000, 1.260000] m");
  EXPECT_EQ(program_error("machine: exact\nmethod: teach_in\nrecording: missing.csv\n"),
            "prog.yaml:3: recording: cannot open missing.csv");
  EXPECT_EQ(program_error("machine: exact\nmethod: teach_in\n"),
            "prog.yaml:1: recording: missing required key");
  EXPECT_EQ(program_error(program_text + "reproduce: spline\n"),
            "prog.yaml:4: reproduce: expected cubic or linear, got 'spline'");
  EXPECT_EQ(program_error(program_text + "node_tolerance: 1 mm\n"),
            "prog.yaml:4: node_tolerance: only reproduce: linear rounds corners; the cubics pass "
            "every kept sample exactly");
  EXPECT_EQ(program_error(program_text + "reproduce: linear\nnode_tolerance: -1 mm\n"),
            "prog.yaml:5: node_tolerance: must be ≥ 0, got -0.001 m");
  EXPECT_EQ(program_error(program_text + "reproduce: linear\nnode_tolerance: 2 mm\n"),
            "(no error)");
  EXPECT_EQ(program_error(program_text + "decimate: 0\n"),
            "prog.yaml:4: decimate: expected a positive integer, got 0");
  EXPECT_EQ(program_error(program_text + "decimate: 2.5\n"),
            "prog.yaml:4: decimate: expected a positive integer, got 2.5");
  EXPECT_EQ(program_error(program_text + "decimate: 2\ntolerance: 5 mm\n"),
            "prog.yaml:5: tolerance: give decimate (every N-th sample) or tolerance (the nodes a "
            "deviation needs), not both");
  EXPECT_EQ(program_error(program_text + "tolerance: -5 mm\n"),
            "prog.yaml:4: tolerance: must be positive, got -5 mm");
  EXPECT_EQ(program_error(program_text + "tolerance: 5 s\n").rfind("prog.yaml:4: tolerance: ", 0),
            0u);
  EXPECT_EQ(program_error(program_text + "close_cycle: maybe\n"),
            "prog.yaml:4: close_cycle: expected true or false");
  EXPECT_EQ(program_error(program_text + "space: tool\n"),
            "prog.yaml:4: space: expected cylinders or joints, got 'tool'");
  EXPECT_EQ(program_error(program_text + "decimation: 4\n")
                .rfind("prog.yaml:4: decimation: unknown key", 0),
            0u);
  // A recording at another rate than the program's sample time is resampled, not refused.
  EXPECT_EQ(program_error(program_text + "sample_time: 20 ms\n"), "(no error)");
  const std::string loaded =
      program_error(program_text + "tolerance: 2 mm\nclose_cycle: true\nspace: cylinders\n");
  EXPECT_EQ(loaded, "(no error)");
}

TEST(TeachInErrors, ProgramFileValues) {
  const auto dir = std::filesystem::path(testing::TempDir()) / "teach-in-values";
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "taught.csv") << csv_with(0, "");
  std::ofstream(dir / "prog.yaml") << program_text << "tolerance: 2 mm\nclose_cycle: true\n";
  const exmo::Program program = exmo::load_program(dir / "prog.yaml");
  EXPECT_EQ(program.teach_in().recording, dir / "taught.csv");
  EXPECT_EQ(program.teach_in().positions.size(), 20u);
  EXPECT_DOUBLE_EQ(*program.teach_in().tolerance, 0.002);
  EXPECT_TRUE(program.teach_in().close_cycle);
  EXPECT_EQ(program.teach_in().decimate, 1);
  EXPECT_EQ(program.teach_in().space, exmo::Space::Cylinders);
}

// A recording faster than the limits is retimed where it is too fast, along its own path: the
// stretches are named by their recorded rows, and every recorded sample is still passed.
TEST(TeachIn, ARecordingTooFastIsRetimedLocallyAlongItsPath) {
  // The boom moves 0.2 m in 0.4 s (a smoothstep peaks at 0.75 m/s).
  const exmo::Program fast = teach_program(cubic_recording(0.4));
  const exmo::Plan plan = exmo::plan_teach_in(fast);
  EXPECT_NO_THROW(exmo::validate(plan.table, fast.machine, exmo::limits_of(fast)));
  const std::vector<Vec3>& recorded = fast.teach_in().positions;
  EXPECT_GT(plan.summary.duration, (recorded.size() - 1) * ts);
  ASSERT_FALSE(plan.summary.slowed.empty());
  EXPECT_EQ(plan.summary.slowed.front().at.rfind("recorded row ", 0), 0u)
      << plan.summary.slowed.front().at;
  // The path is the recording's: each row lies between the recorded samples around its s.
  for (const exmo::SetPoint& row : plan.table.rows) {
    const std::size_t before = std::min(static_cast<std::size_t>(row.s / ts), recorded.size() - 2);
    const Vec3 low = recorded[before].cwiseMin(recorded[before + 1]);
    const Vec3 high = recorded[before].cwiseMax(recorded[before + 1]);
    EXPECT_TRUE(((row.q - low).array() >= -1e-3).all() && ((high - row.q).array() >= -1e-3).all())
        << "t = " << row.t;
  }
  // A recording that begins and ends in mid-motion is brought from rest and back to it.
  std::vector<Vec3> moving;
  for (int k = 0; k < 50; ++k) moving.push_back(Vec3(1.1 + 0.001 * k, 1.3, 1.0));
  const exmo::Program at_ends = teach_program(moving);
  const exmo::Plan brought = exmo::plan_teach_in(at_ends);
  EXPECT_NO_THROW(exmo::validate(brought.table, at_ends.machine, exmo::limits_of(at_ends)));
  EXPECT_EQ(brought.table.rows.front().cylinder_rates, Vec3::Zero());
}

TEST(TeachInErrors, RecordingsThatBreakALimit) {
  // Programs built in code are checked too.
  exmo::Program reversed = teach_program(cubic_recording());
  reversed.teach_in().times[7] = reversed.teach_in().times[6];
  EXPECT_EQ(teach_in_plan_error(reversed),
            "teach-in: recorded sample 7 at t = 0.060000 s is not after sample 6's 0.060000 s");
  exmo::Program uneven = teach_program(cubic_recording());
  uneven.teach_in().times[7] += 0.002;
  EXPECT_EQ(teach_in_plan_error(uneven), "(no error)") << "off the grid, so resampled";
  exmo::Program outside = teach_program(cubic_recording());
  outside.teach_in().positions[9][1] = 1.6;
  EXPECT_EQ(teach_in_plan_error(outside),
            "recorded sample 9: arm: 1.600000 m is outside its stroke [1.046000, 1.556000] m");
  exmo::Program one = teach_program({Vec3(1.1, 1.3, 1.0)});
  EXPECT_EQ(teach_in_plan_error(one), "teach-in: a recording needs at least 2 samples, got 1");
}

// ---------------------------------------------------------------------------------------------
// Random smooth recordings: every table is valid, or the plan is refused with a message.

//! A cycle through random waypoints: in each cylinder a smoothstep of random duration from one
//! waypoint to the next, sometimes with a slow wobble; at rest at both ends.
std::vector<Vec3> random_recording(std::mt19937& random, const exmo::Machine& machine) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const int waypoints = 2 + static_cast<int>(unit(random) * 4);
  const Vec3 low = machine.min_lengths().array() + 0.01,
             high = machine.max_lengths().array() - 0.01;
  std::vector<Vec3> points;
  for (int j = 0; j < waypoints; ++j) {
    points.push_back(low +
                     (high - low).cwiseProduct(Vec3(unit(random), unit(random), unit(random))));
  }
  const double wobble = unit(random) < 0.5 ? 0.0 : 0.004 * unit(random);
  const double frequency = 0.3 + 1.5 * unit(random);
  // Each segment at a random share (0.4 to 1.4) of the fastest smoothstep the speed and
  // acceleration limits allow: peak speed 1.5·Δ/T, peak acceleration 6·Δ/T².
  const exmo::Hydraulics& limits = machine.hydraulics;
  std::vector<Vec3> positions;
  for (int j = 0; j + 1 < waypoints; ++j) {
    const double share = 0.4 + unit(random);
    double duration = 0.1;
    for (int i = 0; i < 3; ++i) {
      const double rise = std::abs(points[j + 1][i] - points[j][i]);
      duration = std::max({duration, 1.5 * rise / (share * limits.max_speed[i]),
                           std::sqrt(6.0 * rise / (share * limits.max_acceleration[i]))});
    }
    double flow = 0.0;  // m³ per unit of 1/T at the peak, with the larger (piston) areas
    for (int i = 0; i < 3; ++i) {
      flow += machine.cylinders[i].piston_area() * 1.5 * std::abs(points[j + 1][i] - points[j][i]);
    }
    duration = std::max(duration, flow / (share * limits.pump_flow_m3s));
    const int samples = static_cast<int>(std::ceil(duration / ts));
    for (int k = (j == 0 ? 0 : 1); k <= samples; ++k) {
      positions.push_back(points[j] + smoothstep(static_cast<double>(k) / samples) *
                                          (points[j + 1] - points[j]));
    }
  }
  const double duration = (positions.size() - 1) * ts;
  for (std::size_t k = 0; k < positions.size(); ++k) {
    const double t = k * ts;
    const double fade = std::pow(std::sin(std::numbers::pi * t / duration), 2);
    for (int i = 0; i < 3; ++i) {
      positions[k][i] += fade * wobble * std::sin(2.0 * std::numbers::pi * frequency * t + i);
    }
    positions[k] = positions[k].cwiseMax(machine.min_lengths()).cwiseMin(machine.max_lengths());
  }
  return positions;
}

TEST(TeachInProperty, RandomRecordingsPlanValidOrAreRefused) {
  std::mt19937 random(20240605);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const exmo::Machine machine = exmo::load_machine("exact");
  const exmo::Kinematics kinematics(machine);
  int valid = 0, refused = 0;
  for (int trial = 0; trial < 200; ++trial) {
    exmo::Program program = teach_program(random_recording(random, machine));
    program.teach_in().decimate = std::array{1, 2, 4, 8, 16, 32}[trial % 6];
    program.teach_in().close_cycle = unit(random) < 0.5;
    if (trial % 5 == 4) program.teach_in().tolerance = 0.0001 + 0.005 * unit(random);
    if (trial % 7 == 3) {
      program.teach_in().space = exmo::Space::Joints;
      for (Vec3& position : program.teach_in().positions) {
        Vec3 joints;
        ASSERT_TRUE(kinematics.joints_from_cylinders(position, joints).ok());
        position = joints;
      }
    }
    try {
      const exmo::Plan plan = exmo::plan_teach_in(program);
      EXPECT_NO_THROW(exmo::validate(plan.table, machine, exmo::limits_of(program))) << trial;
      const auto reproduction = exmo::reproduce_teach_in(program);
      if (program.teach_in().tolerance) {
        EXPECT_LT(reproduction.cylinder_deviation.maxCoeff(), *program.teach_in().tolerance)
            << trial;
      }
      if (program.teach_in().close_cycle) {
        Vec3 first = program.teach_in().positions.front();
        EXPECT_LT((plan.table.rows.back().q - first).norm(), 1e-9) << trial;
      }
      ++valid;
    } catch (const exmo::PlanError& error) {
      const std::string message = error.what();
      EXPECT_NE(message.find("breaks a limit"), std::string::npos) << trial << ": " << message;
      EXPECT_NE(message.find("set point "), std::string::npos) << trial << ": " << message;
      if (std::getenv("EXMO_TEACH_IN_VERBOSE")) std::cout << trial << ": " << message << "\n";
      ++refused;
    }
  }
  // A recording too fast for the limits is retimed where it is, not refused: every one plans.
  std::cout << fmt::format("{} valid tables, {} refused\n", valid, refused);
  EXPECT_EQ(valid, 200);
}

}  // namespace
