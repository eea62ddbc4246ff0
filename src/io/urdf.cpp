#include "exmo/io/urdf.hpp"

#include <console_bridge/console.h>
#include <fmt/format.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <string_view>
#include <vector>

#include "exmo/core/kinematics.hpp"
#include "exmo/io/utf8.hpp"
#include "io/yaml_reader.hpp"

namespace exmo {
namespace {

//! rad; joint axes this close to parallel count as parallel (URDF files carry rounded angles).
constexpr double axis_tolerance = 1e-6;
//! m; joints this close in the plane coincide.
constexpr double length_tolerance = 1e-9;

//! Keeps urdfdom's log messages during a parse (it reports a malformed file there, not by an
//! exception), so that the error reaches the user as one line.
class CapturedLog : public console_bridge::OutputHandler {
 public:
  CapturedLog() { console_bridge::useOutputHandler(this); }
  ~CapturedLog() override { console_bridge::restorePreviousOutputHandler(); }
  CapturedLog(const CapturedLog&) = delete;
  CapturedLog& operator=(const CapturedLog&) = delete;
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR && first_error.empty()) {
      first_error = text;
    }
  }
  std::string first_error;
};

Eigen::Isometry3d isometry(const urdf::Pose& pose) {
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();
  transform.translate(Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z));
  transform.rotate(
      Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z));
  return transform;
}

std::string_view type_name(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE:
      return "revolute";
    case urdf::Joint::CONTINUOUS:
      return "continuous";
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    case urdf::Joint::FIXED:
      return "fixed";
    default:
      return "unknown";
  }
}

//! The joints from `link` up to the root, nearest first.
std::vector<urdf::JointConstSharedPtr> joints_above(urdf::LinkConstSharedPtr link) {
  std::vector<urdf::JointConstSharedPtr> joints;
  for (; link && link->parent_joint; link = link->getParent()) joints.push_back(link->parent_joint);
  return joints;
}

std::vector<urdf::JointConstSharedPtr> movable(const std::vector<urdf::JointConstSharedPtr>& all) {
  std::vector<urdf::JointConstSharedPtr> joints;
  for (const auto& joint : all) {
    if (joint->type != urdf::Joint::FIXED) joints.push_back(joint);
  }
  return joints;
}

//! The leaf link with the most movable joints above it: the bucket's tip in an excavator.
std::string find_tip_link(const urdf::ModelInterface& model, const std::string& file) {
  std::vector<urdf::LinkSharedPtr> links;
  model.getLinks(links);
  std::size_t most = 0;
  std::vector<std::string> deepest;
  for (const auto& link : links) {
    if (!link->child_joints.empty()) continue;
    const std::size_t count = movable(joints_above(link)).size();
    if (count > most) deepest.clear();
    if (count >= most) {
      most = count;
      deepest.push_back(link->name);
    }
  }
  if (deepest.size() != 1) {
    std::string names;
    for (const auto& name : deepest) names += (names.empty() ? "" : ", ") + name;
    throw UrdfError(fmt::format(
        "{}: cannot tell the bucket's tip: the leaf links {} have {} movable joints above them "
        "each; name it with --tip-link",
        file, names, most));
  }
  return deepest.front();
}

std::string vector_text(const Eigen::Vector3d& v) {
  return fmt::format("({:.6f}, {:.6f}, {:.6f})", v.x(), v.y(), v.z());
}

double wrap(double angle) { return std::remainder(angle, 2.0 * std::numbers::pi); }

//! URDF's roll, pitch, yaw of a rotation (R = Rz(yaw)·Ry(pitch)·Rx(roll)).
Eigen::Vector3d rpy_of(const Eigen::Matrix3d& r) {
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  if (std::abs(r(2, 0)) > 1.0 - 1e-12) {
    return {0.0, pitch, std::atan2(-r(0, 1), r(1, 1))};  // gimbal lock: the yaw takes the roll
  }
  return {std::atan2(r(2, 1), r(2, 2)), pitch, std::atan2(r(1, 0), r(0, 0))};
}

//! A joint's axis in the root link, with every joint at zero; zero for a zero axis.
Eigen::Vector3d axis_in_root(const std::vector<urdf::JointConstSharedPtr>& chain,
                             const urdf::JointConstSharedPtr& joint) {
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();
  for (auto above = chain.rbegin(); above != chain.rend(); ++above) {
    transform = transform * isometry((*above)->parent_to_joint_origin_transform);
    if (*above == joint) break;
  }
  const Eigen::Vector3d local(joint->axis.x, joint->axis.y, joint->axis.z);
  return local.norm() > 0.0 ? Eigen::Vector3d(transform.linear() * local.normalized())
                            : Eigen::Vector3d::Zero();
}

bool rotational(const urdf::Joint& joint) {
  return joint.type == urdf::Joint::REVOLUTE || joint.type == urdf::Joint::CONTINUOUS;
}

bool parallel(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return a.norm() > 0.0 && b.norm() > 0.0 && a.cross(b).norm() <= axis_tolerance;
}

