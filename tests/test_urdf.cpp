// URDF import: the imported joint machine's forward kinematics against the URDF's own chain,
// composed here from the file's numbers with Eigen, independently of the importer.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <string>

#include "cli_run.hpp"
#include "exmo/exmo.hpp"

namespace {

using exmo::Vec2;
using exmo::Vec3;

//! One joint of the test URDFs, as written into the file.
struct TestJoint {
  std::string name, type, parent, child;
  Eigen::Vector3d xyz, rpy, axis;
  double lower{0.0}, upper{0.0}, velocity{0.0};
};

//! A planar fixture on a swinging cab: every joint has a non-zero rpy, the arm's frame is rolled
//! over by π (so its +y axis is the cab's −y) and the bucket's axis is −y.
std::vector<TestJoint> excavator() {
  const double pi = 3.141592653589793;
  return {
      {"mount", "fixed", "base_footprint", "chassis", {0.1, 0.0, 0.5}, {0, 0, 0.2}, {1, 0, 0}},
      {"swing", "continuous", "chassis", "cab", {0, 0, 0.4}, {0, 0, 0.3}, {0, 0, 1}},
      {"boom_joint",
       "revolute",
       "cab",
       "boom",
       {0.5, 0.2, 0.3},
       {0, -0.25, 0},
       {0, 1, 0},
       -0.6,
       1.0,
       0.5},
      {"arm_joint",
       "revolute",
       "boom",
       "arm",
       {2.1, -0.1, 0.5},
       {pi, 0.8, 0},
       {0, 1, 0},
       -1.2,
       1.1,
       0.7},
      {"bucket_joint",
       "revolute",
       "arm",
       "bucket",
       {1.1, 0.05, 0.2},
       {0, 0.3, pi},
       {0, -1, 0},
       -4.0,
       -1.0,
       1.1},
      {"tip_mount",
       "fixed",
       "bucket",
       "bucket_tip",
       {0.5, 0.02, -0.25},
       {0.1, 0.6, 0.2},
       {1, 0, 0}},
  };
}

//! Every digit, so that the file holds exactly the numbers the test composes.
std::string number(double value) {
  std::array<char, 32> text{};
  std::snprintf(text.data(), text.size(), "%.17g", value);
  return text.data();
}

std::string urdf_text(const std::vector<TestJoint>& joints) {
  std::string text = "<?xml version=\"1.0\"?>\n<robot name=\"test_excavator\">\n";
  std::vector<std::string> links{joints.front().parent};
  for (const auto& joint : joints) {
    if (std::find(links.begin(), links.end(), joint.child) == links.end()) {
      links.push_back(joint.child);
    }
  }
  for (const auto& link : links) text += "  <link name=\"" + link + "\"/>\n";
  const auto triple = [](const Eigen::Vector3d& v) {
    return number(v.x()) + " " + number(v.y()) + " " + number(v.z());
  };
  for (const auto& j : joints) {
    text += "  <joint name=\"" + j.name + "\" type=\"" + j.type + "\">\n    <parent link=\"" +
            j.parent + "\"/>\n    <child link=\"" + j.child + "\"/>\n    <origin xyz=\"" +
            triple(j.xyz) + "\" rpy=\"" + triple(j.rpy) + "\"/>\n";
    if (j.type != "fixed") text += "    <axis xyz=\"" + triple(j.axis) + "\"/>\n";
    if (j.type == "revolute" || j.type == "prismatic") {
      text += "    <limit lower=\"" + number(j.lower) + "\" upper=\"" + number(j.upper) +
              "\" effort=\"1000\" velocity=\"" + number(j.velocity) + "\"/>\n";
    }
    text += "  </joint>\n";
  }
  return text + "</robot>\n";
}

std::filesystem::path write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::path(testing::TempDir()) / name;
  std::ofstream(path) << text;
  return path;
}

