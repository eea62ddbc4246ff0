// URDF import: the imported joint machine's forward kinematics against the URDF's own chain,
// composed here from the file's numbers with Eigen, independently of the importer.
#include <fmt/format.h>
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

//! The chain from `reference` (a link) down to `link`, at URDF joint positions q of boom, arm and
//! bucket and every other joint at zero, composed from the file's numbers.
Eigen::Isometry3d chain_between(const std::vector<TestJoint>& joints, const Vec3& q,
                                const std::string& reference, const std::string& link) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  const std::array<std::string, 3> moving{"boom_joint", "arm_joint", "bucket_joint"};
  bool below = reference == joints.front().parent;
  for (const auto& joint : joints) {
    if (joint.parent == reference) below = true;
    if (!below) continue;
    t = t * origin(joint);
    for (int i = 0; i < 3; ++i) {
      if (joint.name == moving[i]) t.rotate(Eigen::AngleAxisd(q[i], joint.axis.normalized()));
    }
    if (joint.child == link) return t;
  }
  ADD_FAILURE() << "no link " << link;
  return t;
}

//! The chain from the cab (the boom joint's parent) to the named link's frame.
Eigen::Isometry3d cab_to(const std::vector<TestJoint>& joints, const Vec3& q,
                         const std::string& link) {
  return chain_between(joints, q, "cab", link);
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
      file, {"boom_joint", "arm_joint", "bucket_joint", "bucket_tip", Vec3(0.5, 0.6, 0.7), {}});
  EXPECT_EQ(exmo::joint_machine_yaml(walked).find("max_acceleration"), std::string::npos);
  EXPECT_FALSE(walked.hydraulics.given);
  EXPECT_TRUE(named.hydraulics.given);
  EXPECT_DOUBLE_EQ(named.joints[1].max_acceleration, 0.6);
  EXPECT_DOUBLE_EQ(named.arm_length, walked.arm_length);
  EXPECT_DOUBLE_EQ(named.joints[2].urdf_offset, walked.joints[2].urdf_offset);
}

