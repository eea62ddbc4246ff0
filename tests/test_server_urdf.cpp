// `exmo serve`'s /api/fk and /api/ik on a machine imported from URDF (docs/urdf.md): the joints
// given and answered are the URDF's joint positions q, as `exmo fk` and `exmo ik` take and give
// them; on a native machine they stay exmo's angles θ.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_run.hpp"
#include "exmo/exmo.hpp"
#include "exmo/io/urdf.hpp"
#include "served.hpp"

namespace {

using nlohmann::json;

//! tests/data/zx200_like.urdf imported as the preset `zx` of a machines directory of its own,
//! which EXMO_MACHINES_DIR makes visible to the server and to the CLI run from the test.
class ServerUrdfPositions : public ::testing::Test {
 protected:
  void SetUp() override {
    // One directory per test and process: ctest runs them side by side, other builds too.
    directory_ =
        std::filesystem::path(::testing::TempDir()) /
        fmt::format("exmo_server_urdf_{}_{}",
                    ::testing::UnitTest::GetInstance()->current_test_info()->name(), getpid());
    std::filesystem::create_directories(directory_);
    const exmo::Machine machine =
        exmo::import_urdf(std::filesystem::path(EXMO_SOURCE_DIR) / "tests/data/zx200_like.urdf");
    std::ofstream(directory_ / "zx.yaml") << exmo::joint_machine_yaml(machine);
    setenv("EXMO_MACHINES_DIR", directory_.c_str(), 1);
  }
  void TearDown() override {
    unsetenv("EXMO_MACHINES_DIR");
    std::filesystem::remove_all(directory_);
  }

  std::filesystem::path directory_;
};

json post(HttpClient& client, const std::string& path, const json& body, int status) {
  const auto result = client.Post(path, body.dump(), "application/json");
  EXPECT_TRUE(result);
  if (!result) return {};
  EXPECT_EQ(result->status, status) << result->body;
  return json::parse(result->body);
}

json cli_pose(const std::string& arguments) {
  const auto run = exmo::testing::run_cli(arguments + " --json");
  EXPECT_EQ(run.exit_code, 0) << run.err;
  return json::parse(run.out);
}

TEST_F(ServerUrdfPositions, FkTakesAndGivesTheUrdfJointPositionsAsTheCli) {
  const Served served;
  auto client = served.client();
  // What /joint_states shows: boom_joint runs over [-1.137, -0.1] there, so these are q, not θ.
  json pose = post(client, "/api/fk", {{"machine", "zx"}, {"joints", {-0.6, -1.5, 1.0}}}, 200);
  EXPECT_EQ(pose["joint_values"], "urdf");
  EXPECT_EQ(pose["joint_names"], json({"boom_joint", "arm_joint", "bucket_joint"}));
  EXPECT_NEAR(pose["joints"][0].get<double>(), -0.6, 1e-15);
  EXPECT_NEAR(pose["joints"][1].get<double>(), -1.5, 1e-15);
  EXPECT_NEAR(pose["joints"][2].get<double>(), 1.0, 1e-15);
  // The fixture is drawn at the same pose: its tip is the answer's, five decimals as drawn.
  EXPECT_NEAR(pose["fixture"]["tip"][0].get<double>(), pose["tip"][0].get<double>(), 1e-5);
  EXPECT_NEAR(pose["fixture"]["tip"][1].get<double>(), pose["tip"][1].get<double>(), 1e-5);
  pose.erase("fixture");
  EXPECT_EQ(pose, cli_pose("fk --machine zx --joints -0.6,-1.5,1.0"));
}

TEST_F(ServerUrdfPositions, IkGivesTheUrdfJointPositionsBack) {
  const Served served;
  auto client = served.client();
  const json forward =
      post(client, "/api/fk", {{"machine", "zx"}, {"joints", {-0.6, -1.5, 1.0}}}, 200);
  json pose = post(
      client, "/api/ik",
      {{"machine", "zx"}, {"tip", forward["tip"]}, {"bucket_angle", forward["bucket_angle"]}}, 200);
  EXPECT_EQ(pose["joint_values"], "urdf");
  EXPECT_EQ(pose["joint_names"], forward["joint_names"]);
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(pose["joints"][i].get<double>(), forward["joints"][i].get<double>(), 1e-9) << i;
  }
  EXPECT_NEAR(pose["fixture"]["tip"][0].get<double>(), forward["tip"][0].get<double>(), 1e-5);
  EXPECT_NEAR(pose["fixture"]["tip"][1].get<double>(), forward["tip"][1].get<double>(), 1e-5);
}

TEST_F(ServerUrdfPositions, FkRefusesJointPositionsOutsideTheUrdfLimitsByName) {
  const Served served;
  auto client = served.client();
  // boom_joint runs over [-1.137, -0.1] in the URDF.
  const json answer =
      post(client, "/api/fk", {{"machine", "zx"}, {"joints", {0.05, -1.5, 1.0}}}, 422);
  const auto cli = exmo::testing::run_cli("fk --machine zx --joints 0.05,-1.5,1.0");
  EXPECT_EQ(cli.err,
            "exmo: --joints: boom_joint 0.05 rad is outside its limits [-1.137, -0.1] rad\n");
  EXPECT_EQ(answer["error"]["message"],
            "joints: boom_joint 0.05 rad is outside its limits [-1.137, -0.1] rad");
  EXPECT_EQ(answer["error"]["key"], "joints");
  EXPECT_EQ(answer["error"]["kind"], "unreachable");
}

TEST(ServerNativeJoints, ANativeMachineKeepsExmosAngles) {
  const Served served;
  auto client = served.client();
  const json pose =
      post(client, "/api/fk", {{"machine", "exact"}, {"joints", {0.5, -1.2, -1.2}}}, 200);
  EXPECT_EQ(pose["joint_values"], "angles");
  EXPECT_FALSE(pose.contains("joint_names"));
  EXPECT_EQ(pose["joints"], json({0.5, -1.2, -1.2}));
  const json back = post(
      client, "/api/ik",
      {{"machine", "exact"}, {"tip", pose["tip"]}, {"bucket_angle", pose["bucket_angle"]}}, 200);
  EXPECT_EQ(back["joint_values"], "angles");
  EXPECT_NEAR(back["joints"][0].get<double>(), 0.5, 1e-9);
}

}  // namespace