//! The URDF's transform of a joint origin: translation, then yaw·pitch·roll about fixed axes.
Eigen::Isometry3d origin(const TestJoint& joint) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translate(joint.xyz);
  t.rotate(Eigen::AngleAxisd(joint.rpy.z(), Eigen::Vector3d::UnitZ()) *
           Eigen::AngleAxisd(joint.rpy.y(), Eigen::Vector3d::UnitY()) *
           Eigen::AngleAxisd(joint.rpy.x(), Eigen::Vector3d::UnitX()));
  return t;
}

//! The chain from the cab (the boom joint's parent) to the named link's frame, at URDF joint
//! positions q = (boom, arm, bucket), composed from the file's numbers.
Eigen::Isometry3d cab_to(const std::vector<TestJoint>& joints, const Vec3& q,
                         const std::string& link) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  const std::array<std::string, 3> moving{"boom_joint", "arm_joint", "bucket_joint"};
  bool below_cab = false;
  for (const auto& joint : joints) {
    if (joint.parent == "cab") below_cab = true;
    if (!below_cab) continue;
    t = t * origin(joint);
    for (int i = 0; i < 3; ++i) {
      if (joint.name == moving[i]) t.rotate(Eigen::AngleAxisd(q[i], joint.axis.normalized()));
    }
    if (joint.child == link) return t;
  }
  ADD_FAILURE() << "no link " << link;
  return t;
}

//! A cab-frame point in exmo's plane: x forward, z up, origin at the boom joint.
Vec2 in_plane(const Eigen::Vector3d& p, const Eigen::Vector3d& boom_pin) {
  return {p.x() - boom_pin.x(), p.z() - boom_pin.z()};
}

//! The error importing `text` gives, from a file of `name` (each test its own: ctest runs them
//! in parallel).
std::string import_error(const std::string& text, const exmo::UrdfImportOptions& options = {},
                         const std::string& name = "exmo_bad.urdf") {
  const auto file = write_temp(name, text);
  try {
    exmo::import_urdf(file, options);
  } catch (const exmo::UrdfError& error) {
    return error.what();
  }
  return "(no error)";
}

