// The command-line contract of README.md ("Command line"), run against the built binary.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_run.hpp"

namespace {

using exmo::testing::CliRun;
CliRun exmo_cli(const std::string& arguments) { return exmo::testing::run_cli(arguments); }

TEST(Cli, FkJsonHasTheContractKeys) {
  const CliRun run = exmo_cli("fk --machine exact --cylinders 1.2,1.2,1.2 --json");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto out = nlohmann::json::parse(run.out);
  EXPECT_NEAR(out["joints"][0].get<double>(), 0.571757665, 1e-8);
  EXPECT_NEAR(out["tip"][0].get<double>(), 2.207879386, 1e-8);
  EXPECT_NEAR(out["tip"][1].get<double>(), 0.127089697, 1e-8);
  EXPECT_NEAR(out["bucket_angle"].get<double>(), -2.340554838, 1e-8);
  EXPECT_NEAR(out["cylinders"][2].get<double>(), 1.2, 1e-12);
}

TEST(Cli, FkFromJointsAndIkWithUnitsRoundTrip) {
  const CliRun fk = exmo_cli("fk --joints \"0.5 rad,-70 deg,-1.2\" --json");
  ASSERT_EQ(fk.exit_code, 0) << fk.err;
  const auto pose = nlohmann::json::parse(fk.out);
  const double x_mm = pose["tip"][0].get<double>() * 1000,
               y_mm = pose["tip"][1].get<double>() * 1000;
  const CliRun ik = exmo_cli("ik --machine exact --tip \"" + std::to_string(x_mm) + " mm," +
                             std::to_string(y_mm) + " mm\" --bucket-angle " +
                             std::to_string(pose["bucket_angle"].get<double>()) + " --json");
  ASSERT_EQ(ik.exit_code, 0) << ik.err;
  const auto solved = nlohmann::json::parse(ik.out);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(solved["cylinders"][i].get<double>(), pose["cylinders"][i].get<double>(), 1e-5);
  }
}

TEST(Cli, TextOutputIsReadable) {
  const CliRun run = exmo_cli("fk --cylinders 1.2,1.2,1.2");
  ASSERT_EQ(run.exit_code, 0);
  EXPECT_NE(run.out.find("tip          x 2.207879386 m   y 0.127089697 m"), std::string::npos)
      << run.out;
}

TEST(Cli, UnreachablePoseExitsTwoNamingTheArgumentAndTheReach) {
  const CliRun run = exmo_cli("ik --tip 5,0 --bucket-angle 0");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_TRUE(run.out.empty());
  EXPECT_EQ(run.err,
            "exmo: --tip 5,0 --bucket-angle 0: out of reach: the bucket pin would be 4.433000 m "
            "from the boom foot, and boom and arm reach only [1.000000, 3.100000] m\n");
}

TEST(Cli, AFolderGivenAsTheProgramIsNamedAsOne) {
  const CliRun run = exmo_cli("plan " + std::string(EXMO_SOURCE_DIR) + "/examples --out " +
                              testing::TempDir() + "exmo_cli_folder_program");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(run.err,
            "exmo: " + std::string(EXMO_SOURCE_DIR) + "/examples: is a folder, not a file\n");
}

// Numbers from a drawing, in mm or degrees, typed bare: out of reach as m or rad, so the message
// says what they would be in reach as.
TEST(Cli, ValuesOutOfReachAsSiButNotInMmOrDegreesGetAHint) {
  CliRun run = exmo_cli("fk --joints 30,-70,-60");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(run.err,
            "exmo: --joints: boom joint angle 30.000000 rad is outside [-0.473748, 1.092276] rad, "
            "the range its cylinder's stroke allows; did you mean \"30 deg,-70 deg,-60 deg\"? A "
            "bare number is in rad\n");
  run = exmo_cli("fk --cylinders 1200,1200,1200");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("; did you mean \"1200 mm,1200 mm,1200 mm\"? A bare number is in m\n"),
            std::string::npos)
      << run.err;
  run = exmo_cli("ik --tip 2650,-300 --bucket-angle -2");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("; did you mean \"2650 mm,-300 mm\"? A bare number is in m\n"),
            std::string::npos)
      << run.err;
  // A value out of reach in any unit gets no hint (the test above: --tip 5,0).
  run = exmo_cli("fk --joints 1.5,-1.2,-1.0");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(run.err.find("did you mean"), std::string::npos) << run.err;
}

