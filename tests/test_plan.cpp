// Planning end to end: the validator, the examples, the paper's Fig. 3–4 claim, and randomized
// PTP2 programs in every timing mode, none of which may yield a table that breaks a limit.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "exmo/exmo.hpp"

namespace {

using exmo::Vec3;

exmo::Program base_program(exmo::TimingMode mode = exmo::TimingMode::TimeOptimal) {
  exmo::Program program;
  program.method = exmo::Ptp2Program{};
  program.machine = exmo::load_machine("exact");
  program.limits = program.machine.hydraulics;
  program.ptp2().points = {{1.00, 1.20, 1.00}, {1.20, 1.40, 1.10}, {1.05, 1.30, 0.95}};
  program.ptp2().timing.mode = mode;
  return program;
}

//! A valid table to break, planned with the trapezoid law.
exmo::Plan valid_plan() { return exmo::plan(base_program(exmo::TimingMode::Trapezoid)); }

std::string validation_error(const exmo::SetPointTable& table, const exmo::Program& program) {
  try {
    exmo::validate(table, program.machine, exmo::limits_of(program));
  } catch (const exmo::ValidationError& error) {
    return error.what();
  }
  return "(valid)";
}

//! The break `validate` finds in `table`; a ValidationError of quantity "none" if it passes.
exmo::ValidationError break_in(const exmo::SetPointTable& table, const exmo::Machine& machine,
                               const exmo::CylinderLimits& limits) {
  try {
    exmo::validate(table, machine, limits);
  } catch (const exmo::ValidationError& error) {
    return error;
  }
  return {0, 0.0, exmo::Drive::Boom, "none", 0.0, 0.0, "(valid)"};
}

TEST(Validator, AcceptsAPlannedTable) {
  const auto plan = valid_plan();
  EXPECT_EQ(validation_error(plan.table, base_program()), "(valid)");
}

TEST(Validator, RejectsACylinderBeyondItsStroke) {
  auto plan = valid_plan();
  plan.table.rows[40].cylinders[2] = 1.27;
  const std::string error = validation_error(plan.table, base_program());
  EXPECT_EQ(error,
            "set point 40 at t = 0.400 s: bucket cylinder length 1.270000 m is outside its "
            "stroke [0.840000, 1.260000] m; every break: bucket acceleration 3.4e+03× at t = "
            "0.400 s, bucket length at t = 0.400 s, bucket step 73.1× at t = 0.400 s, bucket "
            "rate 6.81e+03× at t = 0.400 s");
}

TEST(Validator, RejectsASpeedAboveTheLimit) {
  const auto plan = valid_plan();
  exmo::Program slower = base_program();
  slower.limits.max_speed[1] = 0.9 * plan.summary.peak_speeds[1];
  const std::string error = validation_error(plan.table, slower);
  // The worst sample over the lowered limit is named, with its speed and the limit.
  EXPECT_NE(error.find(fmt::format("m/s exceeds its limit {:.6f} m/s", slower.limits.max_speed[1])),
            std::string::npos)
      << error;
  EXPECT_EQ(error.find("set point "), 0u);
  EXPECT_NE(error.find(": arm cylinder speed "), std::string::npos) << error;
}

TEST(Validator, RejectsAVelocityJump) {
  auto plan = valid_plan();
  plan.table.rows[30].cylinder_rates[1] += 0.05;
  EXPECT_NE(validation_error(plan.table, base_program())
                .find("set point 30 at t = 0.300 s: arm cylinder velocity changes by"),
            std::string::npos);
}

// A table is checked as a motion: positions that no motion within the acceleration limit makes
// are refused, even where every column holds its limit.
TEST(Validator, RejectsPositionsTheRatesAndLimitsCannotExplain) {
  const exmo::Program program = base_program();
  const exmo::CylinderLimits limits = exmo::limits_of(program);
  const double ts = 0.01;
  // Where a drive accelerates hardest (0.9 times its limit), its length is moved back by
  // 0.9 a·Ts²/4: each period still agrees with the trapezoid of its rates within a·Ts²/4, but the
  // second difference of the lengths now implies 0.45 times the limit more.
  auto plan = valid_plan();
  std::size_t hardest = 1;
  int drive = 0;
  for (std::size_t k = 1; k + 1 < plan.table.rows.size(); ++k) {
    for (int i = 0; i < 3; ++i) {
      const double ratio =
          std::abs(plan.table.rows[k].cylinder_accelerations[i]) / limits.max_acceleration[i];
      const double best = std::abs(plan.table.rows[hardest].cylinder_accelerations[drive]) /
                          limits.max_acceleration[drive];
      if (ratio > best) hardest = k, drive = i;
    }
  }
  exmo::SetPoint& row = plan.table.rows[hardest];
  const double a = row.cylinder_accelerations[drive];
  const double expected = std::abs(a) / limits.max_acceleration[drive] + 0.45;
  ASSERT_GT(expected, 1.3);
  row.cylinders[drive] -= std::copysign(0.9 * limits.max_acceleration[drive] * ts * ts / 4.0, a);
  {
    const exmo::ValidationError error = break_in(plan.table, program.machine, limits);
    const std::string message = error.what();
    EXPECT_EQ(error.quantity, "acceleration") << message;
    EXPECT_EQ(exmo::index(error.drive), drive);
    EXPECT_NEAR(error.value / error.limit, expected, 0.02) << message;
    EXPECT_NE(message.find("positions around this row imply"), std::string::npos) << message;
  }
  // A 0.2 mm bulge of the arm's length at one row, its rate column unchanged: the period before
  // moves 8 times farther from the trapezoid of its rates than a·Ts²/4, and the lengths' second
  // difference implies 4 times the limit.
  plan = valid_plan();
  plan.table.rows[50].cylinders[1] += 2.0 * limits.max_acceleration[1] * ts * ts;
  {
    const exmo::ValidationError error = break_in(plan.table, program.machine, limits);
    const std::string message = error.what();
    EXPECT_EQ(error.drive, exmo::Drive::Arm);
    EXPECT_EQ(error.quantity, "rate") << message;
    EXPECT_NE(message.find("arm cylinder moves 0.000591 m in one period, but its rate column"),
              std::string::npos)
        << message;
    EXPECT_NE(message.find("arm acceleration 4×"), std::string::npos) << message;
    EXPECT_NE(message.find("arm rate 8×"), std::string::npos) << message;
  }
  // The boom's rate column says 5% more than its lengths move, where its changes stay within a
  // doubled acceleration limit: the positions disagree with the rates.
  plan = valid_plan();
  for (exmo::SetPoint& each : plan.table.rows) each.cylinder_rates[0] *= 1.05;
  exmo::CylinderLimits generous = limits;
  generous.max_acceleration *= 2.0;
  generous.max_speed *= 2.0;
  const exmo::ValidationError error = break_in(plan.table, program.machine, generous);
  EXPECT_EQ(error.drive, exmo::Drive::Boom);
  EXPECT_EQ(error.quantity, "rate") << error.what();
  EXPECT_NE(std::string(error.what()).find("boom cylinder moves "), std::string::npos)
      << error.what();
}

TEST(Validator, RejectsATableThatDoesNotStartOrEndAtRest) {
  auto plan = valid_plan();
  plan.table.rows.erase(plan.table.rows.begin() + 60, plan.table.rows.end());
  EXPECT_NE(validation_error(plan.table, base_program()).find("(the table must end at rest)"),
            std::string::npos);
}

TEST(Validator, RejectsPumpFlowAboveThePumpOutput) {
  auto plan = valid_plan();
  exmo::Program tight = base_program();
  tight.limits.pump_flow_m3s = 0.5 * plan.summary.peak_pump_flow;
  EXPECT_NE(validation_error(plan.table, tight).find("exceeds the pump's output"),
            std::string::npos);
}

TEST(Validator, RejectsAPositionStepAndBadTimeAndNaN) {
  auto plan = valid_plan();
  plan.table.rows[20].cylinders[0] += 0.01;
  EXPECT_NE(validation_error(plan.table, base_program()).find("boom cylinder moves"),
            std::string::npos);
  plan = valid_plan();
  plan.table.rows[20].t += 0.001;
  EXPECT_NE(validation_error(plan.table, base_program()).find("is not 20 × the sample time"),
            std::string::npos);
  plan = valid_plan();
  plan.table.rows[20].tool.x = NAN;
  EXPECT_NE(validation_error(plan.table, base_program()).find("a value is not finite"),
            std::string::npos);
}

TEST(Plan, EveryTimingModeGivesAValidTable) {
  for (const auto mode : {exmo::TimingMode::Trapezoid, exmo::TimingMode::TimeOptimal,
                          exmo::TimingMode::Pump, exmo::TimingMode::CylinderSpeed,
                          exmo::TimingMode::Proportional, exmo::TimingMode::Conventional}) {
    exmo::Program program = base_program(mode);
    program.limits.pump_flow_m3s = 3e-3;  // so that cylinder_speed (pump-blind) is within it
    if (mode == exmo::TimingMode::Proportional) {
      program.ptp2().interpolation = exmo::Interpolation::Cubic;
      program.ptp2().timing.total_time = 12.0;
    }
    if (mode == exmo::TimingMode::Conventional) {
      program.ptp2().timing.total_time = 12.0;
      program.ptp2().timing.node_speeds = {0.0, 0.0, 0.0};
      program.ptp2().interpolation = exmo::Interpolation::Cubic;
      program.ptp2().timing.node_speeds = {0.0, 0.05, 0.0};
    }
    const exmo::Plan plan = exmo::plan(program);
    EXPECT_EQ(validation_error(plan.table, program), "(valid)") << name(mode);
    EXPECT_GT(plan.summary.duration, 0.5) << name(mode);
    EXPECT_LT((plan.table.rows.back().cylinders - program.ptp2().points.back()).norm(), 1e-9);
    EXPECT_LT((plan.table.rows.front().cylinders - program.ptp2().points.front()).norm(), 1e-12);
  }
}

TEST(Plan, TimeOptimalIsTheFastestMode) {
  std::map<std::string, double> durations;
  for (const auto mode :
       {exmo::TimingMode::Trapezoid, exmo::TimingMode::TimeOptimal, exmo::TimingMode::Pump}) {
    durations[std::string(name(mode))] = exmo::plan(base_program(mode)).summary.duration;
  }
  EXPECT_LE(durations["time_optimal"], durations["trapezoid"] + 1e-9);
  EXPECT_LE(durations["time_optimal"], durations["pump"] + 0.02);  // the stepper is quantized to Ts
}

TEST(PlanErrors, ProportionalOnALinearPathSaysWhy) {
  exmo::Program program = base_program(exmo::TimingMode::Proportional);
  program.ptp2().timing.total_time = 30.0;
  try {
    exmo::plan(program);
    FAIL();
  } catch (const exmo::PlanError& error) {
    const std::string message = error.what();
    // The worst break is named (at a corner, where the pace cannot change), with every drive.
    EXPECT_EQ(message.rfind("the proportional timing breaks a limit: set point ", 0), 0u)
        << message;
    EXPECT_NE(message.find("every break: boom acceleration"), std::string::npos) << message;
    EXPECT_NE(message.find("use interpolation: cubic"), std::string::npos) << message;
  }
}

TEST(PlanErrors, TooShortTotalTimeNamesTheMinimum) {
  exmo::Program program = base_program(exmo::TimingMode::Proportional);
  program.ptp2().interpolation = exmo::Interpolation::Cubic;
  program.ptp2().timing.total_time = 0.5;
  try {
    exmo::plan(program);
    FAIL();
  } catch (const exmo::PlanError& error) {
    const std::string message = error.what();
    EXPECT_EQ(message.rfind("timing.total_time 0.500 s is shorter than the limits allow for timing "
                            "mode proportional: the minimum feasible time is ",
                            0),
              0u)
        << message;
    // The minimum it names really is feasible.
    EXPECT_EQ(error.kind(), exmo::ErrorKind::Limit);
    EXPECT_EQ(error.key(), "timing.total_time");
    EXPECT_EQ(error.context().value, 0.5);
    ASSERT_TRUE(error.context().limit);
    EXPECT_NE(message.find(fmt::format("is {:.3f} s", *error.context().limit)), std::string::npos);
    program.ptp2().timing.total_time = error.context().limit;
    EXPECT_NO_THROW(exmo::plan(program));
  }
}

TEST(PlanErrors, StartCurrentNeedsTheCurrentPosition) {
  exmo::Program program = base_program(exmo::TimingMode::Pump);
  program.ptp2().start_current = true;
  EXPECT_THROW(exmo::plan(program), exmo::PlanError);
  try {
    exmo::plan(program, Vec3(1.0, 2.0, 1.0));
  } catch (const exmo::PlanError& error) {
    EXPECT_STREQ(error.what(),
                 "current position: arm cylinder would be 2.000000 m, outside its "
                 "stroke [1.046000, 1.556000] m");
  }
  const auto plan = exmo::plan(program, Vec3(1.1, 1.1, 1.1));
  EXPECT_EQ(plan.table.rows.front().cylinders, Vec3(1.1, 1.1, 1.1));
  EXPECT_EQ(plan.summary.nodal_points, 4);
}

//! Straight dig stroke of examples/ptp2-fig3.yaml with `nodes` nodal points along it.
double deviation_with_nodes(int nodes) {
  const exmo::Kinematics kinematics(exmo::load_machine("exact"));
  exmo::Program program = base_program(exmo::TimingMode::Pump);
  program.ptp2().points.clear();
  for (int k = 0; k < nodes; ++k) {
    const double f = static_cast<double>(k) / (nodes - 1);
    Vec3 lengths;
    EXPECT_TRUE(kinematics.cylinders_from_tool({2.6 - f, -1.1, -1.6 - 0.8 * f}, lengths).ok());
    program.ptp2().points.push_back(lengths);
  }
  return exmo::plan(program).summary.tool_deviation_from_chord.value();
}

TEST(Plan, ToolPathDeviationShrinksAsNodesAreAdded) {
  // The paper, Fig. 3–4: "The tool path is closer to a linear function if the number of nodal
  // points increases."
  double previous = deviation_with_nodes(2);
  EXPECT_GT(previous, 0.05);
  for (const int nodes : {3, 6, 11, 21}) {
    const double deviation = deviation_with_nodes(nodes);
    EXPECT_LT(deviation, previous) << nodes << " nodes";
    previous = deviation;
  }
  EXPECT_LT(previous, 0.001);
}

TEST(Plan, ExamplesPlanAndWriteTheirFiles) {
  for (const char* example : {"ptp2-fig3", "ptp2-fig4"}) {
    const auto program =
        exmo::load_program(std::string(EXMO_SOURCE_DIR) + "/examples/" + example + ".yaml");
    const auto plan = exmo::plan(program);
    const auto out = std::filesystem::path(testing::TempDir()) / example;
    exmo::write_plan(plan, out);
    std::ifstream csv(out / "setpoints.csv");
    std::string header;
    std::getline(csv, header);
    EXPECT_EQ(header.rfind("t,boom,arm,bucket,boom_v,arm_v,bucket_v,", 0), 0u);
    int rows = 0;
    for (std::string line; std::getline(csv, line);) ++rows;
    EXPECT_EQ(rows, plan.summary.samples);
    std::ifstream summary(out / "summary.json");
    std::stringstream text;
    text << summary.rdbuf();
    EXPECT_NE(text.str().find("\"deviation_from_chord_max\""), std::string::npos);
    EXPECT_NE(text.str().find("\"path\": \"cylinder space, linear interpolation, "),
              std::string::npos);
  }
}

// --- randomized programs ----------------------------------------------------------------------

//! Programs per timing mode; EXMO_STRESS_PROGRAMS raises it for a long stress run.
int random_programs() {
  const char* text = std::getenv("EXMO_STRESS_PROGRAMS");
  return text ? std::atoi(text) : 10000;
}

//! An independent check of a table against the limits (not exmo::validate), from its rates and
//! from its positions.
void expect_within_limits(const exmo::SetPointTable& table, const exmo::Machine& machine,
                          const exmo::CylinderLimits& limits, const std::string& what) {
  constexpr double slack = 1e-6;
  Vec3 previous = Vec3::Zero();
  for (std::size_t k = 0; k <= table.rows.size(); ++k) {
    const Vec3 rates = k < table.rows.size() ? table.rows[k].cylinder_rates : Vec3::Zero();
    double flow = 0.0;
    for (int i = 0; i < 3; ++i) {
      ASSERT_LE(std::abs(rates[i] - previous[i]) / table.sample_time,
                limits.max_acceleration[i] * (1 + slack))
          << what << " sample " << k;
      ASSERT_LE(std::abs(rates[i]), limits.max_speed[i] * (1 + slack)) << what;
      flow += (rates[i] > 0 ? limits.extend_area[i] : limits.retract_area[i]) * std::abs(rates[i]);
      if (k < table.rows.size()) {
        ASSERT_GE(table.rows[k].cylinders[i], machine.cylinders[i].min_length - 1e-9) << what;
        ASSERT_LE(table.rows[k].cylinders[i], machine.cylinders[i].max_length + 1e-9) << what;
      }
    }
    if (limits.pump_flow_m3s > 0) {
      ASSERT_LE(flow, limits.pump_flow_m3s * (1 + slack)) << what;
    }
    // From the positions alone: the speed between samples is within the limit, and matches the
    // mean of the rates the table states (to 5% of the limit, for the law's curvature).
    if (k > 0 && k < table.rows.size()) {
      const Vec3 moved =
          (table.rows[k].cylinders - table.rows[k - 1].cylinders) / table.sample_time;
      for (int i = 0; i < 3; ++i) {
        ASSERT_LE(std::abs(moved[i]), limits.max_speed[i] * (1 + slack)) << what << " sample " << k;
        ASSERT_NEAR(moved[i], 0.5 * (rates[i] + previous[i]), 0.05 * limits.max_speed[i])
            << what << " sample " << k;
      }
    }
    previous = rates;
  }
}

class RandomPrograms : public ::testing::TestWithParam<exmo::TimingMode> {};

TEST_P(RandomPrograms, NoEmittedTableBreaksALimit) {
  const exmo::TimingMode mode = GetParam();
  const exmo::Machine machine = exmo::load_machine("exact");
  const exmo::Kinematics kinematics(machine);
  std::mt19937_64 random(1000 + static_cast<int>(mode));
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int planned = 0, refused = 0;
  const int count = random_programs();
  for (int n = 0; n < count; ++n) {
    exmo::Program program = base_program(mode);
    auto& ptp2 = program.ptp2();
    ptp2.space = unit(random) < 0.5 ? exmo::Space::Cylinders : exmo::Space::Joints;
    const int nodes = 2 + static_cast<int>(unit(random) * 3);
    ptp2.points.clear();
    for (int k = 0; k < nodes; ++k) {
      const Vec3 f(unit(random), unit(random), unit(random));
      const Vec3 low =
          ptp2.space == exmo::Space::Cylinders ? machine.min_lengths() : kinematics.min_joints();
      const Vec3 high =
          ptp2.space == exmo::Space::Cylinders ? machine.max_lengths() : kinematics.max_joints();
      ptp2.points.push_back(low + (high - low).cwiseProduct(f));
    }
    const double pick = unit(random);
    ptp2.interpolation = pick < 0.4   ? exmo::Interpolation::Linear
                         : pick < 0.7 ? exmo::Interpolation::Blend
                                      : exmo::Interpolation::Cubic;
    program.limits.pump_flow_m3s = machine.hydraulics.pump_flow_m3s * (0.3 + 0.7 * unit(random));
    ptp2.timing.grid_points = 200;
    switch (mode) {
      case exmo::TimingMode::Pump:
        ptp2.space = exmo::Space::Cylinders;
        ptp2.interpolation = exmo::Interpolation::Linear;
        ptp2.points.clear();
        for (int k = 0; k < nodes; ++k) {
          ptp2.points.push_back(machine.min_lengths() +
                                (machine.max_lengths() - machine.min_lengths())
                                    .cwiseProduct(Vec3(unit(random), unit(random), unit(random))));
        }
        break;
      case exmo::TimingMode::Proportional:
        ptp2.interpolation = exmo::Interpolation::Cubic;
        ptp2.timing.total_time = 1.0 + 30.0 * unit(random);
        break;
      case exmo::TimingMode::Conventional:
        // At rest at the ends, and at the corners of a linear path (kept sharp); moving through
        // the nodes of a smooth one (blends as wide as `blend`, not narrowed to a tolerance).
        ptp2.node_tolerance = ptp2.interpolation == exmo::Interpolation::Linear ? 0.0 : 1.0;
        ptp2.timing.total_time = 2.0 + 30.0 * unit(random);
        ptp2.timing.node_speeds.assign(nodes, 0.0);
        for (int k = 1; k + 1 < nodes; ++k) {
          if (ptp2.interpolation != exmo::Interpolation::Linear) {
            ptp2.timing.node_speeds[k] = 0.05 * unit(random);
          }
        }
        if (nodes == 2) ptp2.timing.node_speeds = {0.0, 0.05};
        break;
      case exmo::TimingMode::CylinderSpeed:
        program.limits.pump_flow_m3s = 0.01;  // the mode is pump-blind; give it a large pump
        break;
      case exmo::TimingMode::Trapezoid:
        if (unit(random) < 0.5) ptp2.timing.total_time = 1.0 + 30.0 * unit(random);
        break;
      default:
        break;
    }
    const std::string what = fmt::format("program {} ({} nodes)", n, nodes);
    try {
      const exmo::Plan plan = exmo::plan(program);
      expect_within_limits(plan.table, machine, exmo::limits_of(program), what);
      if (HasFatalFailure()) return;
      ++planned;
    } catch (const exmo::PlanError& error) {
      ASSERT_FALSE(std::string(error.what()).empty());
      ++refused;
    }
  }
  // Refusals are honest answers (too short a time, a velocity jump), but most programs here are
  // built to be feasible.
  RecordProperty("planned", planned);
  RecordProperty("refused", refused);
  const double share = static_cast<double>(planned) / count;
  if (mode == exmo::TimingMode::Conventional) {
    EXPECT_GT(share, 0.2) << "planned " << planned << ", refused " << refused;
  } else {
    EXPECT_GT(share, 0.5) << "planned " << planned << ", refused " << refused;
  }
}

INSTANTIATE_TEST_SUITE_P(EveryTimingMode, RandomPrograms,
                         ::testing::Values(exmo::TimingMode::Proportional,
                                           exmo::TimingMode::Conventional,
                                           exmo::TimingMode::Trapezoid,
                                           exmo::TimingMode::CylinderSpeed, exmo::TimingMode::Pump,
                                           exmo::TimingMode::TimeOptimal),
                         [](const auto& info) { return std::string(exmo::name(info.param)); });

}  // namespace