TEST(UrdfImport, ForwardKinematicsMatchesTheUrdfChain) {
  const auto joints = excavator();
  const auto file = write_temp("exmo_excavator.urdf", urdf_text(joints));
  const exmo::Machine imported = exmo::import_urdf(file);
  // The machine file it writes reads back to the same kinematics.
  const auto yaml = write_temp("exmo_excavator.yaml", exmo::joint_machine_yaml(imported));
  const exmo::Machine machine = exmo::load_machine_file(yaml);
  ASSERT_EQ(machine.coordinates, exmo::Space::Joints);
  const exmo::Kinematics kinematics(machine);

  // The boom turns about +y of the cab (θ = −q). The arm's +y axis is rolled over to the cab's
  // −y; the bucket's −y, yawed by π under the rolled arm, is the cab's −y too (θ = +q).
  EXPECT_EQ(machine.joints[0].urdf_sign, -1.0);
  EXPECT_EQ(machine.joints[1].urdf_sign, 1.0);
  EXPECT_EQ(machine.joints[2].urdf_sign, 1.0);
  EXPECT_EQ(machine.joints[1].urdf_joint, "arm_joint");
  EXPECT_DOUBLE_EQ(machine.joints[2].max_speed, 1.1);
  // The ground is base_footprint's z = 0: the boom pin is 0.5 + 0.4 + 0.3 m above it.
  EXPECT_NEAR(machine.ground_y, -1.2, 1e-12);

  std::mt19937 random(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int checked = 0;
  for (int n = 0; n < 500; ++n) {
    Vec3 q;
    for (int i = 0; i < 3; ++i) {
      const TestJoint& joint = joints[2 + i];
      q[i] = joint.lower + (joint.upper - joint.lower) * unit(random);
    }
    Vec3 theta;
    for (int i = 0; i < 3; ++i) {
      theta[i] = machine.joints[i].urdf_sign * q[i] + machine.joints[i].urdf_offset;
      EXPECT_GE(theta[i], machine.joints[i].min - 1e-12);
      EXPECT_LE(theta[i], machine.joints[i].max + 1e-12);
    }
    const exmo::ToolPose pose = kinematics.tool_from_joints(theta);
    const Eigen::Vector3d boom_pin = cab_to(joints, q, "boom").translation();
    const Vec2 tip = in_plane(cab_to(joints, q, "bucket_tip").translation(), boom_pin);
    const Vec2 bucket_pin = in_plane(cab_to(joints, q, "bucket").translation(), boom_pin);
    EXPECT_NEAR(pose.x, tip.x(), 1e-9);
    EXPECT_NEAR(pose.y, tip.y(), 1e-9);
    const Vec2 bucket_line = tip - bucket_pin;
    EXPECT_NEAR(std::remainder(pose.phi - std::atan2(bucket_line.y(), bucket_line.x()),
                               2.0 * std::numbers::pi),
                0.0, 1e-9);
    // And the state solve, which sampling uses, agrees.
    exmo::LinkageState state;
    ASSERT_TRUE(kinematics.state_from_joints(theta, state).ok());
    EXPECT_NEAR(state.tool.x, tip.x(), 1e-9);
    EXPECT_NEAR(state.tool.y, tip.y(), 1e-9);
    ++checked;
  }
  EXPECT_EQ(checked, 500);
}

TEST(UrdfImport, NamedJointsGiveTheSameMachineAsTheWalk) {
  const auto file = write_temp("exmo_excavator_named.urdf", urdf_text(excavator()));
  const exmo::Machine walked = exmo::import_urdf(file);
  const exmo::Machine named = exmo::import_urdf(
      file, {"boom_joint", "arm_joint", "bucket_joint", "bucket_tip", Vec3(0.5, 0.6, 0.7)});
  EXPECT_EQ(exmo::joint_machine_yaml(walked).find("max_acceleration"), std::string::npos);
  EXPECT_FALSE(walked.hydraulics.given);
  EXPECT_TRUE(named.hydraulics.given);
  EXPECT_DOUBLE_EQ(named.joints[1].max_acceleration, 0.6);
  EXPECT_DOUBLE_EQ(named.arm_length, walked.arm_length);
  EXPECT_DOUBLE_EQ(named.joints[2].urdf_offset, walked.joints[2].urdf_offset);
}

TEST(UrdfImport, ErrorsNameTheJointAndTheRule) {
  auto joints = excavator();
  EXPECT_NE(import_error(urdf_text(joints), {"", "stick_joint", "", "", {}})
                .find("no joint named 'stick_joint' (--arm-joint)"),
            std::string::npos);
  EXPECT_NE(import_error(urdf_text(joints), {"swing", "", "", "", {}})
                .find("joint 'swing' (--boom-joint) is not the third movable joint above the tip "
                      "link 'bucket_tip' (the chain up from the tip is bucket_joint, arm_joint, "
                      "boom_joint, swing)"),
            std::string::npos);
  EXPECT_NE(import_error(urdf_text(joints), {"", "", "", "scoop", {}})
                .find("no link named 'scoop' (--tip-link)"),
            std::string::npos);

  auto continuous = joints;
  continuous[3].type = "continuous";
  EXPECT_NE(import_error(urdf_text(continuous))
                .find("joint 'arm_joint' (arm) is of type continuous, not revolute"),
            std::string::npos);

  auto rigid = joints;
  rigid[1].type = rigid[2].type = "fixed";  // swing and boom
  EXPECT_NE(import_error(urdf_text(rigid))
                .find("the tip link 'bucket_tip' has 2 movable joints above it (bucket_joint, "
                      "arm_joint); the boom needs a joint of its own above the arm"),
            std::string::npos);

  auto tilted = joints;
  tilted[4].axis = {0.0, 0.2, 1.0};
  const std::string not_planar = import_error(urdf_text(tilted));
  EXPECT_NE(not_planar.find("joint 'bucket_joint' (bucket) turns about"), std::string::npos)
      << not_planar;
  EXPECT_NE(not_planar.find("not parallel to the boom joint's axis (0, ±1, 0): the fixture is "
                            "not planar"),
            std::string::npos)
      << not_planar;

  auto rolled = joints;
  rolled[2].rpy = {0.3, 0.0, 0.0};
  EXPECT_NE(import_error(urdf_text(rolled)).find("not about its y axis"), std::string::npos);

  auto slow = joints;
  slow[2].velocity = 0.0;
  EXPECT_NE(import_error(urdf_text(slow)).find("has velocity limit 0 rad/s"), std::string::npos);

  const std::string malformed = import_error("<robot name=\"x\"><link name=\"a\"></robot>");
  EXPECT_EQ(malformed.rfind((std::filesystem::path(testing::TempDir()) / "exmo_bad.urdf").string() +
                                ": not a valid URDF: ",
                            0),
            0u)
      << malformed;

  // Two leaves equally deep: the tip has to be named.
  auto two_tips = joints;
  two_tips.push_back(
      {"tooth_mount", "fixed", "bucket", "tooth", {0.4, 0, 0}, {0, 0, 0}, {1, 0, 0}});
  EXPECT_NE(import_error(urdf_text(two_tips)).find("name it with --tip-link"), std::string::npos);
  EXPECT_EQ(import_error(urdf_text(two_tips), {"", "", "", "bucket_tip", {}}), "(no error)");
}

// Issue 19: 100,000 nested elements (700 KB) crashed urdfdom's recursive XML reader.
TEST(UrdfImport, DeeplyNestedXmlIsRefusedBeforeParsing) {
  std::string deep = "<?xml version=\"1.0\"?>\n<!-- <a> <b> --><robot name=\"deep\">";
  for (int k = 0; k < 100000; ++k) deep += "<link>";
  for (int k = 0; k < 100000; ++k) deep += "</link>";
  deep += "</robot>\n";
  ASSERT_GT(deep.size(), 700000u);
  const std::string file = (std::filesystem::path(testing::TempDir()) / "exmo_deep.urdf").string();
  EXPECT_EQ(import_error(deep, {}, "exmo_deep.urdf"),
            file +
                ": XML elements nested deeper than 64 (at byte 435); a URDF needs a handful "
                "of levels");
  // The CLI: the same message, exit code 2 (the input's fault), not a crash.
  const auto run = exmo::testing::run_cli("machine import-urdf " + file);
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("nested deeper than 64"), std::string::npos) << run.err;
  // 64 levels pass the check (and are refused by the importer for what they say), as do
  // self-closing elements, comments and quoted '>'s, which open no level.
  std::string opening = "<robot name=\"x\">", closing;
  for (int k = 1; k < 64; ++k) {
    opening += "<a b=\">\"/><c>";
    closing += "</c>";
  }
  EXPECT_EQ(
      import_error(opening + closing + "</robot>", {}, "exmo_deep.urdf").find("nested deeper"),
      std::string::npos);
  EXPECT_NE(import_error(opening + "<c></c>" + closing + "</robot>", {}, "exmo_deep.urdf")
                .find("nested deeper"),
            std::string::npos);
}

