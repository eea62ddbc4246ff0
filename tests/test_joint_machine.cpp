// Machines driven in joint angles (an imported URDF's): the file, the kinematics' identity
// drives, the validator's messages and the command line.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "allocation_counter.hpp"
#include "cli_run.hpp"
#include "exmo/exmo.hpp"

namespace {

using exmo::Vec3;

const std::filesystem::path example_machine =
    std::filesystem::path(EXMO_SOURCE_DIR) / "examples/urdf/excavator.yaml";

std::string example_text() {
  std::ifstream in(example_machine);
  std::stringstream text;
  text << in.rdbuf();
  return text.str();
}

std::string load_error(const std::string& from, const std::string& to) {
  std::string text = example_text();
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  const auto path =
      std::filesystem::path(testing::TempDir()) /
      ("exmo_joint_machine_" + std::to_string(std::hash<std::string>{}(to)) + ".yaml");
  std::ofstream(path) << text;
  try {
    exmo::load_machine_file(path);
  } catch (const exmo::MachineError& error) {
    return std::string(error.what()).substr(path.string().size());
  }
  return "(no error)";
}

TEST(JointMachineFile, LoadsAsAJointMachineWithItsLimits) {
  const exmo::Machine machine = exmo::load_machine_file(example_machine);
  EXPECT_EQ(machine.coordinates, exmo::Space::Joints);
  EXPECT_EQ(machine.joints[0].urdf_joint, "boom_joint");
  EXPECT_EQ(machine.joints[0].urdf_sign, -1.0);
  EXPECT_DOUBLE_EQ(machine.joints[1].max_speed, 0.6);
  EXPECT_TRUE(machine.hydraulics.given);
  EXPECT_DOUBLE_EQ(machine.hydraulics.max_acceleration[2], 1.5);
  EXPECT_EQ(machine.hydraulics.pump_flow_m3s, 0.0);
  EXPECT_EQ(machine.min_coordinates()[1], machine.joints[1].min);
}

TEST(JointMachineFile, ErrorsNameTheKey) {
  EXPECT_EQ(load_error("joints:", "hydraulics: {pump_flow: 40 l/min}\njoints:"),
            ":9: hydraulics: a machine driven in joint angles has no cylinders, so no pump "
            "limit; its speed and acceleration limits are joints.*.max_speed and "
            "max_acceleration");
  EXPECT_EQ(load_error("joints:", "cylinders: {}\njoints:"),
            ":9: cylinders: a machine gives either cylinders (driven by cylinder lengths) or "
            "joints (driven by joint angles), not both");
  EXPECT_NE(load_error("urdf_sign: 1,", "urdf_sign: 2,")
                .find(": joints.arm.urdf_sign: must be 1 or -1, got 2"),
            std::string::npos);
  EXPECT_NE(load_error("urdf_joint: bucket_joint, ", "")
                .find("joints.bucket: urdf_joint, urdf_sign and urdf_offset go together"),
            std::string::npos);
  EXPECT_NE(load_error("max_speed: 0.45", "max_speed: 0.45 m/s")
                .find("joints.boom.max_speed: unknown unit 'm/s' in '0.45 m/s': expected an "
                      "angular speed"),
            std::string::npos);
  EXPECT_NE(load_error("max_speed: 0.45,", "").find("joints.boom.max_speed: missing"),
            std::string::npos);
}

TEST(JointMachineKinematics, TheDrivesAreTheJointsThemselves) {
  const exmo::Kinematics kinematics(exmo::load_machine_file(example_machine));
  const Vec3 joints(0.3, -1.2, -1.0);
  Vec3 lengths, back;
  ASSERT_TRUE(kinematics.cylinders_from_joints(joints, lengths).ok());
  EXPECT_EQ(lengths, joints);
  ASSERT_TRUE(kinematics.joints_from_cylinders(lengths, back).ok());
  EXPECT_EQ(back, joints);
  EXPECT_EQ(kinematics.cylinder_jacobian(joints), exmo::Mat3::Identity());
  EXPECT_EQ(kinematics.joint_jacobian(joints), exmo::Mat3::Identity());
  EXPECT_EQ(kinematics.cylinder_second_derivatives(joints), Vec3::Zero());
  exmo::LinkageState state;
  ASSERT_TRUE(kinematics.state_from_joints(joints, state).ok());
  EXPECT_EQ(state.length_rates, Vec3::Ones());
  // IK inverts FK, in joint angles.
  const exmo::ToolPose pose = kinematics.tool_from_joints(joints);
  Vec3 solved;
  ASSERT_TRUE(kinematics.joints_from_tool(pose, solved).ok());
  EXPECT_LT((solved - joints).norm(), 1e-9);
  EXPECT_EQ(kinematics.min_joints(), kinematics.machine().min_coordinates());

  const exmo::KinematicsResult outside = kinematics.cylinders_from_joints({0.3, -0.2, -1.0}, back);
  EXPECT_EQ(outside.status, exmo::KinematicsStatus::JointLimit);
  EXPECT_EQ(exmo::describe(outside),
            "arm joint angle -0.200000 rad is outside its limits [-2.584824, -0.510324] rad");
}

TEST(JointMachineKinematics, SolvesDoNotAllocate) {
  const exmo::Kinematics kinematics(exmo::load_machine_file(example_machine));
  const std::size_t before = exmo::testing::allocations();
  double checksum = 0.0;
  for (int n = 0; n < 1000; ++n) {
    const Vec3 joints(0.1 + 0.0005 * n, -1.5 + 0.0003 * n, -1.0 - 0.001 * n);
    Vec3 lengths, solved;
    kinematics.cylinders_from_joints(joints, lengths);
    const exmo::ToolPose pose = kinematics.tool_from_joints(joints);
    kinematics.joints_from_tool(pose, solved);
    exmo::LinkageState state;
    kinematics.state_from_joints(joints, state);
    kinematics.state_from_cylinders(lengths, state);
    checksum +=
        state.tool_jacobian.sum() + solved.sum() + kinematics.cylinder_jacobian(joints).sum();
  }
  EXPECT_EQ(exmo::testing::allocations(), before);
  EXPECT_TRUE(std::isfinite(checksum));
}

TEST(JointMachineValidation, NamesJointsInRadians) {
  const exmo::Machine machine = exmo::load_machine_file(example_machine);
  exmo::CylinderLimits limits;
  limits.max_speed = machine.hydraulics.max_speed;
  limits.max_acceleration = machine.hydraulics.max_acceleration;
  exmo::SetPointTable table;
  table.space = table.drives = exmo::Space::Joints;
  for (int k = 0; k < 3; ++k) {
    exmo::SetPoint row;
    row.t = 0.01 * k;
    row.q = row.cylinders = row.joints = Vec3(0.3, -1.2, -1.0);
    table.rows.push_back(row);
  }
  // The arm moves 0.05 mrad, at 5 mrad/s at its middle row: its positions agree with its rates.
  table.rows[1].cylinder_rates = Vec3(0.0, 0.005, 0.0);
  table.rows[1].cylinders[1] += 0.000025;
  table.rows[2].cylinders[1] += 0.00005;
  exmo::validate(table, machine, limits);  // slow enough

  table.rows[2].cylinders[0] = 1.2;
  try {
    exmo::validate(table, machine, limits);
    FAIL() << "no error";
  } catch (const exmo::ValidationError& error) {
    EXPECT_STREQ(error.what(),
                 "set point 2 at t = 0.020 s: boom joint angle 1.200000 rad is outside its "
                 "limits [-0.473736, 1.092264] rad; every break: boom acceleration 1.12e+04× "
                 "at t = 0.010 s, boom length at t = 0.020 s, boom step 200× at t = 0.020 s, "
                 "boom rate 4.5e+04× at t = 0.020 s");
  }
  table.rows[2].cylinders[0] = 0.3;
  table.rows[1].cylinder_rates[1] = 0.61;
  try {
    exmo::validate(table, machine, limits);
    FAIL() << "no error";
  } catch (const exmo::ValidationError& error) {
    EXPECT_EQ(std::string(error.what())
                  .find("arm joint velocity changes by 0.610000 rad/s in one "
                        "period"),
              std::string("set point 1 at t = 0.010 s: ").size());
  }
}

using exmo::testing::CliRun;
CliRun exmo_cli(const std::string& arguments) { return exmo::testing::run_cli(arguments); }

TEST(JointMachineCli, ImportsAUrdfAndPlansOnIt) {
  const std::string source = EXMO_SOURCE_DIR;
  const auto directory = std::filesystem::path(testing::TempDir()) / "exmo_joint_cli_plan";
  std::filesystem::create_directories(directory);
  const CliRun import = exmo_cli("machine import-urdf " + source +
                                 "/examples/urdf/excavator.urdf --max-acceleration "
                                 "\"0.8,1.0,1.5 rad/s2\" --out " +
                                 (directory / "excavator.yaml").string());
  ASSERT_EQ(import.exit_code, 0) << import.err;
  EXPECT_EQ(import.out,
            "exmo_excavator -> " + (directory / "excavator.yaml").string() +
                "\n  holds at 0 the movable joints that are not the fixture's: swing_joint "
                "(continuous about (0.000000, 0.000000, 1.000000), above the boom)\n");
  std::ifstream imported(directory / "excavator.yaml");
  std::stringstream text;
  text << imported.rdbuf();
  EXPECT_EQ(text.str(), example_text());

  // The plan into a folder of its own: the machine file beside it is not exmo's output.
  const auto out = directory / "plan";
  const CliRun plan = exmo_cli("plan " + source +
                               "/examples/urdf/cpc-line.yaml --format ros --out " + out.string());
  ASSERT_EQ(plan.exit_code, 0) << plan.err;
  EXPECT_NE(plan.out.find("peak joint speeds"), std::string::npos) << plan.out;
  EXPECT_TRUE(std::filesystem::exists(out / "trajectory.yaml"));
  std::ifstream csv(out / "setpoints.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header,
            "t,boom,arm,bucket,boom_v,arm_v,bucket_v,boom_a,arm_a,bucket_a,x,y,phi,cutting_angle,"
            "pump_flow");
  const auto summary = nlohmann::json::parse(std::ifstream(out / "summary.json"));
  EXPECT_EQ(summary["space"], "joints");

  const CliRun json = exmo_cli(
      "plan " + source + "/examples/urdf/ptp2-joints.yaml --format json --out " + out.string());
  ASSERT_EQ(json.exit_code, 0) << json.err;
  const auto trajectory = nlohmann::json::parse(std::ifstream(out / "trajectory.json"));
  EXPECT_EQ(trajectory["joint_names"][0], "boom_joint");
  // One trajectory point per set point.
  const auto ptp2_summary = nlohmann::json::parse(std::ifstream(out / "summary.json"));
  EXPECT_EQ(ptp2_summary["method"], "ptp2");
  EXPECT_EQ(trajectory["points"].size(), ptp2_summary["samples"].get<std::size_t>());
}

TEST(JointMachineCli, FkIkAndShowSpeakJoints) {
  const std::string machine = example_machine.string();
  // An imported machine takes and gives the URDF's joint positions.
  const CliRun fk = exmo_cli("fk --machine " + machine + " --joints 0.3,-0.2,-3.0 --json");
  ASSERT_EQ(fk.exit_code, 0) << fk.err;
  const auto pose = nlohmann::json::parse(fk.out);
  EXPECT_FALSE(pose.contains("cylinders"));
  EXPECT_NEAR(pose["joints"][1].get<double>(), -0.2, 1e-15);

  const CliRun cylinders = exmo_cli("fk --machine " + machine + " --cylinders 1,1,1");
  EXPECT_EQ(cylinders.exit_code, 2);
  EXPECT_EQ(cylinders.err,
            "exmo: --cylinders: machine 'exmo_excavator' is driven in joint angles and has no "
            "cylinders; give --joints b,a,k\n");

  const CliRun ik = exmo_cli("ik --machine " + machine + " --tip " +
                             std::to_string(pose["tip"][0].get<double>()) + "," +
                             std::to_string(pose["tip"][1].get<double>()) + " --bucket-angle " +
                             std::to_string(pose["bucket_angle"].get<double>()) + " --json");
  ASSERT_EQ(ik.exit_code, 0) << ik.err;
  EXPECT_NEAR(nlohmann::json::parse(ik.out)["joints"][1].get<double>(), -0.2, 1e-5);

  const CliRun show = exmo_cli("machine show " + machine);
  ASSERT_EQ(show.exit_code, 0) << show.err;
  EXPECT_NE(show.out.find("arm        -2.5848 .. -0.5103                0.6000  arm_joint: +1 q "
                          "-1.437424"),
            std::string::npos)
      << show.out;
}

TEST(JointMachineCli, BadArgumentsAreOneLine) {
  const CliRun run = exmo_cli("machine import-urdf " + std::string(EXMO_SOURCE_DIR) +
                              "/examples/urdf/excavator.urdf --arm-joint stick");
  EXPECT_EQ(run.exit_code, 2);
  EXPECT_TRUE(run.out.empty());
  EXPECT_EQ(run.err, "exmo: " + std::string(EXMO_SOURCE_DIR) +
                         "/examples/urdf/excavator.urdf: no joint named 'stick' (--arm-joint)\n");
  const CliRun format = exmo_cli("plan " + std::string(EXMO_SOURCE_DIR) +
                                 "/examples/urdf/ptp2-joints.yaml --format csv --out " +
                                 testing::TempDir() + "exmo_joint_format");
  EXPECT_EQ(format.exit_code, 2);
  EXPECT_EQ(format.err, "exmo: --format: csv not in {ros,json}\n");
  const CliRun bad = exmo_cli("machine import-urdf " + std::string(EXMO_SOURCE_DIR) +
                              "/examples/urdf/excavator.urdf --max-acceleration 1,2");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(bad.err,
            "exmo: --max-acceleration: expected 3 comma-separated values, got 2 in '1,2'\n");
}

}  // namespace

namespace {

TEST(JointMachineCli, SimulateAndTeachNeedCylinders) {
  const std::string message =
      "exmo: machine 'exmo_excavator' is driven in joint angles and has no cylinders: a "
      "simulation needs the cylinder geometry, bores and rods and a hydraulics section "
      "(docs/urdf.md)\n";
  const auto out = std::filesystem::path(testing::TempDir()) / "exmo_joint_simulate";
  const CliRun simulate = exmo_cli("simulate " + std::string(EXMO_SOURCE_DIR) +
                                   "/examples/urdf/ptp2-joints.yaml --out " + out.string());
  EXPECT_EQ(simulate.exit_code, 2);
  EXPECT_EQ(simulate.err, message);
  const CliRun teach = exmo_cli("teach --machine " + example_machine.string() +
                                " --dig-cycle --out " + out.string());
  EXPECT_EQ(teach.exit_code, 2);
  EXPECT_EQ(teach.err, message);
}

}  // namespace