std::string names_of(const std::vector<urdf::JointConstSharedPtr>& joints) {
  std::string text;
  for (const auto& joint : joints) text += (text.empty() ? "" : ", ") + joint->name;
  return text.empty() ? "none" : text;
}

//! The boom, arm and bucket joints of the chain, and its other movable joints, held at zero.
struct Fixture {
  std::array<urdf::JointConstSharedPtr, 3> joints;
  std::vector<urdf::JointConstSharedPtr> held;  //!< up from the tip
};

//! Picks the fixture's joints among the movable joints above the tip (`moving`, up from the tip):
//! the named ones, else three that turn about one axis, consecutive among those that do.
Fixture select_fixture(const urdf::ModelInterface& model,
                       const std::vector<urdf::JointConstSharedPtr>& chain,
                       const std::vector<urdf::JointConstSharedPtr>& moving,
                       const UrdfImportOptions& options, const std::string& file,
                       const std::string& tip) {
  constexpr std::array<const char*, 3> flags{"--boom-joint", "--arm-joint", "--bucket-joint"};
  const std::array<const std::string*, 3> requested{&options.boom_joint, &options.arm_joint,
                                                    &options.bucket_joint};
  const std::string root = chain.empty() ? tip : chain.back()->parent_link_name;
  std::string up_from_tip;  // each movable joint and its axis, for the messages
  for (const auto& joint : moving) {
    up_from_tip += fmt::format("{}{} about {}", up_from_tip.empty() ? "" : ", ", joint->name,
                               vector_text(axis_in_root(chain, joint)));
  }
  const auto position = [&](const urdf::JointConstSharedPtr& joint) {
    return static_cast<std::size_t>(std::find(moving.begin(), moving.end(), joint) -
                                    moving.begin());
  };

  Fixture fixture;
  int named = 0;
  for (int i = 0; i < 3; ++i) {
    const std::string& wanted = *requested[i];
    if (wanted.empty()) continue;
    const urdf::JointConstSharedPtr joint = model.getJoint(wanted);
    if (!joint)
      throw UrdfError(fmt::format("{}: no joint named '{}' ({})", file, wanted, flags[i]));
    if (std::find(chain.begin(), chain.end(), joint) == chain.end()) {
      throw UrdfError(fmt::format(
          "{}: joint '{}' ({}) is not above the tip link '{}' (the movable joints up from the tip "
          "are {})",
          file, wanted, flags[i], tip, names_of(moving)));
    }
    if (joint->type != urdf::Joint::REVOLUTE) {
      throw UrdfError(fmt::format(
          "{}: joint '{}' ({}) is of type {}, not revolute: exmo needs revolute joints with limits",
          file, wanted, name(drives[i]), type_name(joint->type)));
    }
    fixture.joints[i] = joint;
    ++named;
  }

  if (named == 3) {
    for (int i = 0; i < 2; ++i) {
      if (position(fixture.joints[i]) <= position(fixture.joints[i + 1])) {
        throw UrdfError(fmt::format(
            "{}: joint '{}' ({}) is not above '{}' ({}): the movable joints up from the tip link "
            "'{}' are {}",
            file, fixture.joints[i]->name, flags[i], fixture.joints[i + 1]->name, flags[i + 1], tip,
            names_of(moving)));
      }
    }
  } else {
    // The joints about the chain's axis: a named joint's, else the axis most joints share.
    std::vector<urdf::JointConstSharedPtr> about_axis;
    const auto joints_about = [&](const Eigen::Vector3d& axis) {
      std::vector<urdf::JointConstSharedPtr> joints;
      for (const auto& joint : moving) {
        if (rotational(*joint) && parallel(axis_in_root(chain, joint), axis)) {
          joints.push_back(joint);
        }
      }
      return joints;
    };
    int reference = -1;
    for (int i = 0; i < 3 && reference < 0; ++i) {
      if (fixture.joints[i]) reference = i;
    }
    if (reference >= 0) {
      about_axis = joints_about(axis_in_root(chain, fixture.joints[reference]));
    } else {
      std::size_t tied = 0;
      for (const auto& joint : moving) {
        if (!rotational(*joint)) continue;
        const auto group = joints_about(axis_in_root(chain, joint));
        if (group.size() > about_axis.size()) {
          about_axis = group;
          tied = 0;
        } else if (group.size() == about_axis.size() && group != about_axis) {
          ++tied;
        }
      }
      if (moving.size() < 3) {
        const int missing = 2 - static_cast<int>(moving.size());
        throw UrdfError(fmt::format(
            "{}: the tip link '{}' has {} movable joints above it ({}); the {} needs a joint of "
            "its own above the {}",
            file, tip, moving.size(), names_of(moving), name(drives[missing]),
            missing == 2 ? "tip" : std::string(name(drives[missing + 1]))));
      }
      if (about_axis.size() < 3) {
        throw UrdfError(fmt::format(
            "{}: no three movable joints above the tip link '{}' turn about one axis, as a planar "
            "boom, arm and bucket do; up from the tip, in the root link '{}' with every joint at "
            "zero: {}",
            file, tip, root, up_from_tip));
      }
      if (about_axis.size() > 3 || tied > 0) {
        throw UrdfError(fmt::format(
            "{}: cannot tell the boom, arm and bucket: the movable joints {} above the tip link "
            "'{}' turn about one axis; name them with --boom-joint, --arm-joint and "
            "--bucket-joint",
            file, names_of(about_axis), tip));
      }
    }
    // Three consecutive joints about the axis, up from the tip: bucket, arm, boom.
    std::optional<std::ptrdiff_t> bucket_at;
    for (int i = 0; i < 3; ++i) {
      if (!fixture.joints[i]) continue;
      const auto at = std::find(about_axis.begin(), about_axis.end(), fixture.joints[i]);
      if (at == about_axis.end()) {
        throw UrdfError(fmt::format(
            "{}: joint '{}' ({}) turns about {}, not about the axis of '{}' ({}): the fixture is "
            "not planar",
            file, fixture.joints[i]->name, flags[i],
            vector_text(axis_in_root(chain, fixture.joints[i])), fixture.joints[reference]->name,
            flags[reference]));
      }
      const std::ptrdiff_t bucket = (at - about_axis.begin()) - (2 - i);
      if (bucket_at && *bucket_at != bucket) {
        throw UrdfError(fmt::format(
            "{}: the named joints are not consecutive among the movable joints about their axis "
            "(up from the tip link '{}': {}); name all three",
            file, tip, names_of(about_axis)));
      }
      bucket_at = bucket;
    }
    const std::ptrdiff_t first = bucket_at.value_or(0);
    if (first < 0 || first + 2 >= static_cast<std::ptrdiff_t>(about_axis.size())) {
      throw UrdfError(fmt::format(
          "{}: joint '{}' ({}) leaves no room for the other fixture joints among the movable "
          "joints about its axis (up from the tip link '{}': {})",
          file, fixture.joints[reference]->name, flags[reference], tip, names_of(about_axis)));
    }
    for (int i = 0; i < 3; ++i) fixture.joints[i] = about_axis[first + 2 - i];
  }
  for (const auto& joint : moving) {
    if (std::find(fixture.joints.begin(), fixture.joints.end(), joint) == fixture.joints.end()) {
      fixture.held.push_back(joint);
    }
  }
  return fixture;
}

