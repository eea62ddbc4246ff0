// The command line as a newcomer first meets it (issue 17): `exmo --version`, a bare `exmo` and
// `exmo help` listing the subcommands, and units typed as people write them.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.hpp"

namespace {

using exmo::testing::run_cli;

TEST(CliHelp, VersionIsTheProjectVersion) {
  const auto run = run_cli("--version");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  EXPECT_EQ(run.out, "exmo " EXMO_VERSION "\n");
}

//! The lines of the Subcommands section: "  name  description".
std::vector<std::string> subcommand_lines(const std::string& help) {
  std::vector<std::string> lines;
  std::istringstream in(help.substr(help.find("Subcommands:")));
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line) && !line.empty()) lines.push_back(line);
  return lines;
}

TEST(CliHelp, BareExmoAndHelpListEverySubcommandOnOneLine) {
  const auto bare = run_cli("");
  const auto help = run_cli("help");
  ASSERT_EQ(bare.exit_code, 0) << bare.err;
  ASSERT_EQ(help.exit_code, 0) << help.err;
  EXPECT_EQ(bare.out, help.out);
  EXPECT_EQ(bare.out.find("A subcommand is required"), std::string::npos);
  const auto lines = subcommand_lines(help.out);
  for (const char* name :
       {"fk", "ik", "machine", "plan", "simulate", "teach", "serve", "site", "help"}) {
    const auto found = std::find_if(lines.begin(), lines.end(), [&](const std::string& line) {
      std::istringstream words(line);
      std::string first, second;
      words >> first >> second;
      return first == name && !second.empty();  // the name, then its description
    });
    EXPECT_NE(found, lines.end()) << name << " is not listed with a description:\n" << help.out;
  }
  EXPECT_EQ(lines.size(), 9u) << help.out;
}

TEST(CliHelp, HelpOnASubcommandDescribesItAndAnUnknownOneIsNamed) {
  const auto plan = run_cli("help plan");
  EXPECT_EQ(plan.exit_code, 0) << plan.err;
  EXPECT_NE(plan.out.find("--out"), std::string::npos) << plan.out;
  EXPECT_NE(plan.out.find("Usage: exmo plan"), std::string::npos) << plan.out;
  const auto unknown = run_cli("help plna");
  EXPECT_EQ(unknown.exit_code, 2);
  EXPECT_EQ(unknown.err, "exmo: help plna: no such subcommand (exmo help lists them)\n");
}

TEST(CliHelp, UnitsAreReadAsPeopleWriteThem) {
  // An angle in °, the same pose as in rad.
  const auto degrees = run_cli("fk --machine exact --joints \"0.5 rad,-70°,-1.2\" --json");
  const auto radians =
      run_cli("fk --machine exact --joints \"0.5,-1.2217304763960306,-1.2\" --json");
  ASSERT_EQ(degrees.exit_code, 0) << degrees.err;
  ASSERT_EQ(radians.exit_code, 0) << radians.err;
  EXPECT_EQ(nlohmann::json::parse(degrees.out)["tip"], nlohmann::json::parse(radians.out)["tip"]);

  // A pump limit in L/min and accelerations in m/s² and m/s^2, in a program file: the plan is
  // the one of the same limits in SI.
  const auto dir =
      std::filesystem::temp_directory_path() /
      ("exmo-units-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()));
  std::filesystem::create_directories(dir);
  const std::string program =
      "machine: exact\nmethod: ptp2\nspace: cylinders\n"
      "points: [[1.089781, 1.194685, 1.052883], [1.089811, 1.371385, 1.084743]]\n"
      "timing: {mode: time_optimal}\n";
  std::ofstream(dir / "spelled.yaml")
      << program
      << "limits: {pump_flow: 30 L/min, max_acceleration: {boom: 0.2 m/s², arm: 0.2 m/s^2, "
         "bucket: 200 mm/s²}, max_speed: {boom: 80 mm/s, arm: 0.08 m/s, bucket: 0.08}}\n";
  std::ofstream(dir / "si.yaml") << program
                                 << "limits: {pump_flow: 0.0005, max_acceleration: {boom: 0.2, "
                                    "arm: 0.2, bucket: 0.2}, max_speed: {boom: 0.08, arm: 0.08, "
                                    "bucket: 0.08}}\n";
  for (const char* name : {"spelled", "si"}) {
    const auto run = run_cli("plan " + (dir / (std::string(name) + ".yaml")).string() + " --out " +
                             (dir / name).string());
    ASSERT_EQ(run.exit_code, 0) << name << ": " << run.err;
  }
  const auto summary = [&](const char* name) {
    return nlohmann::json::parse(std::ifstream(dir / name / "summary.json"));
  };
  const nlohmann::json spelled = summary("spelled")["limits"], si = summary("si")["limits"];
  EXPECT_NEAR(spelled["pump_flow"].get<double>(), si["pump_flow"].get<double>(), 1e-15);
  for (const char* drive : {"boom", "arm", "bucket"}) {
    for (const char* limit : {"max_speed", "max_acceleration"}) {
      EXPECT_NEAR(spelled[limit][drive].get<double>(), si[limit][drive].get<double>(), 1e-15)
          << limit << " " << drive;
    }
  }
  EXPECT_NEAR(summary("spelled")["duration"].get<double>(), summary("si")["duration"].get<double>(),
              1e-9);
  std::filesystem::remove_all(dir);
}

}  // namespace