// Issue 19: a joint whose parent and child are the same link made the walk up from the tip loop
// until memory ran out (past 2 GB).
TEST(UrdfImport, SelfJointsAndLoopsAreRefusedNamingTheJoint) {
  auto joints = excavator();
  auto self = joints;
  self.push_back({"knot", "fixed", "arm", "arm", {0, 0, 0}, {0, 0, 0}, {1, 0, 0}});
  EXPECT_NE(import_error(urdf_text(self), {}, "exmo_loop.urdf")
                .find(": joint 'knot' joins link 'arm' to itself (its parent and child)"),
            std::string::npos)
      << import_error(urdf_text(self), {}, "exmo_loop.urdf");
  const auto file = (std::filesystem::path(testing::TempDir()) / "exmo_loop.urdf").string();
  const auto run = exmo::testing::run_cli("machine import-urdf " + file);
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("joint 'knot'"), std::string::npos) << run.err;

  // A second parent: the boom's link hangs from the bucket too.
  auto twice = joints;
  twice.push_back({"back", "fixed", "bucket", "boom", {0, 0, 0}, {0, 0, 0}, {1, 0, 0}});
  EXPECT_NE(import_error(urdf_text(twice), {}, "exmo_loop.urdf")
                .find(": link 'boom' is the child of two joints, 'back' and 'boom_joint': URDF "
                      "links form a tree"),
            std::string::npos)
      << import_error(urdf_text(twice), {}, "exmo_loop.urdf");
  // A loop of links each with one parent, beside the tree.
  auto loop = joints;
  loop.push_back({"there", "fixed", "bucket_tip", "ring_a", {0, 0, 0}, {0, 0, 0}, {1, 0, 0}});
  std::string text = urdf_text(loop);
  text.replace(text.find("<parent link=\"bucket_tip\"/>"), 27, "<parent link=\"ring_b\"/>");
  text.replace(text.find("</robot>"), 8,
               "  <link name=\"ring_b\"/>\n  <joint name=\"back_again\" type=\"fixed\">\n"
               "    <parent link=\"ring_a\"/>\n    <child link=\"ring_b\"/>\n  </joint>\n"
               "</robot>\n");
  const std::string looped = import_error(text, {}, "exmo_loop.urdf");
  EXPECT_NE(looped.find("closes a loop of links"), std::string::npos) << looped;
}