//! One joint of MoveIt's joint_limits.yaml: the limits it switches on.
struct MoveItLimits {
  std::optional<double> min_position, max_position;  //!< rad, when has_position_limits
  std::optional<double> velocity;                    //!< rad/s, when has_velocity_limits
  std::optional<double> acceleration;                //!< rad/s², when has_acceleration_limits
  bool acceleration_switched_off{false};             //!< has_acceleration_limits: false
};

//! MoveIt's joint_limits.yaml: its joints, and the scaling factors MoveIt applies to every
//! joint's velocity and acceleration limits unless a request says otherwise.
struct MoveItFile {
  double velocity_factor{1.0};
  double acceleration_factor{1.0};
  std::map<std::string, MoveItLimits> joints;
};

void throw_urdf_error(const std::string& message, ErrorKind kind, const ErrorContext& context) {
  throw UrdfError(message, kind, context);
}

//! Reads MoveIt's joint_limits.yaml: `joint_limits: {joint: {has_velocity_limits, max_velocity,
//! has_acceleration_limits, max_acceleration, …}}` and the default scaling factors.
MoveItFile read_joint_limits(const std::filesystem::path& file) {
  const YamlReader reader = YamlReader::open(file, throw_urdf_error);
  const YAML::Node& root = reader.root();
  reader.expect_keys(root, "", {"joint_limits"},
                     {"default_velocity_scaling_factor", "default_acceleration_scaling_factor"});
  const auto factor = [&](const char* key) {
    if (!root[key]) return 1.0;
    const double value = reader.quantity(root[key], key, Dimension::Dimensionless);
    if (!(value > 0.0 && value <= 1.0)) {
      reader.fail(root[key], key, fmt::format("must be in (0, 1], got {}", value));
    }
    return value;
  };
  MoveItFile limits;
  limits.velocity_factor = factor("default_velocity_scaling_factor");
  limits.acceleration_factor = factor("default_acceleration_scaling_factor");
  const YAML::Node joints = root["joint_limits"];
  if (!joints.IsMap()) reader.fail(joints, "joint_limits", "expected a map of joint names");
  for (const auto& entry : joints) {
    const std::string joint = entry.first.as<std::string>();
    const std::string key = "joint_limits." + joint;
    const YAML::Node node = entry.second;
    reader.expect_keys(
        node, key, {},
        {"has_position_limits", "min_position", "max_position", "has_velocity_limits",
         "max_velocity", "has_acceleration_limits", "max_acceleration", "has_deceleration_limits",
         "max_deceleration", "has_jerk_limits", "max_jerk", "has_effort_limits", "max_effort",
         "angle_wraparound"});
    const auto switched_on = [&](const char* flag) {
      if (!node[flag]) return false;
      try {
        return node[flag].as<bool>();
      } catch (const YAML::Exception&) {
        reader.fail(node[flag], key + "." + flag, "expected true or false");
      }
    };
    const auto required = [&](const char* flag, const char* value_key, Dimension dimension) {
      if (!node[value_key]) {
        reader.fail(node, key + "." + value_key,
                    fmt::format("{} is true, so {} is needed", flag, value_key), ErrorKind::Key);
      }
      return reader.positive(node[value_key], key + "." + value_key, dimension);
    };
    MoveItLimits& out = limits.joints[joint];
    if (switched_on("has_position_limits")) {
      for (const char* bound : {"min_position", "max_position"}) {
        if (!node[bound]) {
          reader.fail(node, key + "." + bound,
                      fmt::format("has_position_limits is true, so {} is needed", bound),
                      ErrorKind::Key);
        }
      }
      out.min_position =
          reader.quantity(node["min_position"], key + ".min_position", Dimension::Angle);
      out.max_position =
          reader.quantity(node["max_position"], key + ".max_position", Dimension::Angle);
      if (!(*out.max_position > *out.min_position)) {
        reader.fail(node["max_position"], key + ".max_position",
                    fmt::format("must be greater than min_position ({} rad), got {} rad",
                                *out.min_position, *out.max_position));
      }
    }
    if (switched_on("has_velocity_limits")) {
      out.velocity = required("has_velocity_limits", "max_velocity", Dimension::AngularSpeed);
    }
    if (switched_on("has_acceleration_limits")) {
      out.acceleration =
          required("has_acceleration_limits", "max_acceleration", Dimension::AngularAcceleration);
    } else {
      out.acceleration_switched_off = bool(node["has_acceleration_limits"]);
    }
  }
  return limits;
}