TEST(Cli, CylinderOutsideStrokeExitsTwo) {
  const CliRun run = exmo_cli("fk --cylinders 1.2,1.2,2.0");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(run.err,
            "exmo: --cylinders: bucket cylinder would be 2.000000 m, outside its stroke "
            "[0.840000, 1.260000] m\n");
}

TEST(Cli, MalformedArgumentsExitTwo) {
  CliRun run = exmo_cli("fk --cylinders 1.2,abc,1.2");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--cylinders: 'abc' is not a length"), std::string::npos) << run.err;
  run = exmo_cli("fk --cylinders 1.2,1.2");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--cylinders: expected 3 comma-separated values, got 2"),
            std::string::npos);
  run = exmo_cli("ik --tip 2,0");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("--bucket-angle is required"), std::string::npos) << run.err;
  run = exmo_cli("fk --machine bagger --cylinders 1,1,1");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_NE(run.err.find("unknown machine 'bagger'"), std::string::npos) << run.err;
}

TEST(Cli, MachineListAndShow) {
  CliRun run = exmo_cli("machine list --json");
  ASSERT_EQ(run.exit_code, 0);
  const auto names = nlohmann::json::parse(run.out);
  EXPECT_NE(std::find(names.begin(), names.end(), "exact"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "mid20t"), names.end());
  run = exmo_cli("machine show exact --json");
  ASSERT_EQ(run.exit_code, 0);
  const auto machine = nlohmann::json::parse(run.out);
  EXPECT_EQ(machine["name"], "eXact arm");
  EXPECT_NEAR(machine["joints"]["boom"]["max"].get<double>(), 1.0923, 1e-4);
  EXPECT_GT(machine["reach"]["max_reach"].get<double>(), 3.5);
  EXPECT_LT(machine["bucket_angle"]["min"].get<double>(),
            machine["bucket_angle"]["max"].get<double>());
  run = exmo_cli("machine show mid20t");
  ASSERT_EQ(run.exit_code, 0);
  EXPECT_NE(run.out.find("reach: 9.6"), std::string::npos) << run.out;
}

}  // namespace

namespace {

TEST(Cli, PlanWritesValidTablesForEveryTimingMode) {
  // The nodes of examples/ptp2-fig4.yaml, timed by each mode in turn.
  const std::string points =
      "points: [[1.089781, 1.194685, 1.052883], [1.097086, 1.234809, 1.060871],"
      " [1.100724, 1.271997, 1.068652], [1.100837, 1.306929, 1.075531],"
      " [1.097309, 1.340008, 1.081019], [1.089811, 1.371385, 1.084743]]\n";
  const std::vector<std::pair<std::string, std::string>> modes{
      {"proportional", "interpolation: cubic\ntiming: {mode: proportional, total_time: 8 s}\n"},
      {"conventional",
       "interpolation: cubic\ntiming: {mode: conventional, total_time: 8 s, speeds: [0, 0.02, "
       "0.02, 0.02, 0.02, 0]}\n"},
      {"trapezoid", "timing: {mode: trapezoid}\n"},
      // cylinder_speed does not look at the pump: slow the arm so that the pump keeps up.
      {"cylinder_speed", "timing: {mode: cylinder_speed}\nlimits: {max_speed: {arm: 0.15}}\n"},
      {"pump", "timing: {mode: pump}\n"},
      {"time_optimal", "interpolation: blend\ntiming: {mode: time_optimal}\n"}};
  for (const auto& [mode, timing] : modes) {
    const std::string directory = testing::TempDir() + "exmo_cli_mode_" + mode;
    const std::string program = directory + ".yaml";
    std::ofstream(program) << "machine: exact\nmethod: ptp2\n" << points << timing;
    const CliRun run = exmo_cli("plan " + program + " --out " + directory + " --json");
    ASSERT_EQ(run.exit_code, 0) << mode << ": " << run.err;
    const auto summary = nlohmann::json::parse(run.out);
    EXPECT_EQ(summary["timing"], mode);
    EXPECT_GT(summary["duration"].get<double>(), 0.5) << mode;
    std::ifstream csv(directory + "/setpoints.csv");
    std::string header;
    std::getline(csv, header);
    EXPECT_EQ(header.rfind("t,boom,arm,bucket,", 0), 0u) << mode;
  }
}

TEST(Cli, PlanErrorsExitTwoWithTheLine) {
  const std::string program = testing::TempDir() + "exmo_cli_bad_program.yaml";
  std::ofstream(program) << "machine: exact\nmethod: ptp2\npoints: [[1.0, 1.2, 1.0], [1.2, 1.6, "
                            "1.1]]\ntiming: {mode: time_optimal}\n";
  const CliRun run = exmo_cli("plan " + program + " --out " + testing::TempDir() + "exmo_bad");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(run.err, "exmo: " + program +
                         ":3: points[1]: nodal point 1: arm cylinder would be 1.600000 m, outside "
                         "its stroke [1.046000, 1.556000] m\n");
}

}  // namespace