TEST(UrdfImport, AMissingFileIsNamed) {
  try {
    exmo::import_urdf("/nonexistent/excavator.urdf");
    FAIL() << "no error";
  } catch (const exmo::UrdfError& error) {
    EXPECT_STREQ(error.what(), "URDF file '/nonexistent/excavator.urdf' does not exist");
  }
}

TEST(UrdfImport, TheBundledExampleIsWhatTheImporterWrites) {
  const std::filesystem::path examples = std::filesystem::path(EXMO_SOURCE_DIR) / "examples/urdf";
  exmo::UrdfImportOptions options;
  options.max_acceleration = Vec3(0.8, 1.0, 1.5);
  const exmo::Machine machine = exmo::import_urdf(examples / "excavator.urdf", options);
  std::ifstream in(examples / "excavator.yaml");
  const std::string bundled((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(bundled, exmo::joint_machine_yaml(machine));
}

}  // namespace

namespace {

//! Plans a PTP2 program in joint angles on the test URDF's imported machine.
exmo::Plan plan_on_test_urdf(const std::string& program_body) {
  // One directory per test: ctest runs the tests in parallel.
  const auto directory =
      std::filesystem::path(testing::TempDir()) /
      ("exmo_urdf_plan_" +
       std::string(testing::UnitTest::GetInstance()->current_test_info()->name()));
  std::filesystem::create_directories(directory);
  std::ofstream(directory / "excavator.urdf") << urdf_text(excavator());
  exmo::UrdfImportOptions options;
  options.max_acceleration = Vec3(0.8, 1.0, 1.5);
  std::ofstream(directory / "excavator.yaml")
      << exmo::joint_machine_yaml(exmo::import_urdf(directory / "excavator.urdf", options));
  return exmo::plan(
      exmo::parse_program("machine: excavator.yaml\n" + program_body, directory, "test.yaml"));
}

TEST(RosTrajectory, HasTheMessageLayoutAndTheUrdfJointPositions) {
  const exmo::Plan plan = plan_on_test_urdf(
      "method: ptp2\nspace: joints\npoints: [[0.2, -0.6, -0.8], [0.6, -1.4, 0.4]]\n"
      "interpolation: cubic\ntiming: {mode: time_optimal}\n");
  const exmo::JointTrajectory trajectory = exmo::joint_trajectory(plan.table, plan.machine);
  const YAML::Node message = YAML::Load(exmo::ros_yaml(trajectory));

  // trajectory_msgs/msg/JointTrajectory: header, joint_names, points, and nothing else.
  ASSERT_TRUE(message.IsMap());
  EXPECT_EQ(message.size(), 3u);
  const YAML::Node header = message["header"];
  ASSERT_TRUE(header.IsMap());
  EXPECT_EQ(header.size(), 2u);
  EXPECT_EQ(header["stamp"]["sec"].as<int>(), 0);
  EXPECT_EQ(header["stamp"]["nanosec"].as<unsigned>(), 0u);
  EXPECT_EQ(header["frame_id"].as<std::string>(), "");
  ASSERT_TRUE(message["joint_names"].IsSequence());
  EXPECT_EQ(message["joint_names"].as<std::vector<std::string>>(),
            (std::vector<std::string>{"boom_joint", "arm_joint", "bucket_joint"}));
  const YAML::Node points = message["points"];
  ASSERT_TRUE(points.IsSequence());
  ASSERT_EQ(points.size(), plan.table.rows.size());

  const auto joints = excavator();
  for (std::size_t k = 0; k < points.size(); ++k) {
    const YAML::Node point = points[k];
    ASSERT_TRUE(point.IsMap());
    EXPECT_EQ(point.size(), 5u);  // positions, velocities, accelerations, effort, time_from_start
    const auto positions = point["positions"].as<std::vector<double>>();
    const auto velocities = point["velocities"].as<std::vector<double>>();
    ASSERT_EQ(positions.size(), 3u);
    ASSERT_EQ(velocities.size(), 3u);
    ASSERT_EQ(point["accelerations"].as<std::vector<double>>().size(), 3u);
    EXPECT_TRUE(point["effort"].IsSequence());
    EXPECT_EQ(point["effort"].size(), 0u);
    const long long nanoseconds = point["time_from_start"]["sec"].as<long long>() * 1'000'000'000 +
                                  point["time_from_start"]["nanosec"].as<long long>();
    EXPECT_LT(point["time_from_start"]["nanosec"].as<long long>(), 1'000'000'000);
    EXPECT_EQ(nanoseconds, static_cast<long long>(k) * 10'000'000);

    // The positions are the URDF's: its own chain puts the tip where the set point says.
    const Vec3 q(positions[0], positions[1], positions[2]);
    const exmo::SetPoint& row = plan.table.rows[k];
    const Eigen::Vector3d boom_pin = cab_to(joints, q, "boom").translation();
    const Vec2 tip = in_plane(cab_to(joints, q, "bucket_tip").translation(), boom_pin);
    EXPECT_NEAR(tip.x(), row.tool.x, 1e-9);
    EXPECT_NEAR(tip.y(), row.tool.y, 1e-9);
    for (int i = 0; i < 3; ++i) {
      EXPECT_DOUBLE_EQ(velocities[i], plan.machine.joints[i].urdf_sign * row.q_rate[i]);
    }
  }
  EXPECT_GT(points.size(), 100u);

  // The JSON form carries the same fields and numbers.
  const auto json = nlohmann::json::parse(exmo::ros_json(trajectory));
  EXPECT_EQ(json["joint_names"][2], "bucket_joint");
  ASSERT_EQ(json["points"].size(), points.size());
  const auto& last = json["points"].back();
  EXPECT_EQ(last["positions"].get<std::vector<double>>(),
            points[points.size() - 1]["positions"].as<std::vector<double>>());
  EXPECT_EQ(last["time_from_start"]["sec"].get<int>(),
            points[points.size() - 1]["time_from_start"]["sec"].as<int>());
  EXPECT_TRUE(last["effort"].empty());
}

TEST(RosTrajectory, ACylinderMachineExportsItsCylindersAsPrismaticJoints) {
  const exmo::Plan plan =
      exmo::plan(exmo::load_program(std::string(EXMO_SOURCE_DIR) + "/examples/ptp2-fig3.yaml"));
  const exmo::JointTrajectory trajectory = exmo::joint_trajectory(plan.table, plan.machine);
  EXPECT_EQ(trajectory.joint_names[0], "boom_cylinder");
  EXPECT_EQ(trajectory.joint_names[2], "bucket_cylinder");
  ASSERT_EQ(trajectory.points.size(), plan.table.rows.size());
  EXPECT_DOUBLE_EQ(trajectory.points.front().positions[1], 1.194685);
  EXPECT_DOUBLE_EQ(trajectory.points.back().positions[2], plan.table.rows.back().cylinders[2]);
  EXPECT_EQ(trajectory.points[105].time_from_start.sec, 1);
  EXPECT_EQ(trajectory.points[105].time_from_start.nanosec, 50'000'000u);
}

TEST(JointMachinePrograms, RefuseCylindersAndThePumpAndNeedAccelerations) {
  const auto error_of = [](const std::string& body) {
    try {
      plan_on_test_urdf(body);
    } catch (const exmo::ProgramError& error) {
      return std::string(error.what());
    }
    return std::string("(no error)");
  };
  const std::string ptp2 =
      "method: ptp2\npoints: [[0.2, -0.6, -0.8], [0.6, -1.4, 0.4]]\n"
      "timing: {mode: time_optimal}\n";
  EXPECT_EQ(error_of("space: cylinders\n" + ptp2),
            "test.yaml:2: space: machine 'test_excavator' is driven in joint angles and has no "
            "cylinders: use space: joints");
  EXPECT_EQ(error_of("limits: {pump_flow: 30 l/min}\n" + ptp2),
            "test.yaml:2: limits.pump_flow: machine 'test_excavator' is driven in joint angles and "
            "has no cylinders, so no pump flow can be counted");
  EXPECT_EQ(error_of("limits: {max_speed: {arm: 2 rad/s}}\n" + ptp2),
            "test.yaml:2: limits.max_speed.arm: 2 rad/s exceeds the machine's 0.7 rad/s; a "
            "program may only lower a limit");
  EXPECT_EQ(error_of("method: ptp2\npoints: [[0.2, -0.6, -0.8], [0.6, -1.4, 0.4]]\n"
                     "timing: {mode: pump}\n"),
            "test.yaml:4: timing.mode: pump times the motion under the pump output, and machine "
            "'test_excavator' is driven in joint angles with no cylinders to draw it");
  // Without `space` a joint machine's program is in joint angles.
  EXPECT_EQ(error_of(ptp2), "(no error)");
}

TEST(JointMachinePrograms, WithoutAccelerationLimitsTheProgramMustGiveThem) {
  const auto directory = std::filesystem::path(testing::TempDir()) / "exmo_urdf_no_acceleration";
  std::filesystem::create_directories(directory);
  std::ofstream(directory / "excavator.urdf") << urdf_text(excavator());
  std::ofstream(directory / "excavator.yaml")
      << exmo::joint_machine_yaml(exmo::import_urdf(directory / "excavator.urdf"));
  const std::string body =
      "machine: excavator.yaml\nmethod: ptp2\n"
      "points: [[0.2, -0.6, -0.8], [0.6, -1.4, 0.4]]\n"
      "timing: {mode: time_optimal}\n";
  try {
    exmo::parse_program(body, directory, "test.yaml");
    FAIL() << "no error";
  } catch (const exmo::ProgramError& error) {
    EXPECT_STREQ(error.what(),
                 "test.yaml:1: limits.max_acceleration.boom: machine 'test_excavator' gives no "
                 "joints.boom.max_acceleration (URDF has no acceleration limits), so the "
                 "program's limits must give it");
  }
  const exmo::Program program = exmo::parse_program(
      body + "limits: {max_acceleration: {boom: 0.5, arm: 0.5, bucket: 60 deg/s2}}\n", directory,
      "test.yaml");
  EXPECT_NEAR(program.limits.max_acceleration[2], std::numbers::pi / 3.0, 1e-15);
  EXPECT_GT(exmo::plan(program).summary.duration, 0.0);
}

}  // namespace

namespace {

//! The chain from the root link down to `link` at URDF joint positions q = (boom, arm, bucket),
//! every other joint at zero, composed from the file's numbers.
Eigen::Isometry3d root_to(const std::vector<TestJoint>& joints, const Vec3& q,
                          const std::string& link) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  const std::array<std::string, 3> moving{"boom_joint", "arm_joint", "bucket_joint"};
  for (const auto& joint : joints) {
    t = t * origin(joint);
    for (int i = 0; i < 3; ++i) {
      if (joint.name == moving[i]) t.rotate(Eigen::AngleAxisd(q[i], joint.axis.normalized()));
    }
    if (joint.child == link) return t;
  }
  ADD_FAILURE() << "no link " << link;
  return t;
}

TEST(UrdfFrame, TheMachineFileKeepsWhereThePlaneLiesInTheRootLink) {
  const auto joints = excavator();
  const auto file = write_temp("exmo_excavator_frame.urdf", urdf_text(joints));
  const exmo::Machine imported = exmo::import_urdf(file);
  const auto yaml = write_temp("exmo_excavator_frame.yaml", exmo::joint_machine_yaml(imported));
  const exmo::Machine machine = exmo::load_machine_file(yaml);
  EXPECT_EQ(machine.urdf_frame.root_link, "base_footprint");
  EXPECT_NEAR((machine.urdf_frame.rpy - imported.urdf_frame.rpy).norm(), 0.0, 1e-15);
  const exmo::Kinematics kinematics(machine);
  const Vec3 q(0.3, -0.4, -2.0);
  const exmo::ToolPose pose =
      kinematics.tool_from_joints(exmo::angles_from_urdf(machine, q));
  // The plane drops the lateral offsets below the boom: the tip's cab-frame y is the boom's.
  const Eigen::Isometry3d cab = root_to(joints, q, "cab");
  Eigen::Vector3d tip = cab_to(joints, q, "bucket_tip").translation();
  tip.y() = cab_to(joints, q, "boom").translation().y();
  const Eigen::Vector3d expected = cab * tip;
  EXPECT_NEAR((exmo::root_point(machine, Vec2(pose.x, pose.y)) - expected).norm(), 0.0, 1e-9);
  const Vec2 back = exmo::plane_point(machine, Vec2(expected.x(), expected.z()));
  EXPECT_NEAR(back.x(), pose.x, 1e-9);
  EXPECT_NEAR(back.y(), pose.y, 1e-9);
  // And the boom pin lies where the root chain puts it.
  EXPECT_NEAR((machine.urdf_frame.origin - root_to(joints, q, "boom").translation()).norm(), 0.0,
              1e-12);

  // The mapping is exposed to the desk in the machine's JSON.
  const auto show = exmo::testing::run_cli("machine show --json " + yaml.string());
  ASSERT_EQ(show.exit_code, 0) << show.err;
  const auto description = nlohmann::json::parse(show.out);
  EXPECT_EQ(description["joint_values"], "urdf");
  EXPECT_EQ(description["urdf_frame"]["root_link"], "base_footprint");
  const auto& arm = description["joints"]["arm"];
  EXPECT_EQ(arm["urdf_joint"], "arm_joint");
  EXPECT_NEAR(arm["urdf_min"].get<double>(), joints[3].lower, 1e-12);
  EXPECT_NEAR(arm["urdf_max"].get<double>(), joints[3].upper, 1e-12);
  const auto& boom = description["joints"]["boom"];  // urdf_sign −1: min and max swap back
  EXPECT_NEAR(boom["urdf_min"].get<double>(), joints[2].lower, 1e-12);
  EXPECT_NEAR(boom["urdf_max"].get<double>(), joints[2].upper, 1e-12);
  const auto preset = exmo::testing::run_cli("machine show --json exact");
  EXPECT_FALSE(nlohmann::json::parse(preset.out).contains("joint_values"));
}

}  // namespace