//! Refuses a text that is not UTF-8, or that holds a NUL byte, before any XML parser sees it,
//! naming the first such byte. TinyXML 2.6.2 (urdfdom's parser, and check_tree's) reads a file
//! with an XML declaration or a byte-order mark as UTF-8 and steps over a lead byte's whole
//! sequence without looking at the bytes it skips (TiXmlBase::GetChar): a lead byte in the last
//! three bytes steps past the terminating NUL, and the parser reads on beyond the text. In
//! well-formed UTF-8 every lead byte is followed by its continuation bytes, so no step leaves the
//! text. A NUL byte would end the text early for both parsers (XML has no U+0000).
void check_utf8(std::string_view text, const std::string& file) {
  const std::optional<std::size_t> invalid = first_invalid_utf8(text);
  // A NUL before the first invalid byte is the first fault (substr(0, npos) is the whole text).
  if (const std::size_t nul = text.substr(0, invalid.value_or(std::string_view::npos)).find('\0');
      nul != std::string_view::npos) {
    throw UrdfError(
        fmt::format("{}: a NUL byte (byte {}); a URDF is XML text, which holds none", file, nul),
        ErrorKind::Syntax);
  }
  if (invalid) {
    throw UrdfError(fmt::format("{}: not valid UTF-8 (byte {}, 0x{:02X}); save the URDF as UTF-8",
                                file, *invalid, static_cast<unsigned char>(text[*invalid])),
                    ErrorKind::Syntax);
  }
}

//! Refuses XML nested deeper than max_urdf_depth before urdfdom's parser (TinyXML, which recurses
//! once per level) sees it. Counts start and end tags outside comments, CDATA, processing
//! instructions, declarations and quoted attribute values; what it does not understand it leaves
//! to the parser.
void check_xml_depth(std::string_view text, const std::string& file) {
  std::size_t depth = 0;
  const auto skip_past = [&](std::size_t from, std::string_view end) {
    const std::size_t at = text.find(end, from);
    return at == std::string_view::npos ? text.size() : at + end.size();
  };
  std::size_t k = 0;
  while (k < text.size()) {
    k = text.find('<', k);
    if (k == std::string_view::npos) break;
    const std::string_view rest = text.substr(k);
    if (rest.starts_with("<!--")) {
      k = skip_past(k + 4, "-->");
    } else if (rest.starts_with("<![CDATA[")) {
      k = skip_past(k + 9, "]]>");
    } else if (rest.starts_with("<?")) {
      k = skip_past(k + 2, "?>");
    } else if (rest.starts_with("<!")) {
      // A declaration (DOCTYPE), with an internal subset in brackets.
      int brackets = 0;
      for (++k; k < text.size(); ++k) {
        if (text[k] == '[') ++brackets;
        if (text[k] == ']') --brackets;
        if (text[k] == '>' && brackets <= 0) break;
      }
      ++k;
    } else if (rest.starts_with("</")) {
      if (depth > 0) --depth;
      k = skip_past(k + 2, ">");
    } else {
      char quote = 0;
      std::size_t end = k + 1;
      for (; end < text.size(); ++end) {
        const char c = text[end];
        if (quote) {
          if (c == quote) quote = 0;
        } else if (c == '"' || c == '\'') {
          quote = c;
        } else if (c == '>') {
          break;
        }
      }
      if (end >= text.size()) break;
      if (text[end - 1] != '/' && ++depth > max_urdf_depth) {
        throw UrdfError(fmt::format("{}: XML elements nested deeper than {} (at byte {}); a URDF "
                                    "needs a handful of levels",
                                    file, max_urdf_depth, k),
                        ErrorKind::Syntax);
      }
      k = end + 1;
    }
  }
}