namespace {

TEST(Plan, EveryExamplePlansAValidTableWhoseToolPoseIsItsKinematics) {
  int examples = 0;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(EXMO_SOURCE_DIR) + "/examples")) {
    if (entry.path().extension() != ".yaml") continue;
    ++examples;
    const auto program = exmo::load_program(entry.path());
    const auto plan = exmo::plan(program);
    const std::string name = entry.path().filename().string();
    EXPECT_NO_THROW(exmo::validate(plan.table, program.machine, exmo::limits_of(program))) << name;
    const exmo::Kinematics kinematics(program.machine);
    for (const auto& row : plan.table.rows) {
      const exmo::ToolPose pose = kinematics.tool_from_joints(row.joints);
      ASSERT_NEAR(row.tool.x, pose.x, 1e-9) << name << " t = " << row.t;
      ASSERT_NEAR(row.tool.y, pose.y, 1e-9) << name << " t = " << row.t;
      exmo::Vec3 lengths;
      ASSERT_TRUE(kinematics.cylinders_from_joints(row.joints, lengths).ok()) << name;
      ASSERT_LT((lengths - row.cylinders).cwiseAbs().maxCoeff(), 1e-9) << name << " t = " << row.t;
    }
  }
  EXPECT_GE(examples, 7);
}

}  // namespace