namespace {

TEST(Cli, AnOutDirectoryThatCannotBeMadeIsBadInput) {
  const CliRun run = exmo_cli("plan " + std::string(EXMO_SOURCE_DIR) +
                              "/examples/ptp2-fig4.yaml --out /proc/exmo-cannot-be-here");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(run.err.rfind("exmo: --out /proc/exmo-cannot-be-here: ", 0), 0u) << run.err;
}

}  // namespace

namespace {

TEST(Cli, SimulateWritesTrackingMetricsAndTheReport) {
  const std::string directory = testing::TempDir() + "exmo_cli_simulate";
  const CliRun run =
      exmo_cli("simulate " + std::string(EXMO_SOURCE_DIR) + "/examples/ptp2-fig4.yaml --out " +
               directory + " --fault \"{kind: estop, at: 1 s}\" --json");
  // A run that ended in a stop exits 3, with its files written.
  ASSERT_EQ(run.exit_code, 3) << run.err;
  const auto metrics = nlohmann::json::parse(run.out);
  EXPECT_TRUE(metrics["stopped"].get<bool>());
  ASSERT_FALSE(metrics["events"].empty());
  EXPECT_EQ(metrics["events"][0]["kind"], "fault");
  EXPECT_EQ(metrics["events"][1]["kind"], "estop");
  EXPECT_DOUBLE_EQ(metrics["events"][1]["time"].get<double>(), 1.0);
  std::ifstream csv(directory + "/tracking.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header.rfind("t,boom_set,arm_set,bucket_set,boom,arm,bucket,boom_u,arm_u,bucket_u,", 0),
            0u);
  for (const char* file : {"/metrics.json", "/setpoints.csv", "/summary.json", "/report.html"}) {
    EXPECT_TRUE(std::ifstream(directory + file).good()) << file;
  }
}

TEST(Cli, SimulateSaysItStoppedAndANominalRunExitsZero) {
  const std::string program = std::string(EXMO_SOURCE_DIR) + "/examples/ptp2-fig4.yaml";
  const std::string directory = testing::TempDir() + "exmo_cli_simulate_stop";
  const CliRun stopped = exmo_cli("simulate " + program + " --out " + directory +
                                  " --fault \"{kind: sensor_freeze, drive: arm, at: 0.5 s}\"");
  EXPECT_EQ(stopped.exit_code, 3) << stopped.err;
  // The first line says it, with the time and the cause, so that a stop cannot be missed.
  const std::string first_line = stopped.out.substr(0, stopped.out.find('\n'));
  EXPECT_EQ(first_line.rfind("ptp2 on eXact arm: STOPPED at ", 0), 0u) << first_line;
  EXPECT_NE(first_line.find(" s planned, controlled stop (stale_sensor); set points from"),
            std::string::npos)
      << first_line;
  EXPECT_NE(stopped.out.find("  STOPPED at"), std::string::npos) << stopped.out;
  EXPECT_TRUE(std::ifstream(directory + "/tracking.csv").good());
  const CliRun nominal = exmo_cli("simulate " + program + " --out " + directory + " --json");
  EXPECT_EQ(nominal.exit_code, 0) << nominal.err;
  EXPECT_FALSE(nlohmann::json::parse(nominal.out)["stopped"].get<bool>());
  const CliRun pi = exmo_cli("simulate " + program + " --out " + directory +
                             " --controller pi --no-time-scaling --json");
  EXPECT_EQ(pi.exit_code, 0) << pi.err;
  const CliRun bad = exmo_cli("simulate " + program + " --out " + directory + " --controller pid");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("--controller"), std::string::npos) << bad.err;
}