//! A joint's name and links, as urdfdom reads them from the XML: its first <parent> and <child>.
struct JointLinks {
  std::string name, parent, child;
};

//! Refuses a joint that joins a link to itself, a link with two parent joints, and joints that
//! close a loop: URDF is a tree, and the walks up from a link (joints_above) would not end. The
//! joints are read with TinyXML, as urdfdom reads them, before urdfdom builds its model: a graph
//! that is no tree puts links among their own children, a cycle of shared pointers that urdfdom
//! never frees when it refuses the model itself ("No root link found").
void check_tree(const std::string& text, const std::string& file) {
  TiXmlDocument document;
  document.Parse(text.c_str());
  if (document.Error()) {
    throw UrdfError(fmt::format("{}:{}:{}: not a valid URDF: {}", file, document.ErrorRow(),
                                document.ErrorCol(), document.ErrorDesc()),
                    ErrorKind::Syntax);
  }
  const TiXmlElement* robot = document.FirstChildElement("robot");
  if (!robot) return;  // urdfdom refuses it too, before it links anything
  const auto link_of = [](const TiXmlElement& joint, const char* end) {
    const TiXmlElement* element = joint.FirstChildElement(end);
    const char* link = element ? element->Attribute("link") : nullptr;
    return std::string(link ? link : "");
  };
  std::vector<JointLinks> joints;
  for (const TiXmlElement* joint = robot->FirstChildElement("joint"); joint;
       joint = joint->NextSiblingElement("joint")) {
    const char* name = joint->Attribute("name");
    JointLinks links{name ? name : "", link_of(*joint, "parent"), link_of(*joint, "child")};
    // urdfdom refuses a joint without both links before it links that joint.
    if (!links.parent.empty() && !links.child.empty()) joints.push_back(std::move(links));
  }
  // The tip's search and the chain's checks grow with the joints: a cap keeps a refusal quick.
  if (joints.size() > max_urdf_joints) {
    throw UrdfError(fmt::format("{}: {} joints, more than the {} an import reads; an excavator's "
                                "description has a few dozen",
                                file, joints.size(), max_urdf_joints),
                    ErrorKind::Limit);
  }
  for (const JointLinks& joint : joints) {
    if (joint.parent == joint.child) {
      throw UrdfError(fmt::format("{}: joint '{}' joins link '{}' to itself (its parent and child)",
                                  file, joint.name, joint.child));
    }
  }
  std::map<std::string, const JointLinks*> parent_joint;  // by child link
  for (const JointLinks& joint : joints) {
    const auto [at, first] = parent_joint.emplace(joint.child, &joint);
    if (!first) {
      throw UrdfError(fmt::format(
          "{}: link '{}' is the child of two joints, '{}' and '{}': URDF links form a tree", file,
          joint.child, std::min(at->second->name, joint.name),
          std::max(at->second->name, joint.name)));
    }
  }
  for (const auto& [start, unused] : parent_joint) {
    std::set<std::string_view> seen;
    for (auto up = parent_joint.find(start); up != parent_joint.end();
         up = parent_joint.find(up->second->parent)) {
      if (!seen.insert(up->first).second) {
        throw UrdfError(fmt::format(
            "{}: joint '{}' closes a loop of links (through link '{}'): URDF links form a tree",
            file, up->second->name, up->first));
      }
    }
  }
}

}  // namespace

