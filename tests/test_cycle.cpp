// Work cycles (the paper's section 2): pass depths from depth and depth_per_pass, passes on the
// design line, durations as the sum of the parts, travel at rest, the examples, every
// bad-input error, and random cycles valid or refused with a message.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "exmo/exmo.hpp"

namespace {

const std::string header = "machine: exact\nmethod: cycle\n";

//! A trench of depth 0.3 m in passes of 0.15 m from x = 2.2 to 1.6 m, the rest as given.
std::string trench(const std::string& extra = "") {
  return header +
         "kind: trench\ndepth: 0.3\ndepth_per_pass: 0.15\nfrom_x: 2.2\nto_x: 1.6\nspeed: 0.15\n"
         "cutting_angle: 0.3\ncutting_angle_range: [0.0, 1.2]\n" +
         extra;
}

exmo::Program parse(const std::string& text) {
  return exmo::parse_program(text, EXMO_SOURCE_DIR, "c.yaml");
}

std::string load_error(const std::string& text) {
  try {
    parse(text);
  } catch (const exmo::ProgramError& error) {
    return error.what();
  }
  return "(no error)";
}

exmo::Program example(const std::string& name) {
  return exmo::load_program(std::string(EXMO_SOURCE_DIR) + "/examples/" + name);
}

std::vector<exmo::CyclePart> parts_of(const exmo::CyclePlan& plan, exmo::CyclePartKind kind) {
  std::vector<exmo::CyclePart> parts;
  for (const auto& part : plan.parts) {
    if (part.kind == kind) parts.push_back(part);
  }
  return parts;
}

std::size_t row_at(const exmo::SetPointTable& table, double t) {
  return static_cast<std::size_t>(std::lround(t / table.sample_time));
}

TEST(Cycle, PassDepthsComeFromDepthAndDepthPerPass) {
  exmo::CycleProgram cycle;
  cycle.depth = 0.5;
  cycle.depth_per_pass = 0.15;
  const auto four = exmo::cycle_pass_depths(cycle);
  ASSERT_EQ(four.size(), 4u);
  EXPECT_NEAR(four[0], 0.15, 1e-12);
  EXPECT_NEAR(four[1], 0.30, 1e-12);
  EXPECT_NEAR(four[2], 0.45, 1e-12);
  EXPECT_EQ(four[3], 0.5);
  // 0.5 / 0.1 is 5.000000000000001 in floating point: still 5 passes, the last at 0.5.
  cycle.depth_per_pass = 0.1;
  const auto five = exmo::cycle_pass_depths(cycle);
  ASSERT_EQ(five.size(), 5u);
  EXPECT_EQ(five.back(), 0.5);
  cycle.depth_per_pass = 0.7;
  EXPECT_EQ(exmo::cycle_pass_depths(cycle), std::vector<double>{0.5});
  cycle.depth_per_pass = 0.0;
  EXPECT_THROW(exmo::cycle_pass_depths(cycle), exmo::PlanError);
}

TEST(Cycle, TravelTimeIsRoundedUpToTheSamplingPeriod) {
  exmo::CycleProgram cycle;
  cycle.travel_distance = 1.0;
  cycle.travel_speed = 0.3;  // 3.333… s
  EXPECT_NEAR(exmo::cycle_travel_time(cycle, 0.01), 3.34, 1e-12);
  cycle.travel_speed = 0.5;  // exactly 2 s, not 2.01
  EXPECT_NEAR(exmo::cycle_travel_time(cycle, 0.01), 2.0, 1e-12);
}

TEST(Cycle, TrenchExampleIsThePassesMovesAndTravelsInOrder) {
  const exmo::Program program = example("cycle-trench.yaml");
  const exmo::CyclePlan cycle = exmo::plan_cycle_parts(program);
  const exmo::SetPointTable& table = cycle.plan.table;
  EXPECT_NO_THROW(exmo::validate(table, program.machine, exmo::limits_of(program)));
  EXPECT_EQ(cycle.plan.summary.method, "cycle");

  // 3 stations of 4 passes at 0.15, 0.30, 0.45, 0.50 m; 2 travels of 1 m at 0.5 m/s = 2 s.
  const auto passes = parts_of(cycle, exmo::CyclePartKind::Pass);
  const auto travels = parts_of(cycle, exmo::CyclePartKind::Travel);
  ASSERT_EQ(passes.size(), 12u);
  ASSERT_EQ(travels.size(), 2u);
  const std::vector<double> depths{0.15, 0.30, 0.45, 0.50};
  const double ground = program.machine.ground_y;
  for (std::size_t k = 0; k < passes.size(); ++k) {
    EXPECT_EQ(passes[k].station, static_cast<int>(k / 4) + 1);
    EXPECT_EQ(passes[k].pass, static_cast<int>(k % 4) + 1);
    EXPECT_NEAR(passes[k].depth, depths[k % 4], 1e-12);
    // Every row of a pass is on its level line, from x = 2.6 to 1.6 m.
    const std::size_t first = row_at(table, passes[k].start_time);
    const std::size_t last = row_at(table, passes[k].end_time);
    EXPECT_NEAR(table.rows[first].tool.x, 2.6, 1e-9);
    EXPECT_NEAR(table.rows[last].tool.x, 1.6, 1e-9);
    for (std::size_t i = first; i <= last; ++i) {
      ASSERT_NEAR(table.rows[i].tool.y, ground - depths[k % 4], 1e-9) << k << " " << i;
    }
  }
  // A pass takes what the same CPC cut takes alone.
  exmo::Program alone = program;
  alone.method = exmo::CpcProgram{};
  alone.cpc() = program.cycle().cut;
  alone.cpc().path = exmo::cycle_pass_path(program.cycle(), ground, 0.3);
  EXPECT_NEAR(passes[1].duration(), exmo::plan(alone).summary.duration, 1e-9);
  // The parts tile the table: each starts where the last ended, and they sum to its duration.
  double sum = 0.0, end = 0.0;
  for (const auto& part : cycle.parts) {
    EXPECT_NEAR(part.start_time, end, 1e-9);
    EXPECT_GT(part.duration(), 0.0);
    sum += part.duration();
    end = part.end_time;
  }
  EXPECT_NEAR(sum, table.duration(), 1e-9);
  EXPECT_NEAR(cycle.plan.summary.duration, table.duration(), 1e-12);
  // Travel: 2 s at rest, the set points held, t uniform; the summary says so.
  for (const auto& travel : travels) {
    EXPECT_NEAR(travel.duration(), 2.0, 1e-9);
    const std::size_t first = row_at(table, travel.start_time);
    const std::size_t last = row_at(table, travel.end_time);
    EXPECT_EQ(last - first, 200u);
    for (std::size_t i = first; i <= last; ++i) {
      ASSERT_EQ(table.rows[i].cylinders, table.rows[first].cylinders);
      ASSERT_LT(table.rows[i].cylinder_rates.norm(), 1e-12);
      ASSERT_NEAR(table.rows[i].t, i * 0.01, 1e-9);
    }
    // Held with the bucket lifted out: 0.2 m over the ground.
    EXPECT_NEAR(table.rows[first].tool.y, ground + 0.2, 1e-9);
  }
  int travel_lines = 0;
  for (const auto& note : cycle.plan.summary.notes) {
    travel_lines += note.find(
                        "the machine moves 1.000 m back at 0.500 m/s; the fixture rests "
                        "at its set points for 2.00 s") != std::string::npos;
  }
  EXPECT_EQ(travel_lines, 2);
  // The stations cut the same passes in the machine frame: station 3's first pass is station
  // 1's, row by row.
  const std::size_t one = row_at(table, passes[0].start_time);
  const std::size_t three = row_at(table, passes[8].start_time);
  for (std::size_t i = 0; i <= row_at(table, passes[0].end_time) - one; ++i) {
    ASSERT_EQ(table.rows[one + i].cylinders, table.rows[three + i].cylinders);
  }
  // Nothing of a move between cuts runs below the bottom dug so far.
  for (const auto& warning : cycle.plan.summary.warnings) {
    EXPECT_EQ(warning.find("below the bottom"), std::string::npos) << warning;
  }
}

TEST(Cycle, SlopeExampleCutsTheFaceShiftedDownByEachPassDepth) {
  const exmo::Program program = example("cycle-slope.yaml");
  EXPECT_NEAR(program.cycle().grade, -std::atan(1.0 / 3.0), 1e-12);
  const exmo::CyclePlan cycle = exmo::plan_cycle_parts(program);
  const exmo::SetPointTable& table = cycle.plan.table;
  EXPECT_NO_THROW(exmo::validate(table, program.machine, exmo::limits_of(program)));
  const auto passes = parts_of(cycle, exmo::CyclePartKind::Pass);
  ASSERT_EQ(passes.size(), 6u);
  ASSERT_EQ(parts_of(cycle, exmo::CyclePartKind::Travel).size(), 1u);
  EXPECT_NEAR(parts_of(cycle, exmo::CyclePartKind::Travel)[0].duration(), 3.0, 1e-9);
  const double ground = program.machine.ground_y;
  for (std::size_t k = 0; k < passes.size(); ++k) {
    const double depth = 0.1 * (k % 3 + 1);
    EXPECT_NEAR(passes[k].depth, depth, 1e-12);
    const std::size_t first = row_at(table, passes[k].start_time);
    const std::size_t last = row_at(table, passes[k].end_time);
    // The face meets the ground at to_x = 1.5 m and falls 1 in 3 away from the machine.
    EXPECT_NEAR(table.rows[first].tool.x, 2.3, 1e-9);
    EXPECT_NEAR(table.rows[last].tool.x, 1.5, 1e-9);
    EXPECT_NEAR(table.rows[last].tool.y, ground - depth, 1e-9);
    for (std::size_t i = first; i <= last; ++i) {
      const double face = ground - (table.rows[i].tool.x - 1.5) / 3.0;
      ASSERT_NEAR(table.rows[i].tool.y, face - depth, 1e-9) << k << " " << i;
    }
  }
}

TEST(Cycle, OneStationNeedsNoTravelAndEndsWithTheBucketLiftedOut) {
  const exmo::Program program = parse(trench());
  const exmo::CyclePlan cycle = exmo::plan_cycle_parts(program);
  // Pass 1, move, pass 2, lift out.
  ASSERT_EQ(cycle.parts.size(), 4u);
  EXPECT_EQ(cycle.parts[0].kind, exmo::CyclePartKind::Pass);
  EXPECT_EQ(cycle.parts[1].kind, exmo::CyclePartKind::Move);
  EXPECT_EQ(cycle.parts[1].pass, 2);
  EXPECT_EQ(cycle.parts[3].kind, exmo::CyclePartKind::Move);
  EXPECT_EQ(cycle.parts[3].pass, 0);
  const auto& last = cycle.plan.table.rows.back();
  EXPECT_NEAR(last.tool.x, 1.6, 1e-9);
  EXPECT_NEAR(last.tool.y, program.machine.ground_y + 0.2, 1e-9);
  EXPECT_NO_THROW(exmo::validate(cycle.plan.table, program.machine, exmo::limits_of(program)));
  // Through plan(), as exmo plan runs it.
  EXPECT_NEAR(exmo::plan(program).summary.duration, cycle.plan.table.duration(), 1e-12);
}

TEST(Cycle, GradeIsAnAngleOrARiseToRunRatio) {
  const std::string slope = header +
                            "kind: slope\ndepth: 0.2\ndepth_per_pass: 0.1\nfrom_x: 2.0\nto_x: "
                            "1.5\nspeed: 0.15\ncutting_angle: 0.3\ncutting_angle_range: [0, 1.2]\n";
  EXPECT_NEAR(parse(slope + "grade: \"1:2\"\n").cycle().grade, std::atan(0.5), 1e-12);
  EXPECT_NEAR(parse(slope + "grade: \"-1 : 4\"\n").cycle().grade, -std::atan(0.25), 1e-12);
  EXPECT_NEAR(parse(slope + "grade: 10 deg\n").cycle().grade, 10.0 * std::numbers::pi / 180.0,
              1e-12);
  EXPECT_EQ(load_error(slope + "grade: \"1:0\"\n"),
            "c.yaml:11: grade: expected an angle (\"20 deg\") or a ratio rise:run (\"1:2\", the "
            "run positive), got '1:0'");
  EXPECT_EQ(load_error(slope + "grade: 85 deg\n"),
            "c.yaml:11: grade: 85.00 deg is steeper than 80 deg");
  EXPECT_EQ(load_error(slope),
            "c.yaml:1: grade: missing required key: kind slope needs the "
            "face's grade");
}

TEST(CycleErrors, BadInputsAreNamedWithTheirLimit) {
  EXPECT_EQ(load_error(trench("kind: ditch\n").replace(trench().find("kind: trench\n"), 13, "")),
            "c.yaml:10: kind: expected trench or slope, got 'ditch'");
  std::string text = trench();
  text.replace(text.find("depth_per_pass: 0.15"), 20, "depth_per_pass: 0");
  EXPECT_EQ(load_error(text), "c.yaml:5: depth_per_pass: must be positive, got 0");
  text = trench();
  text.replace(text.find("depth_per_pass: 0.15"), 20, "depth_per_pass: 0.1 mm");
  EXPECT_EQ(load_error(text),
            "c.yaml:5: depth_per_pass: 0.0001 m would cut 0.3 m in more than 1000 passes");
  EXPECT_EQ(load_error(trench("grade: 10 deg\n")),
            "c.yaml:11: grade: a trench's passes are level; give grade with kind: slope");
  text = trench();
  text.replace(text.find("to_x: 1.6"), 9, "to_x: 2.4");
  EXPECT_EQ(load_error(text),
            "c.yaml:7: to_x: 2.4 m must be nearer the machine than from_x 2.2 m: a pass is "
            "dragged towards the machine");
  EXPECT_EQ(load_error(trench("stations: 2\n")),
            "c.yaml:1: travel: missing required key: 2 stations need {distance, speed} of the "
            "machine's travel between them");
  EXPECT_EQ(load_error(trench("travel: {distance: 1, speed: 0.5}\n")),
            "c.yaml:11: travel: with one station the machine never travels; give stations, or "
            "remove travel");
  EXPECT_NE(load_error(trench("stations: 2\ntravel: {distance: 1, speed: 0}\n"))
                .find("travel.speed: must be positive, got 0"),
            std::string::npos);
  EXPECT_NE(load_error(trench("stations: 2\ntravel: {distance: 1, sped: 0.5}\n"))
                .find("travel.sped: unknown key"),
            std::string::npos);
  EXPECT_NE(load_error(trench("passes: 3\n")).find("c.yaml:11: passes: unknown key"),
            std::string::npos);
  EXPECT_NE(load_error(trench("clearance: -0.1\n")).find("clearance: must be positive"),
            std::string::npos);
}

TEST(CycleErrors, APassOutOfReachNamesThePassAndItsDepth) {
  // 1 m below the ground is in reach from x = 2.2 m; 2 m is not.
  std::string text = trench();
  text.replace(text.find("depth: 0.3"), 10, "depth: 2.0");
  text.replace(text.find("depth_per_pass: 0.15"), 20, "depth_per_pass: 1.0");
  EXPECT_EQ(load_error(text),
            "c.yaml:4: depth: pass 2 of 2, 2.000 m below the ground: its start (2.200, -2.957) m "
            "is out of reach at every cutting angle in [0, 1.2] rad");
  // The same pass given past the reader: the planner names it too.
  exmo::Program program = parse(trench());
  program.cycle().depth = 2.0;
  program.cycle().depth_per_pass = 1.0;
  try {
    exmo::plan(program);
    ADD_FAILURE() << "planned a pass out of reach";
  } catch (const exmo::PlanError& error) {
    EXPECT_EQ(
        std::string(error.what()).rfind("cycle: pass 2 of 2, 2.000 m below the ground: cpc:", 0),
        0u)
        << error.what();
  }
}

TEST(CycleErrors, AMoveThatWouldCutBetweenPassesIsReported) {
  // Held only 2 cm over the ground, the straight cylinder move from the machine out to the next
  // station's first pass sags below the ground between the cut's ends.
  const exmo::Program program =
      parse(trench("clearance: 0.02\nstations: 2\ntravel: {distance: 0.6, speed: 0.5}\n"));
  const auto plan = exmo::plan(program);
  bool reported = false;
  for (const auto& warning : plan.summary.warnings) {
    reported |= warning.rfind("the move into pass 1 after travel runs ", 0) == 0 &&
                warning.find("below the bottom dug so far") != std::string::npos;
  }
  EXPECT_TRUE(reported);
}

TEST(CycleRandom, RandomCyclesAreValidOrRefusedWithAMessage) {
  std::mt19937 random(20240611);
  const auto uniform = [&](double low, double high) {
    return std::uniform_real_distribution<double>(low, high)(random);
  };
  int planned = 0, refused = 0;
  for (int trial = 0; trial < 24; ++trial) {
    const bool slope = trial % 3 == 2;
    const double to_x = uniform(1.3, 2.0);
    const double from_x = to_x + uniform(0.2, 1.0);
    std::string text =
        header + fmt::format(
                     "kind: {}\ndepth: {:.3f}\ndepth_per_pass: {:.3f}\nfrom_x: {:.3f}\nto_x: "
                     "{:.3f}\nspeed: {:.3f}\ncutting_angle: 0.3\ncutting_angle_range: [0, 1.2]\n"
                     "stations: 2\ntravel: {{distance: {:.2f}, speed: 0.5}}\n",
                     slope ? "slope" : "trench", uniform(0.05, 0.8), uniform(0.05, 0.4), from_x,
                     to_x, uniform(0.05, 0.3), uniform(0.2, 2.0));
    if (slope) text += fmt::format("grade: {:.1f} deg\n", uniform(-30.0, 30.0));
    try {
      const exmo::Program program = parse(text);
      const exmo::Plan plan = exmo::plan(program);
      EXPECT_NO_THROW(exmo::validate(plan.table, program.machine, exmo::limits_of(program)))
          << text;
      ++planned;
    } catch (const exmo::ProgramError& error) {
      EXPECT_NE(std::string(error.what()).find("c.yaml:"), std::string::npos) << error.what();
      ++refused;
    } catch (const exmo::PlanError& error) {
      EXPECT_EQ(std::string(error.what()).rfind("cycle", 0), 0u) << error.what();
      ++refused;
    }
  }
  std::printf("random cycles: %d planned, %d refused\n", planned, refused);
  EXPECT_GT(planned, 3);
  EXPECT_EQ(planned + refused, 24);
}

}  // namespace