// Events that repeat through a long run are summed up in one line each; metrics.json keeps them.
TEST(Cli, SimulateSumsUpRepeatedEvents) {
  const std::string program = std::string(EXMO_SOURCE_DIR) + "/examples/cycle-trench.yaml";
  const std::string directory = testing::TempDir() + "exmo_cli_simulate_events";
  const CliRun run = exmo_cli("simulate " + program + " --out " + directory);
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const auto lines_with = [&](const std::string& text) {
    std::size_t count = 0;
    for (std::size_t at = run.out.find(text); at != std::string::npos;
         at = run.out.find(text, at + 1)) {
      ++count;
    }
    return count;
  };
  EXPECT_EQ(lines_with("  flow_sharing: "), 1u) << run.out;
  EXPECT_EQ(lines_with("  time_scaling: "), 1u) << run.out;
  EXPECT_NE(run.out.find("times, the last at "), std::string::npos) << run.out;
  EXPECT_EQ(run.out.find("losing 0.00 s"), std::string::npos) << run.out;
  std::ifstream metrics_file(directory + "/metrics.json");
  const auto metrics = nlohmann::json::parse(metrics_file);
  std::size_t sharing = 0;
  for (const auto& event : metrics["events"]) sharing += event["kind"] == "flow_sharing";
  EXPECT_GT(sharing, 3u);
}

TEST(Cli, SimulateThatEndsShortOfItsLastSetPointExitsThreeNamingTheDrive) {
  const std::string directory = testing::TempDir() + "exmo_cli_simulate_short";
  const std::string program = directory + ".yaml";
  {
    std::ifstream example(std::string(EXMO_SOURCE_DIR) + "/examples/ptp2-fig4.yaml");
    std::ofstream out(program);
    out << example.rdbuf() << "simulation: {settle_time: 0.1 s, controller: pi}\n";
  }
  const CliRun run = exmo_cli("simulate " + program + " --out " + directory);
  EXPECT_EQ(run.exit_code, 3) << run.err;
  EXPECT_NE(run.out.find("not_reached: the run did not reach its end: the arm cylinder ended "),
            std::string::npos)
      << run.out;
  EXPECT_NE(run.out.find("  NOT REACHED: the arm cylinder ended "), std::string::npos) << run.out;
  EXPECT_NE(run.out.find(" mm from its last set point, more than 10.0 mm: the run did not "
                         "complete (exit code 3)\n"),
            std::string::npos)
      << run.out;
  std::ifstream file(directory + "/metrics.json");
  const auto metrics = nlohmann::json::parse(file);
  EXPECT_FALSE(metrics["stopped"].get<bool>());
  EXPECT_EQ(metrics["missed_end"]["drive"], "arm");
  EXPECT_GT(metrics["missed_end"]["distance"].get<double>(), 0.01);
  EXPECT_DOUBLE_EQ(metrics["missed_end"]["limit"].get<double>(), 0.01);
  EXPECT_DOUBLE_EQ(metrics["missed_end"]["distance"].get<double>(),
                   std::abs(metrics["final_error"]["arm"].get<double>()));
}

TEST(Cli, SimulateBadFaultExitsTwoNamingIt) {
  const CliRun run = exmo_cli("simulate " + std::string(EXMO_SOURCE_DIR) +
                              "/examples/ptp2-fig4.yaml --out " + testing::TempDir() +
                              "exmo_cli_bad_fault --fault \"{kind: valve_stuck, drive: bucket}\"");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_EQ(run.err, "exmo: --fault:1: fault.at: missing required key\n");
}

TEST(Cli, TeachRecordsADigCycleThatSimulates) {
  const std::string directory = testing::TempDir() + "exmo_cli_teach";
  std::filesystem::remove_all(directory);  // a folder left by an earlier exmo, without the marker
  const CliRun teach = exmo_cli("teach --machine exact --dig-cycle --out " + directory);
  ASSERT_EQ(teach.exit_code, 0) << teach.err;
  EXPECT_NE(teach.out.find("recording.csv"), std::string::npos);
  const CliRun simulate =
      exmo_cli("simulate " + directory + "/teach-in.yaml --out " + directory + "/sim --json");
  ASSERT_EQ(simulate.exit_code, 0) << simulate.err;
  const auto metrics = nlohmann::json::parse(simulate.out);
  EXPECT_TRUE(metrics["stop_time"].is_null());
  EXPECT_LT(metrics["max_error"]["arm"].get<double>(), 0.03);

  const CliRun both = exmo_cli("teach --dig-cycle --levers x.csv --out " + directory);
  EXPECT_EQ(both.exit_code, 2);
  EXPECT_EQ(both.err, "exmo: teach: give exactly one of --levers FILE.csv or --dig-cycle\n");
}

}  // namespace