UrdfImport import_urdf_report(const std::filesystem::path& file, const UrdfImportOptions& options) {
  const std::string file_name = file.string();
  if (!std::filesystem::is_regular_file(file)) {
    throw UrdfError(fmt::format("URDF file '{}' does not exist", file_name));
  }
  std::string text;
  {
    std::ifstream in(file, std::ios::binary);
    std::ostringstream read;
    read << in.rdbuf();
    if (!in) throw UrdfError(fmt::format("URDF file '{}' cannot be read", file_name));
    text = std::move(read).str();
  }
  check_utf8(text, file_name);
  check_xml_depth(text, file_name);
  check_tree(text, file_name);
  urdf::ModelInterfaceSharedPtr model;
  {
    CapturedLog log;
    model = urdf::parseURDF(text);
    if (!model) {
      throw UrdfError(
          fmt::format("{}: not a valid URDF: {}", file_name,
                      log.first_error.empty() ? "urdfdom could not parse it" : log.first_error));
    }
  }

  const std::string tip_name =
      options.tip_link.empty() ? find_tip_link(*model, file_name) : options.tip_link;
  const urdf::LinkConstSharedPtr tip = model->getLink(tip_name);
  if (!tip) {
    throw UrdfError(fmt::format("{}: no link named '{}' (--tip-link)", file_name, tip_name));
  }
  const auto chain = joints_above(tip);
  const auto moving = movable(chain);

  const Fixture fixture = select_fixture(*model, chain, moving, options, file_name, tip_name);
  const auto& joints = fixture.joints;
  for (const Drive drive : drives) {
    const urdf::Joint& joint = *joints[index(drive)];
    if (joint.type != urdf::Joint::REVOLUTE) {
      throw UrdfError(fmt::format(
          "{}: joint '{}' ({}) is of type {}, not revolute: exmo needs revolute joints with "
          "limits",
          file_name, joint.name, name(drive), type_name(joint.type)));
    }
  }
  UrdfImport result;
  const MoveItFile moveit =
      options.joint_limits.empty() ? MoveItFile{} : read_joint_limits(options.joint_limits);

  // Each joint's frame at q = 0 in the boom joint's parent link, composing the origins from the
  // boom joint down to the tip link.
  std::array<Eigen::Isometry3d, 3> frames;
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();
  const auto boom_at = std::find(chain.begin(), chain.end(), joints[0]);
  for (auto joint = std::make_reverse_iterator(boom_at + 1); joint != chain.rend(); ++joint) {
    transform = transform * isometry((*joint)->parent_to_joint_origin_transform);
    for (int i = 0; i < 3; ++i) {
      if (*joint == joints[i]) frames[i] = transform;
    }
  }
  const Eigen::Vector3d tip_position = transform.translation();
  // The ground is the root link's z = 0: compose the origins from the root down to the boom.
  Eigen::Isometry3d boom_in_root = Eigen::Isometry3d::Identity();
  for (auto joint = chain.rbegin(); joint != std::make_reverse_iterator(boom_at); ++joint) {
    boom_in_root = boom_in_root * isometry((*joint)->parent_to_joint_origin_transform);
  }
  const std::string& reference = joints[0]->parent_link_name;
  const Eigen::Isometry3d reference_in_root = boom_in_root * frames[0].inverse();

  Machine& machine = result.machine;
  machine.coordinates = Space::Joints;
  machine.file = file;
  machine.name = model->getName();
  const Eigen::Vector3d boom_pin = frames[0].translation();
  machine.ground_y = -boom_in_root.translation().z();
  // The plane: x forward and z up of the reference link, origin at the boom joint.
  const auto in_plane = [&](const Eigen::Vector3d& p) {
    return Vec2(p.x() - boom_pin.x(), p.z() - boom_pin.z());
  };
  const std::array<Vec2, 4> pins{in_plane(frames[0].translation()),
                                 in_plane(frames[1].translation()),
                                 in_plane(frames[2].translation()), in_plane(tip_position)};
  const std::array<std::string, 4> pin_names{joints[0]->name, joints[1]->name, joints[2]->name,
                                             tip_name};
  std::array<double, 3> lengths{}, directions{};
  for (int i = 0; i < 3; ++i) {
    const Vec2 link = pins[i + 1] - pins[i];
    lengths[i] = link.norm();
    if (!(lengths[i] > length_tolerance)) {
      throw UrdfError(fmt::format(
          "{}: '{}' and '{}' coincide in the x-z plane of link '{}': the {} has no length",
          file_name, pin_names[i], pin_names[i + 1], reference, name(drives[i])));
    }
    directions[i] = std::atan2(link.y(), link.x());
  }
  machine.boom_length = lengths[0];
  machine.arm_length = lengths[1];
  machine.bucket_length = lengths[2];

  const Eigen::Vector3d plane_normal = Eigen::Vector3d::UnitY();
  for (const Drive drive : drives) {
    const int i = index(drive);
    const urdf::Joint& joint = *joints[i];
    const Eigen::Vector3d local(joint.axis.x, joint.axis.y, joint.axis.z);
    if (!(local.norm() > 0.0)) {
      throw UrdfError(
          fmt::format("{}: joint '{}' ({}) has a zero axis", file_name, joint.name, name(drive)));
    }
    const Eigen::Vector3d axis = frames[i].linear() * local.normalized();
    if (axis.cross(plane_normal).norm() > axis_tolerance) {
      throw UrdfError(
          i == 0 ? fmt::format("{}: joint '{}' (boom) turns about {} in the frame of its parent "
                               "link '{}', not about its y axis: the fixture's plane is that "
                               "link's x-z plane (x forward, z up)",
                               file_name, joint.name, vector_text(axis), reference)
                 : fmt::format("{}: joint '{}' ({}) turns about {} in the frame of link '{}', "
                               "not parallel to the boom joint's axis (0, ±1, 0): the fixture "
                               "is not planar",
                               file_name, joint.name, name(drive), vector_text(axis), reference));
    }
    // A turn by q about +y takes x towards −z: clockwise in the (x, z) plane, so θ = −q.
    const double sign = axis.dot(plane_normal) > 0.0 ? -1.0 : 1.0;
    const double offset = wrap(i == 0 ? directions[0] : directions[i] - directions[i - 1]);
    const urdf::JointLimits& limits = *joint.limits;
    const auto listed = moveit.joints.find(joint.name);
    const MoveItLimits* moveit_limits = listed == moveit.joints.end() ? nullptr : &listed->second;
    // MoveIt's limits, where it switches them on, stand in for the URDF's.
    double lower = limits.lower, upper = limits.upper, velocity = limits.velocity;
    if (moveit_limits && moveit_limits->min_position) {
      lower = *moveit_limits->min_position;
      upper = *moveit_limits->max_position;
    }
    if (moveit_limits && moveit_limits->velocity) velocity = *moveit_limits->velocity;
    velocity *= moveit.velocity_factor;
    if (!(upper > lower && upper - lower <= 2.0 * std::numbers::pi)) {
      throw UrdfError(fmt::format(
          "{}: joint '{}' ({}) has limits [{}, {}] rad: the upper must exceed the lower, by at "
          "most 2π",
          file_name, joint.name, name(drive), lower, upper));
    }
    if (!(velocity > 0.0)) {
      throw UrdfError(fmt::format(
          "{}: joint '{}' ({}) has velocity limit {} rad/s: exmo needs a positive one to time "
          "motions",
          file_name, joint.name, name(drive), limits.velocity));
    }
    JointLimits& out = machine.joints[i];
    out.min = offset + std::min(sign * lower, sign * upper);
    out.max = offset + std::max(sign * lower, sign * upper);
    out.max_speed = velocity;
    out.urdf_joint = joint.name;
    out.urdf_sign = sign;
    out.urdf_offset = offset;
    if (options.max_acceleration) {
      out.max_acceleration = (*options.max_acceleration)[i];
      if (!(out.max_acceleration > 0.0) || !std::isfinite(out.max_acceleration)) {
        throw UrdfError(fmt::format("--max-acceleration: the {} joint's {} rad/s2 is not positive",
                                    name(drive), out.max_acceleration));
      }
    } else if (moveit_limits && moveit_limits->acceleration) {
      out.max_acceleration = moveit.acceleration_factor * *moveit_limits->acceleration;
    } else {
      const std::string limits_file = options.joint_limits.string();
      const std::string why =
          options.joint_limits.empty() ? "URDF has none and no --joint-limits file was given"
          : !moveit_limits
              ? fmt::format("{} does not list it", limits_file)
              : fmt::format("{} has has_acceleration_limits: false for it", limits_file);
      result.notes.push_back(fmt::format(
          "no acceleration limit for {} ({}): {}. Add has_acceleration_limits: true and "
          "max_acceleration (rad/s2) under joint_limits.{} in joint_limits.yaml, or give "
          "--max-acceleration b,a,k; until then every program on this machine must give "
          "limits.max_acceleration",
          joint.name, name(drive), why, joint.name));
    }
  }
  if (!fixture.held.empty()) {
    const auto at = [&](const urdf::JointConstSharedPtr& joint) {
      return std::find(moving.begin(), moving.end(), joint) - moving.begin();
    };
    std::string held;
    for (auto joint = fixture.held.rbegin(); joint != fixture.held.rend(); ++joint) {
      const char* where = at(*joint) > at(joints[0])   ? "above the boom"
                          : at(*joint) < at(joints[2]) ? "below the bucket"
                                                       : "between the boom and the bucket";
      const Eigen::Vector3d axis = axis_in_root(chain, *joint);
      held += fmt::format("{}{} ({}{}, {})", held.empty() ? "" : ", ", (*joint)->name,
                          type_name((*joint)->type),
                          axis.norm() > 0.0 ? " about " + vector_text(axis) : std::string(), where);
      result.held_joints.push_back((*joint)->name);
    }
    result.notes.insert(result.notes.begin(),
                        "holds at 0 the movable joints that are not the fixture's: " + held);
  }
  machine.hydraulics = joint_hydraulics(machine.joints);
  machine.urdf_frame.root_link = model->getRoot()->name;
  machine.urdf_frame.origin = boom_in_root.translation();
  machine.urdf_frame.rpy = rpy_of(reference_in_root.linear());
  machine.source = fmt::format(
      "imported from {} by exmo machine import-urdf: joints {}, {}, {} and tip link {}, in the "
      "x-z plane of link {}",
      file.filename().string(), joints[0]->name, joints[1]->name, joints[2]->name, tip_name,
      reference);
  return result;
}