TEST(UrdfImport, ErrorsNameTheJointAndTheRule) {
  auto joints = excavator();
  EXPECT_NE(import_error(urdf_text(joints), {"", "stick_joint", "", "", {}, {}})
                .find("no joint named 'stick_joint' (--arm-joint)"),
            std::string::npos);
  EXPECT_NE(import_error(urdf_text(joints), {"swing", "", "", "", {}, {}})
                .find("joint 'swing' (boom) is of type continuous, not revolute"),
            std::string::npos);
  EXPECT_NE(import_error(urdf_text(joints), {"", "", "", "scoop", {}, {}})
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
  // Named, a tilted bucket joint is refused by its axis.
  const std::string not_planar =
      import_error(urdf_text(tilted), {"boom_joint", "arm_joint", "bucket_joint", "", {}, {}});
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
  // TinyXML's error, at the line and column where it stopped.
  EXPECT_EQ(malformed.rfind(
                (std::filesystem::path(testing::TempDir()) / "exmo_bad.urdf").string() + ":1:", 0),
            0u)
      << malformed;
  EXPECT_NE(malformed.find(": not a valid URDF: "), std::string::npos) << malformed;
  const std::string on_line_3 = import_error(
      "<robot name=\"x\">\n  <link name=\"a\"/>\n  <joint name=\"j\" <parent/>\n</robot>");
  EXPECT_NE(on_line_3.find("exmo_bad.urdf:3:"), std::string::npos) << on_line_3;

  // A chain of 2,000 joints is refused by its count, at once and in one short line.
  std::string chain = "<robot name=\"long\">\n<link name=\"l0\"/>\n";
  for (int k = 1; k <= 2000; ++k) {
    chain += fmt::format(
        "<link name=\"l{0}\"/><joint name=\"j{0}\" type=\"revolute\"><parent link=\"l{1}\"/>"
        "<child link=\"l{0}\"/><axis xyz=\"0 1 0\"/><limit lower=\"-1\" upper=\"1\" "
        "velocity=\"1\" effort=\"1\"/></joint>\n",
        k, k - 1);
  }
  chain += "</robot>\n";
  const std::string too_long = import_error(chain);
  EXPECT_NE(too_long.find(": 2000 joints, more than the 256 an import reads"), std::string::npos)
      << too_long.substr(0, 300);
  EXPECT_LT(too_long.size(), 200u);

  // Two leaves equally deep: the tip has to be named.
  auto two_tips = joints;
  two_tips.push_back(
      {"tooth_mount", "fixed", "bucket", "tooth", {0.4, 0, 0}, {0, 0, 0}, {1, 0, 0}});
  EXPECT_NE(import_error(urdf_text(two_tips)).find("name it with --tip-link"), std::string::npos);
  EXPECT_EQ(import_error(urdf_text(two_tips), {"", "", "", "bucket_tip", {}, {}}), "(no error)");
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

// urdfdom leaked the links it built (608 bytes here) when it refused a graph that is no tree
// itself ("No root link found": `base` is not a link, `knot` makes `arm` its own child). exmo
// refuses the self-joint from the XML before urdfdom builds anything: its own message, not
// urdfdom's, and nothing for LeakSanitizer (`make check`) to find.
TEST(UrdfImport, AGraphUrdfdomWouldRefuseAsNoTreeIsRefusedBeforeUrdfdomBuildsIt) {
  const std::string text =
      "<robot name=\"r\">;link name=\"base\"/><link name=\"arm\"/>\n"
      "<joint name=\"knot\" type=\"revolute\"><parent link=\"arm\"/>ype=\"verolute\">"
      "<parent link=\"base\"/><child link=\"arm\"/><limit lower=\"-0\" upper=\"1\" "
      "velocity=\"1\" effort=\"1\"/></joint></robot>\n";
  const auto file = (std::filesystem::path(testing::TempDir()) / "exmo_no_root.urdf").string();
  EXPECT_EQ(import_error(text, {}, "exmo_no_root.urdf"),
            file + ": joint 'knot' joins link 'arm' to itself (its parent and child)");
}

// The urdf fuzz target found a heap-buffer over-read in TinyXML 2.6.2 (urdfdom's parser): in a
// file it reads as UTF-8 (one with an XML declaration), a lead byte near the end makes it step
// past the text's terminating NUL and read on beyond the text. exmo refuses text that is not
// UTF-8 before either parser sees it, naming the byte; fuzz/corpus/urdf/issue19-tinyxml-* keep it.
TEST(UrdfImport, TextThatIsNotUtf8IsRefusedNamingTheByte) {
  const std::string good = urdf_text(excavator());
  const auto file = (std::filesystem::path(testing::TempDir()) / "exmo_utf8.urdf").string();
  const auto error = [&](const std::string& text) {
    return import_error(text, {}, "exmo_utf8.urdf");
  };
  // The shape the fuzzer found: the text ends inside an attribute value, on a 4-byte lead byte.
  const std::size_t cut = good.find("<link name=\"") + 12;
  EXPECT_EQ(
      error(good.substr(0, cut) + "bo\xF0"),
      fmt::format("{}: not valid UTF-8 (byte {}, 0xF0); save the URDF as UTF-8", file, cut + 2));
  const auto run = exmo::testing::run_cli("machine import-urdf " + file);
  EXPECT_EQ(run.exit_code, 2) << run.err;
  EXPECT_NE(run.err.find("not valid UTF-8 (byte " + std::to_string(cut + 2) + ", 0xF0)"),
            std::string::npos)
      << run.err;
  // A stray byte, an overlong '/', an encoded surrogate, a sequence cut short by a quote.
  const std::size_t name = good.find("test_excavator");
  for (const std::string bad : {"\xFF", "\xC0\xAF", "\xED\xA0\x80", "\xE2\x82\""}) {
    std::string text = good;
    text.insert(name, bad);
    EXPECT_EQ(error(text), fmt::format("{}: not valid UTF-8 (byte {}, 0x{:02X}); save the URDF as "
                                       "UTF-8",
                                       file, name, static_cast<unsigned char>(bad[0])));
  }
  std::string with_nul = good;
  with_nul.insert(name, 1, '\0');
  EXPECT_EQ(
      error(with_nul),
      fmt::format("{}: a NUL byte (byte {}); a URDF is XML text, which holds none", file, name));
  // Of a NUL and an invalid byte, the first is named.
  std::string nul_then_invalid = with_nul;
  nul_then_invalid.insert(name + 3, "\xFF");
  EXPECT_EQ(
      error(nul_then_invalid),
      fmt::format("{}: a NUL byte (byte {}); a URDF is XML text, which holds none", file, name));
  std::string invalid_then_nul = good;
  invalid_then_nul.insert(name + 3, 1, '\0');
  invalid_then_nul.insert(name, "\xFF");
  EXPECT_EQ(error(invalid_then_nul),
            fmt::format("{}: not valid UTF-8 (byte {}, 0xFF); save the URDF as UTF-8", file, name));
  // UTF-8 of two, three and four bytes reads as before.
  std::string valid = good;
  valid.insert(good.find("  <link"),
               "  <!-- L\xC3\xB6"
               "ffel \xE2\x82\xAC \xF0\x9F\x9A\x9C -->\n");
  EXPECT_EQ(error(valid), "(no error)");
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
      "method: ptp2\nspace: joints\npoints: [[0.2, -0.6, -1.5], [0.6, 0.4, -3.0]]\n"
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
      "method: ptp2\npoints: [[0.2, -0.6, -1.5], [0.6, 0.4, -3.0]]\n"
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
  EXPECT_EQ(error_of("method: ptp2\npoints: [[0.2, -0.6, -1.5], [0.6, 0.4, -3.0]]\n"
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
      "points: [[0.2, -0.6, -1.5], [0.6, 0.4, -3.0]]\n"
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
  const exmo::ToolPose pose = kinematics.tool_from_joints(exmo::angles_from_urdf(machine, q));
  // The plane drops the lateral offsets below the boom: the tip's cab-frame y is the boom's.
  const Eigen::Isometry3d cab = chain_between(joints, q, "base_footprint", "cab");
  Eigen::Vector3d tip = cab_to(joints, q, "bucket_tip").translation();
  tip.y() = cab_to(joints, q, "boom").translation().y();
  const Eigen::Vector3d expected = cab * tip;
  EXPECT_NEAR((exmo::root_point(machine, Vec2(pose.x, pose.y)) - expected).norm(), 0.0, 1e-9);
  const Vec2 back = exmo::plane_point(machine, Vec2(expected.x(), expected.z()));
  EXPECT_NEAR(back.x(), pose.x, 1e-9);
  EXPECT_NEAR(back.y(), pose.y, 1e-9);
  // And the boom pin lies where the root chain puts it.
  EXPECT_NEAR(
      (machine.urdf_frame.origin - chain_between(joints, q, "base_footprint", "boom").translation())
          .norm(),
      0.0, 1e-12);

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

namespace {

const std::filesystem::path test_data = std::filesystem::path(EXMO_SOURCE_DIR) / "tests/data";

//! tests/data/zx200_like.urdf's joints: laid out as ROS excavators are, with a swing joint, a
//! dummy tilt joint about x above the boom, a pitch in every fixture origin, the arm about −y and
//! a dummy revolute tip joint about x.
std::vector<TestJoint> zx200_like() {
  return {
      {"base_joint", "fixed", "base_link", "track_link", {0.02, 0, 0.05}, {0, 0, 0.1}, {1, 0, 0}},
      {"swing_joint",
       "continuous",
       "track_link",
       "body_link",
       {0.1, -0.03, 1.12},
       {0, 0, 0.05},
       {0, 0, 1}},
      {"cab_tilt_joint",
       "revolute",
       "body_link",
       "cab_link",
       {0.05, 0, 0.02},
       {0, 0.02, 0},
       {1, 0, 0},
       -0.2,
       0.2,
       0.1},
      {"boom_joint",
       "revolute",
       "cab_link",
       "boom_link",
       {0.23, -0.04, 0.84},
       {0, 0.56, 0},
       {0, 1, 0},
       -1.137,
       -0.1,
       6.16},
      {"arm_joint",
       "revolute",
       "boom_link",
       "arm_link",
       {4.79, 0.011, 3.0},
       {0, 0.296, 0},
       {0, -1, 0},
       -2.687,
       -0.594,
       6.16},
      {"bucket_joint",
       "revolute",
       "arm_link",
       "bucket_link",
       {1.9, -0.024, 2.18},
       {0, -0.16, 0},
       {0, 1, 0},
       -0.622,
       2.372,
       6.16},
      {"bucket_end_joint",
       "revolute",
       "bucket_link",
       "bucket_end_link",
       {1.2, 0, 1},
       {0.1, 0, 0},
       {1, 0, 0},
       -3.14,
       3.14,
       0.5},
  };
}

std::string text_of(const std::filesystem::path& file) {
  std::ifstream in(file);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

//! A directory of its own for the running test (ctest runs the tests in parallel).
std::filesystem::path test_directory() {
  const auto directory =
      std::filesystem::path(testing::TempDir()) /
      ("exmo_ros_" + std::string(testing::UnitTest::GetInstance()->current_test_info()->name()));
  std::filesystem::create_directories(directory);
  return directory;
}

TEST(UrdfAsItIs, TheDataFixtureIsTheJointsTheTestsCompose) {
  const auto file = write_temp("exmo_zx200_like.urdf", urdf_text(zx200_like()));
  std::string composed = exmo::joint_machine_yaml(exmo::import_urdf(file));
  const std::string from_data =
      exmo::joint_machine_yaml(exmo::import_urdf(test_data / "zx200_like.urdf"));
  for (const auto& [written, data] :
       {std::pair<std::string, std::string>{"exmo_zx200_like.urdf", "zx200_like.urdf"},
        {"test_excavator", "zx200_like"}}) {
    composed.replace(composed.find(written), written.size(), data);
  }
  EXPECT_EQ(composed, from_data);
}

TEST(UrdfAsItIs, DummyJointsAboveTheBoomAndBelowTheBucketAreHeldAtZero) {
  const exmo::UrdfImport imported = exmo::import_urdf_report(test_data / "zx200_like.urdf");
  const exmo::Machine& machine = imported.machine;
  EXPECT_EQ(machine.joints[0].urdf_joint, "boom_joint");
  EXPECT_EQ(machine.joints[1].urdf_joint, "arm_joint");
  EXPECT_EQ(machine.joints[2].urdf_joint, "bucket_joint");
  EXPECT_EQ(imported.held_joints,
            (std::vector<std::string>{"swing_joint", "cab_tilt_joint", "bucket_end_joint"}));
  ASSERT_FALSE(imported.notes.empty());
  const std::string& held = imported.notes.front();
  EXPECT_EQ(held.rfind("holds at 0 the movable joints that are not the fixture's: swing_joint "
                       "(continuous about (0.000000, 0.000000, 1.000000), above the boom), "
                       "cab_tilt_joint (revolute about (",
                       0),
            0u)
      << held;
  EXPECT_NE(held.find("), above the boom), bucket_end_joint (revolute about ("), std::string::npos)
      << held;
  EXPECT_NE(held.find("), below the bucket)"), std::string::npos) << held;
  // The arm turns about −y (θ = +q), boom and bucket about +y (θ = −q).
  EXPECT_EQ(machine.joints[0].urdf_sign, -1.0);
  EXPECT_EQ(machine.joints[1].urdf_sign, 1.0);
  EXPECT_EQ(machine.joints[2].urdf_sign, -1.0);

  // Named, the three joints give the same machine with the dummies still there (issue 15: the
  // message used to blame the named joints).
  exmo::UrdfImportOptions named;
  named.boom_joint = "boom_joint";
  named.arm_joint = "arm_joint";
  named.bucket_joint = "bucket_joint";
  EXPECT_EQ(exmo::joint_machine_yaml(exmo::import_urdf(test_data / "zx200_like.urdf", named)),
            exmo::joint_machine_yaml(machine));
  named.boom_joint = "arm_joint";
  named.arm_joint = "boom_joint";
  EXPECT_NE(import_error(text_of(test_data / "zx200_like.urdf"), named, "exmo_zx_swapped.urdf")
                .find("joint 'arm_joint' (--boom-joint) is not above 'boom_joint' (--arm-joint): "
                      "the movable joints up from the tip link 'bucket_end_link' are "
                      "bucket_end_joint, bucket_joint, arm_joint, boom_joint, cab_tilt_joint, "
                      "swing_joint"),
            std::string::npos);
}

TEST(UrdfAsItIs, FourJointsAboutTheAxisAreAmbiguousUntilOneIsNamed) {
  auto joints = zx200_like();
  joints[6].axis = {0, 1, 0};  // the tip joint about y as well, and not rolled
  joints[6].rpy = {0, 0, 0};
  const std::string text = urdf_text(joints);
  EXPECT_NE(import_error(text, {}, "exmo_zx_four.urdf")
                .find("cannot tell the boom, arm and bucket: the movable joints "
                      "bucket_end_joint, bucket_joint, arm_joint, boom_joint above the tip link "
                      "'bucket_end_link' turn about one axis; name them with --boom-joint, "
                      "--arm-joint and --bucket-joint"),
            std::string::npos);
  exmo::UrdfImportOptions bucket;
  bucket.bucket_joint = "bucket_joint";
  const auto file = write_temp("exmo_zx_four_named.urdf", text);
  const exmo::UrdfImport imported = exmo::import_urdf_report(file, bucket);
  EXPECT_EQ(imported.machine.joints[0].urdf_joint, "boom_joint");
  EXPECT_EQ(imported.held_joints.back(), "bucket_end_joint");
  // A named joint that leaves no room above it for the others.
  exmo::UrdfImportOptions high;
  high.bucket_joint = "boom_joint";
  EXPECT_NE(import_error(text, high, "exmo_zx_four_high.urdf")
                .find("joint 'boom_joint' (--bucket-joint) leaves no room for the other fixture "
                      "joints among the movable joints about its axis"),
            std::string::npos);
  // A tilted bucket: no three joints share an axis, and the message lists each one's.
  auto tilted = zx200_like();
  tilted[5].axis = {0.0, 0.2, 1.0};
  const std::string not_planar = import_error(urdf_text(tilted), {}, "exmo_zx_tilted.urdf");
  EXPECT_NE(not_planar.find("no three movable joints above the tip link 'bucket_end_link' turn "
                            "about one axis, as a planar boom, arm and bucket do; up from the "
                            "tip, in the root link 'base_link' with every joint at zero: "
                            "bucket_end_joint about ("),
            std::string::npos)
      << not_planar;
}

TEST(UrdfAsItIs, ForwardKinematicsOnUrdfJointPositionsMatchesTheChain) {
  const auto joints = zx200_like();
  const exmo::Machine machine = exmo::load_machine_file(
      write_temp("exmo_zx_fk.yaml",
                 exmo::joint_machine_yaml(exmo::import_urdf(test_data / "zx200_like.urdf"))));
  ASSERT_TRUE(exmo::in_urdf_positions(machine));
  const exmo::Kinematics kinematics(machine);
  std::mt19937 random(15);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int n = 0; n < 300; ++n) {
    Vec3 q;
    for (int i = 0; i < 3; ++i) {
      q[i] = joints[3 + i].lower + (joints[3 + i].upper - joints[3 + i].lower) * unit(random);
    }
    ASSERT_EQ(exmo::urdf_position_fault(machine, q), "");
    const exmo::ToolPose pose = kinematics.tool_from_joints(exmo::angles_from_urdf(machine, q));
    const Eigen::Vector3d boom_pin =
        chain_between(joints, q, "cab_link", "boom_link").translation();
    const Eigen::Vector3d tip =
        chain_between(joints, q, "cab_link", "bucket_end_link").translation();
    EXPECT_NEAR(pose.x, tip.x() - boom_pin.x(), 1e-9);
    EXPECT_NEAR(pose.y, tip.z() - boom_pin.z(), 1e-9);
    // In the root link: the plane's point with the boom's lateral offset.
    Eigen::Vector3d in_cab = tip;
    in_cab.y() = boom_pin.y();
    const Eigen::Vector3d expected = chain_between(joints, q, "base_link", "cab_link") * in_cab;
    EXPECT_NEAR((exmo::root_point(machine, Vec2(pose.x, pose.y)) - expected).norm(), 0.0, 1e-9);
    EXPECT_NEAR((exmo::urdf_positions(machine, exmo::angles_from_urdf(machine, q)) - q).norm(), 0.0,
                1e-12);
  }
  EXPECT_EQ(exmo::urdf_position_fault(machine, Vec3(0.05, -1.0, 0.0)),
            "boom_joint 0.05 rad is outside its limits [-1.137, -0.1] rad");
}

TEST(UrdfAsItIs, FkAndIkTakeAndGiveUrdfJointPositions) {
  const auto directory = test_directory();
  const auto machine_file = directory / "zx.yaml";
  const auto import =
      exmo::testing::run_cli("machine import-urdf " + (test_data / "zx200_like.urdf").string() +
                             " --out " + machine_file.string());
  ASSERT_EQ(import.exit_code, 0) << import.err;
  EXPECT_NE(import.out.find("  holds at 0 the movable joints that are not the fixture's: "),
            std::string::npos)
      << import.out;
  const auto joints = zx200_like();
  const Vec3 q(-0.6, -1.5, 1.0);
  const auto fk = exmo::testing::run_cli("fk --machine " + machine_file.string() +
                                         " --joints -0.6,-1.5,1.0 --urdf-frame --json");
  ASSERT_EQ(fk.exit_code, 0) << fk.err;
  const auto pose = nlohmann::json::parse(fk.out);
  EXPECT_EQ(pose["joints"][0].get<double>(), -0.6);
  EXPECT_NEAR(pose["joints"][1].get<double>(), -1.5, 1e-15);
  EXPECT_EQ(pose["joint_names"][2], "bucket_joint");
  EXPECT_EQ(pose["tip_frame"], "base_link");
  const Eigen::Vector3d boom_pin = chain_between(joints, q, "cab_link", "boom_link").translation();
  Eigen::Vector3d tip = chain_between(joints, q, "cab_link", "bucket_end_link").translation();
  tip.y() = boom_pin.y();
  const Eigen::Vector3d expected = chain_between(joints, q, "base_link", "cab_link") * tip;
  EXPECT_NEAR(pose["tip"][0].get<double>(), expected.x(), 1e-9);
  EXPECT_NEAR(pose["tip"][1].get<double>(), expected.z(), 1e-9);
  EXPECT_NEAR(pose["tip_y"].get<double>(), expected.y(), 1e-9);

  const auto ik = exmo::testing::run_cli(fmt::format(
      "ik --machine {} --urdf-frame --tip {:.12f},{:.12f} --bucket-angle {:.12f} --json",
      machine_file.string(), expected.x(), expected.z(), pose["bucket_angle"].get<double>()));
  ASSERT_EQ(ik.exit_code, 0) << ik.err;
  const auto back = nlohmann::json::parse(ik.out);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(back["joints"][i].get<double>(), q[i], 1e-8);

  const auto outside =
      exmo::testing::run_cli("fk --machine " + machine_file.string() + " --joints 0.05,-1.5,1.0");
  EXPECT_EQ(outside.exit_code, 2);
  EXPECT_EQ(outside.err,
            "exmo: --joints: boom_joint 0.05 rad is outside its limits [-1.137, -0.1] rad\n");
  const auto preset =
      exmo::testing::run_cli("fk --machine exact --joints 0.5,-1.5,-1 --urdf-frame");
  EXPECT_EQ(preset.exit_code, 2);
  EXPECT_NE(preset.err.find("machine 'eXact arm' has no urdf_frame"), std::string::npos)
      << preset.err;
}

TEST(MoveItJointLimits, ReplaceTheUrdfsAndSayWhatIsMissing) {
  exmo::UrdfImportOptions options;
  options.joint_limits = test_data / "zx200_like_joint_limits.yaml";
  const exmo::UrdfImport imported =
      exmo::import_urdf_report(test_data / "zx200_like.urdf", options);
  const exmo::Machine& machine = imported.machine;
  EXPECT_DOUBLE_EQ(machine.joints[0].max_speed, 0.45);
  EXPECT_DOUBLE_EQ(machine.joints[0].max_acceleration, 0.7);
  EXPECT_DOUBLE_EQ(machine.joints[1].max_speed, 1.1);
  EXPECT_EQ(machine.joints[1].max_acceleration, 0.0);  // switched off: 2.9 is not a limit
  EXPECT_DOUBLE_EQ(machine.joints[2].max_acceleration, 4.2);
  EXPECT_FALSE(machine.hydraulics.given);
  ASSERT_EQ(imported.notes.size(), 2u);
  EXPECT_EQ(imported.notes[1],
            "no acceleration limit for arm_joint (arm): " + options.joint_limits.string() +
                " has has_acceleration_limits: false for it. Add has_acceleration_limits: true "
                "and max_acceleration (rad/s2) under joint_limits.arm_joint in "
                "joint_limits.yaml, or give --max-acceleration b,a,k; until then every program "
                "on this machine must give limits.max_acceleration");

  // --max-acceleration stands over the file.
  options.max_acceleration = Vec3(0.5, 0.6, 0.7);
  const exmo::UrdfImport overridden =
      exmo::import_urdf_report(test_data / "zx200_like.urdf", options);
  EXPECT_DOUBLE_EQ(overridden.machine.joints[0].max_acceleration, 0.5);
  EXPECT_DOUBLE_EQ(overridden.machine.joints[1].max_acceleration, 0.6);
  EXPECT_EQ(overridden.notes.size(), 1u);  // only the held joints
  EXPECT_TRUE(overridden.machine.hydraulics.given);

  // Scaled by the default factors, and the bucket's position limits from the file.
  exmo::UrdfImportOptions scaled;
  scaled.joint_limits = test_data / "zx200_like_joint_limits_scaled.yaml";
  const exmo::UrdfImport full = exmo::import_urdf_report(test_data / "zx200_like.urdf", scaled);
  EXPECT_DOUBLE_EQ(full.machine.joints[0].max_speed, 0.225);
  EXPECT_DOUBLE_EQ(full.machine.joints[0].max_acceleration, 0.2);
  EXPECT_DOUBLE_EQ(full.machine.joints[1].max_acceleration, 0.5);
  EXPECT_DOUBLE_EQ(full.machine.joints[2].max_speed, 3.08);  // the URDF's 6.16, scaled
  EXPECT_DOUBLE_EQ(full.machine.joints[2].max_acceleration, 1.0);
  EXPECT_TRUE(full.machine.hydraulics.given);
  EXPECT_EQ(full.notes.size(), 1u);
  const Vec3 low = exmo::urdf_positions(full.machine, full.machine.min_coordinates());
  const Vec3 high = exmo::urdf_positions(full.machine, full.machine.max_coordinates());
  EXPECT_NEAR(std::min(low[2], high[2]), -0.5, 1e-12);
  EXPECT_NEAR(std::max(low[2], high[2]), 2.0, 1e-12);

  // Without a file, every joint is reported.
  const exmo::UrdfImport bare = exmo::import_urdf_report(test_data / "zx200_like.urdf");
  ASSERT_EQ(bare.notes.size(), 4u);
  EXPECT_NE(bare.notes[1].find("no acceleration limit for boom_joint (boom): URDF has none and "
                               "no --joint-limits file was given."),
            std::string::npos)
      << bare.notes[1];
}

TEST(MoveItJointLimits, ABadFileNamesTheKey) {
  const auto directory = test_directory();
  const auto error_of = [&](const std::string& yaml) {
    exmo::UrdfImportOptions options;
    options.joint_limits = directory / "joint_limits.yaml";
    std::ofstream(options.joint_limits) << yaml;
    try {
      exmo::import_urdf(test_data / "zx200_like.urdf", options);
    } catch (const exmo::UrdfError& error) {
      return std::string(error.what());
    }
    return std::string("(no error)");
  };
  const std::string no_velocity =
      error_of("joint_limits:\n  boom_joint:\n    has_velocity_limits: true\n");
  EXPECT_NE(no_velocity.find("joint_limits.boom_joint.max_velocity: has_velocity_limits is true, "
                             "so max_velocity is needed"),
            std::string::npos)
      << no_velocity;
  const std::string not_bool =
      error_of("joint_limits:\n  boom_joint: {has_acceleration_limits: maybe}\n");
  EXPECT_NE(not_bool.find("joint_limits.boom_joint.has_acceleration_limits: expected true or "
                          "false"),
            std::string::npos)
      << not_bool;
  const std::string factor = error_of("default_velocity_scaling_factor: 1.5\njoint_limits: {}\n");
  EXPECT_NE(factor.find("default_velocity_scaling_factor: must be in (0, 1], got 1.5"),
            std::string::npos)
      << factor;
  EXPECT_NE(error_of("joint_limits:\n  boom_joint: {max_speed: 1}\n").find("max_speed"),
            std::string::npos);
  EXPECT_EQ(error_of("joint_limits:\n  boom_joint: {has_velocity_limits: false}\n"), "(no error)");

  const auto help = exmo::testing::run_cli("machine import-urdf --help");
  EXPECT_NE(help.out.find("a joint with neither has none"), std::string::npos) << help.out;
}

//! Imports the fixture with full limits and plans a PTP2 program in URDF joint positions on it.
struct ZxPlan {
  std::filesystem::path directory;
  exmo::Plan plan;
};

ZxPlan plan_on_zx(const std::string& points) {
  const auto directory = test_directory();
  exmo::UrdfImportOptions options;
  options.joint_limits = test_data / "zx200_like_joint_limits_scaled.yaml";
  std::ofstream(directory / "zx.yaml")
      << exmo::joint_machine_yaml(exmo::import_urdf(test_data / "zx200_like.urdf", options));
  const std::string program = "machine: zx.yaml\nmethod: ptp2\nspace: joints\npoints: " + points +
                              "\ninterpolation: cubic\ntiming: {mode: time_optimal}\n";
  std::ofstream(directory / "program.yaml") << program;
  return {directory, exmo::plan(exmo::load_program(directory / "program.yaml"))};
}

TEST(UrdfAsItIs, Ptp2JointNodesAndSetpointsCsvAreUrdfPositions) {
  const ZxPlan zx = plan_on_zx("[[-0.6, -1.5, 1.0], [-0.3, -1.0, 0.2]]");
  const exmo::Machine& machine = zx.plan.machine;
  const Vec3 first = exmo::urdf_positions(machine, zx.plan.table.rows.front().q);
  const Vec3 last = exmo::urdf_positions(machine, zx.plan.table.rows.back().q);
  EXPECT_NEAR((first - Vec3(-0.6, -1.5, 1.0)).norm(), 0.0, 1e-9);
  EXPECT_NEAR((last - Vec3(-0.3, -1.0, 0.2)).norm(), 0.0, 1e-9);
  exmo::write_plan(zx.plan, zx.directory / "plan");  // beside the program, in its own folder
  std::ifstream csv(zx.directory / "plan" / "setpoints.csv");
  std::string header, row;
  std::getline(csv, header);
  std::getline(csv, row);
  double t = 0, b = 0, a = 0, k = 0;
  ASSERT_EQ(std::sscanf(row.c_str(), "%lf,%lf,%lf,%lf", &t, &b, &a, &k), 4);
  EXPECT_NEAR(b, -0.6, 1e-9);
  EXPECT_NEAR(a, -1.5, 1e-9);
  EXPECT_NEAR(k, 1.0, 1e-9);

  const std::string bad =
      "machine: zx.yaml\nmethod: ptp2\nspace: joints\n"
      "points: [[-0.6, -1.5, 1.0], [0.05, -1.0, 0.2]]\n"
      "timing: {mode: time_optimal}\n";
  try {
    exmo::parse_program(bad, zx.directory, "bad.yaml");
    FAIL() << "no error";
  } catch (const exmo::ProgramError& error) {
    EXPECT_NE(std::string(error.what())
                  .find("points[1]: nodal point 1: boom_joint 0.05 rad is outside its limits "
                        "[-1.137, -0.1] rad"),
              std::string::npos)
        << error.what();
  }
}

std::string error_of_controller(const std::filesystem::path& file, const std::string& name) {
  try {
    exmo::controller_joints(file, name);
  } catch (const exmo::Error& error) {
    return error.what();
  }
  return "(no error)";
}

TEST(RosExport, FiveJointsInTheControllersOrderWithTheOthersHeld) {
  const ZxPlan zx = plan_on_zx("[[-0.6, -1.5, 1.0], [-0.3, -1.0, 0.2]]");
  exmo::TrajectoryOptions options;
  options.joint_names =
      exmo::controller_joints(test_data / "zx200_like_controllers.yaml", "upper_arm_controller");
  ASSERT_EQ(options.joint_names, (std::vector<std::string>{"swing_joint", "boom_joint", "arm_joint",
                                                           "bucket_joint", "bucket_end_joint"}));
  options.hold["swing_joint"] = 0.25;
  const exmo::JointTrajectory trajectory =
      exmo::joint_trajectory(zx.plan.table, zx.plan.machine, options);
  const YAML::Node message = YAML::Load(exmo::ros_yaml(trajectory));
  EXPECT_EQ(message["joint_names"].as<std::vector<std::string>>(), options.joint_names);
  const YAML::Node points = message["points"];
  ASSERT_EQ(points.size(), zx.plan.table.rows.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    const auto positions = points[k]["positions"].as<std::vector<double>>();
    const auto velocities = points[k]["velocities"].as<std::vector<double>>();
    ASSERT_EQ(positions.size(), 5u);
    ASSERT_EQ(points[k]["accelerations"].size(), 5u);
    EXPECT_EQ(positions[0], 0.25);
    EXPECT_EQ(positions[4], 0.0);
    EXPECT_EQ(velocities[0], 0.0);
    EXPECT_EQ(velocities[4], 0.0);
    const Vec3 q = exmo::urdf_positions(zx.plan.machine, zx.plan.table.rows[k].q);
    for (int i = 0; i < 3; ++i) EXPECT_DOUBLE_EQ(positions[1 + i], q[i]);
  }

  const auto error_of = [&](const exmo::TrajectoryOptions& bad) {
    try {
      exmo::joint_trajectory(zx.plan.table, zx.plan.machine, bad);
    } catch (const exmo::Error& error) {
      return std::string(error.what());
    }
    return std::string("(no error)");
  };
  exmo::TrajectoryOptions lacking;
  lacking.joint_names = {"swing_joint", "boom_joint", "bucket_joint"};
  EXPECT_EQ(error_of(lacking),
            "--joint-names: lacks 'arm_joint', which the plan drives (the plan's joints are "
            "boom_joint, arm_joint, bucket_joint)");
  exmo::TrajectoryOptions twice = options;
  twice.joint_names.push_back("boom_joint");
  EXPECT_EQ(error_of(twice), "--joint-names: 'boom_joint' is named twice");
  exmo::TrajectoryOptions planned = options;
  planned.hold["arm_joint"] = 1.0;
  EXPECT_EQ(error_of(planned), "--hold: 'arm_joint' is planned by exmo, so it cannot be held");
  exmo::TrajectoryOptions stranger = options;
  stranger.hold["track_joint"] = 1.0;
  EXPECT_EQ(error_of(stranger), "--hold: 'track_joint' is not among the trajectory's joints");

  EXPECT_NE(error_of_controller(test_data / "zx200_like_controllers.yaml", "")
                .find("2 controllers list joints (upper_arm_controller, bucket_only_controller); "
                      "name one as FILE:NAME"),
            std::string::npos);
  EXPECT_NE(error_of_controller(test_data / "zx200_like_controllers.yaml", "arm_controller")
                .find("no controller 'arm_controller' with ros__parameters: joints:"),
            std::string::npos);
}

//! The controller's cubic (ROS's Hermite segment) through the kept points, at time t.
void interpolate(const YAML::Node& points, double t, std::vector<double>& p,
                 std::vector<double>& v) {
  const auto time_of = [&](std::size_t k) {
    return points[k]["time_from_start"]["sec"].as<double>() +
           points[k]["time_from_start"]["nanosec"].as<double>() * 1e-9;
  };
  std::size_t b = 1;
  while (b + 1 < points.size() && time_of(b) < t) ++b;
  const std::size_t a = b - 1;
  const double h = time_of(b) - time_of(a), s = (t - time_of(a)) / h;
  const auto pa = points[a]["positions"].as<std::vector<double>>();
  const auto pb = points[b]["positions"].as<std::vector<double>>();
  const auto va = points[a]["velocities"].as<std::vector<double>>();
  const auto vb = points[b]["velocities"].as<std::vector<double>>();
  p.assign(pa.size(), 0.0);
  v.assign(pa.size(), 0.0);
  for (std::size_t j = 0; j < pa.size(); ++j) {
    // p(s) = c0 + c1 s + c2 s² + c3 s³ with p(0), p(1) and the slopes h·v at both ends.
    const double c0 = pa[j], c1 = h * va[j];
    const double c2 = 3 * (pb[j] - pa[j]) - 2 * h * va[j] - h * vb[j];
    const double c3 = -2 * (pb[j] - pa[j]) + h * va[j] + h * vb[j];
    p[j] = c0 + s * (c1 + s * (c2 + s * c3));
    v[j] = (c1 + s * (2 * c2 + s * 3 * c3)) / h;
  }
}

TEST(RosExport, ThinnedPointsKeepTheControllersCubicWithinTheTolerance) {
  const ZxPlan zx = plan_on_zx("[[-0.6, -1.5, 1.0], [-0.3, -1.0, 0.2], [-0.9, -2.2, 1.8]]");
  exmo::TrajectoryOptions options;
  options.joint_names = {"swing_joint", "boom_joint", "arm_joint", "bucket_joint",
                         "bucket_end_joint"};
  const exmo::JointTrajectory full =
      exmo::joint_trajectory(zx.plan.table, zx.plan.machine, options);
  for (const double tolerance : {1e-3, 1e-5}) {
    options.waypoint_tolerance = tolerance;
    const exmo::JointTrajectory thinned =
        exmo::joint_trajectory(zx.plan.table, zx.plan.machine, options);
    const YAML::Node points = YAML::Load(exmo::ros_yaml(thinned))["points"];
    EXPECT_LT(points.size(), full.points.size() / 4) << tolerance;
    EXPECT_EQ(thinned.table_points, full.points.size());
    EXPECT_EQ(points[0]["accelerations"].size(), 0u);  // so the controller takes the cubic
    double worst = 0.0;
    std::vector<double> p, v;
    for (const auto& point : full.points) {
      const double t = point.time_from_start.sec + point.time_from_start.nanosec * 1e-9;
      interpolate(points, t, p, v);
      for (std::size_t j = 0; j < p.size(); ++j) {
        worst = std::max(
            {worst, std::abs(p[j] - point.positions[j]), std::abs(v[j] - point.velocities[j])});
      }
    }
    EXPECT_LE(worst, tolerance * (1 + 1e-9)) << tolerance;
    EXPECT_NEAR(thinned.max_deviation, worst, tolerance * 1e-6) << tolerance;
    EXPECT_GT(worst, 0.0);
  }
  options.waypoint_tolerance = -1.0;
  EXPECT_THROW(exmo::joint_trajectory(zx.plan.table, zx.plan.machine, options), exmo::Error);
}

TEST(RosExport, ThePlanCommandWritesForTheController) {
  const ZxPlan zx = plan_on_zx("[[-0.6, -1.5, 1.0], [-0.3, -1.0, 0.2]]");
  const std::string out = (zx.directory / "out").string();
  const auto plan = exmo::testing::run_cli(
      "plan " + (zx.directory / "program.yaml").string() + " --out " + out +
      " --format ros --controller " + (test_data / "zx200_like_controllers.yaml").string() +
      ":upper_arm_controller --hold swing_joint=0.1 --waypoint-tolerance 0.001");
  ASSERT_EQ(plan.exit_code, 0) << plan.err;
  EXPECT_NE(plan.out.find("trajectory: " + out + "/trajectory.yaml, 5 joints, "), std::string::npos)
      << plan.out;
  EXPECT_NE(plan.out.find(", the controller's cubic within "), std::string::npos) << plan.out;
  const YAML::Node message = YAML::LoadFile(out + "/trajectory.yaml");
  EXPECT_EQ(message["joint_names"].size(), 5u);
  EXPECT_EQ(message["points"][0]["positions"][0].as<double>(), 0.1);

  const auto lacking =
      exmo::testing::run_cli("plan " + (zx.directory / "program.yaml").string() + " --out " + out +
                             " --format ros --joint-names swing_joint,boom_joint");
  EXPECT_EQ(lacking.exit_code, 2);
  EXPECT_EQ(lacking.err,
            "exmo: --joint-names: lacks 'arm_joint', which the plan drives (the plan's joints "
            "are boom_joint, arm_joint, bucket_joint)\n");
  const auto no_format = exmo::testing::run_cli("plan " + (zx.directory / "program.yaml").string() +
                                                " --out " + out + " --hold swing_joint=1");
  EXPECT_EQ(no_format.exit_code, 2);
  EXPECT_NE(no_format.err.find("give --format ros or --format json"), std::string::npos);
}

}  // namespace

namespace {

TEST(UrdfAsItIs, PlanCurrentIsAUrdfPosition) {
  const ZxPlan zx = plan_on_zx("[[-0.6, -1.5, 1.0], [-0.3, -1.0, 0.2]]");
  std::ofstream(zx.directory / "from_current.yaml")
      << "machine: zx.yaml\nmethod: ptp2\nspace: joints\nstart: current\n"
         "points: [[-0.3, -1.0, 0.2]]\ntiming: {mode: time_optimal}\n";
  const std::string out = (zx.directory / "current").string();
  const auto plan = exmo::testing::run_cli("plan " + (zx.directory / "from_current.yaml").string() +
                                           " --current -0.6,-1.5,1.0 --out " + out);
  ASSERT_EQ(plan.exit_code, 0) << plan.err;
  std::ifstream csv(out + "/setpoints.csv");
  std::string header, row;
  std::getline(csv, header);
  std::getline(csv, row);
  double t = 0, b = 0, a = 0, k = 0;
  ASSERT_EQ(std::sscanf(row.c_str(), "%lf,%lf,%lf,%lf", &t, &b, &a, &k), 4);
  EXPECT_NEAR(b, -0.6, 1e-9);
  EXPECT_NEAR(a, -1.5, 1e-9);
  EXPECT_NEAR(k, 1.0, 1e-9);
}

}  // namespace