Machine import_urdf(const std::filesystem::path& file, const UrdfImportOptions& options) {
  return import_urdf_report(file, options).machine;
}

bool in_urdf_positions(const Machine& machine) {
  return machine.coordinates == Space::Joints &&
         std::all_of(machine.joints.begin(), machine.joints.end(),
                     [](const JointLimits& joint) { return !joint.urdf_joint.empty(); });
}

Vec3 urdf_positions(const Machine& machine, const Vec3& angles) {
  Vec3 positions;
  for (int i = 0; i < 3; ++i) {
    const JointLimits& joint = machine.joints[i];
    positions[i] = (angles[i] - joint.urdf_offset) / joint.urdf_sign;
  }
  return positions;
}

Vec3 angles_from_urdf(const Machine& machine, const Vec3& positions) {
  Vec3 angles;
  for (int i = 0; i < 3; ++i) {
    const JointLimits& joint = machine.joints[i];
    angles[i] = joint.urdf_sign * positions[i] + joint.urdf_offset;
  }
  return angles;
}

std::string urdf_position_fault(const Machine& machine, const Vec3& positions) {
  // A bound itself maps exactly both ways; the margin only absorbs a typed-in rounding.
  constexpr double margin = 1e-12;
  const Vec3 lower = urdf_positions(machine, machine.min_coordinates());
  const Vec3 upper = urdf_positions(machine, machine.max_coordinates());
  for (int i = 0; i < 3; ++i) {
    const double low = std::min(lower[i], upper[i]), high = std::max(lower[i], upper[i]);
    if (!(positions[i] >= low - margin && positions[i] <= high + margin)) {
      return fmt::format("{} {} rad is outside its limits [{:.6g}, {:.6g}] rad",
                         machine.joints[i].urdf_joint, positions[i], low, high);
    }
  }
  return {};
}

SetPointTable urdf_position_table(const SetPointTable& table, const Machine& machine) {
  SetPointTable out = table;
  for (SetPoint& row : out.rows) {
    row.q = urdf_positions(machine, row.q);
    row.q_rate = urdf_rates(machine, row.q_rate);
    row.q_acceleration = urdf_rates(machine, row.q_acceleration);
  }
  return out;
}

Vec3 urdf_rates(const Machine& machine, const Vec3& rates) {
  return rates.cwiseProduct(
      Vec3(machine.joints[0].urdf_sign, machine.joints[1].urdf_sign, machine.joints[2].urdf_sign));
}

namespace {

Eigen::Matrix3d rotation_of(const Eigen::Vector3d& rpy) {
  return (Eigen::AngleAxisd(rpy.z(), Eigen::Vector3d::UnitZ()) *
          Eigen::AngleAxisd(rpy.y(), Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(rpy.x(), Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

const UrdfFrame& frame_of(const Machine& machine) {
  if (machine.urdf_frame.root_link.empty()) {
    throw UrdfError(fmt::format(
        "machine '{}' has no urdf_frame, so where its plane lies in the URDF is not known; "
        "import the URDF again with exmo machine import-urdf",
        machine.name));
  }
  return machine.urdf_frame;
}

}  // namespace

Eigen::Vector3d root_point(const Machine& machine, const Vec2& point) {
  const UrdfFrame& frame = frame_of(machine);
  return frame.origin + rotation_of(frame.rpy) * Eigen::Vector3d(point.x(), 0.0, point.y());
}

Vec2 plane_point(const Machine& machine, const Vec2& root_xz) {
  const UrdfFrame& frame = frame_of(machine);
  const Eigen::Matrix3d r = rotation_of(frame.rpy);
  // The root's (x, z) of the plane's x and y axes.
  Eigen::Matrix2d axes;
  axes << r(0, 0), r(0, 2), r(2, 0), r(2, 2);
  if (!(std::abs(axes.determinant()) > 1e-6)) {
    throw UrdfError(fmt::format(
        "machine '{}': its plane stands edge-on to the x-z plane of the root link '{}', so a point "
        "there does not fix one in the plane; give the tip in the plane instead",
        machine.name, frame.root_link));
  }
  return axes.inverse() * (root_xz - Vec2(frame.origin.x(), frame.origin.z()));
}

std::string joint_machine_yaml(const Machine& machine) {
  if (machine.coordinates != Space::Joints) {
    throw std::invalid_argument(
        fmt::format("machine '{}' is driven by cylinders; only a joint machine is written this way",
                    machine.name));
  }
  const auto scalar = [](const std::string& text) {
    YAML::Emitter emitter;
    emitter << text;
    return std::string(emitter.c_str());
  };
  std::string out = fmt::format(
      "# A machine driven in joint angles (docs/urdf.md): no cylinders, so no pump limit.\n"
      "name: {}\nsource: {}\nground_y: {}\nboom: {{length: {}}}\narm: {{length: {}}}\n"
      "bucket: {{length: {}, teeth_angle: {}}}\n",
      scalar(machine.name), scalar(machine.source), machine.ground_y, machine.boom_length,
      machine.arm_length, machine.bucket_length, machine.teeth_angle);
  const UrdfFrame& frame = machine.urdf_frame;
  if (!frame.root_link.empty()) {
    const Eigen::Vector3d& rpy = frame.rpy;
    out += fmt::format("urdf_frame: {{root_link: {}, origin: [{}, {}, {}], rpy: [{}, {}, {}]}}\n",
                       scalar(frame.root_link), frame.origin.x(), frame.origin.y(),
                       frame.origin.z(), rpy.x() + 0.0, rpy.y() + 0.0, rpy.z() + 0.0);
  }
  out += "joints:\n";
  for (const Drive drive : drives) {
    const JointLimits& joint = machine.joints[index(drive)];
    out += fmt::format("  {}: {{min: {}, max: {}, max_speed: {}", name(drive), joint.min, joint.max,
                       joint.max_speed);
    if (joint.max_acceleration > 0.0)
      out += fmt::format(", max_acceleration: {}", joint.max_acceleration);
    if (!joint.urdf_joint.empty()) {
      out += fmt::format(",\n    urdf_joint: {}, urdf_sign: {}, urdf_offset: {}",
                         scalar(joint.urdf_joint), joint.urdf_sign, joint.urdf_offset);
    }
    out += "}\n";
  }
  return out;
}

}  // namespace exmo
