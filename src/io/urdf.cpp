#include "exmo/io/urdf.hpp"

#include <console_bridge/console.h>
#include <fmt/format.h>
#include <urdf_parser/urdf_parser.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <string_view>
#include <vector>

#include "exmo/core/kinematics.hpp"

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

//! Refuses a joint that joins a link to itself, and joints that close a loop: URDF is a tree, and
//! the walks up from a link (joints_above) would not end.
void check_tree(const urdf::ModelInterface& model, const std::string& file) {
  for (const auto& [name, joint] : model.joints_) {
    if (joint && joint->parent_link_name == joint->child_link_name) {
      throw UrdfError(fmt::format("{}: joint '{}' joins link '{}' to itself (its parent and child)",
                                  file, name, joint->child_link_name));
    }
  }
  std::map<std::string, std::string> parent_joint;  // by child link
  for (const auto& [name, joint] : model.joints_) {
    if (!joint) continue;
    const auto [at, first] = parent_joint.emplace(joint->child_link_name, name);
    if (!first) {
      throw UrdfError(fmt::format(
          "{}: link '{}' is the child of two joints, '{}' and '{}': URDF links form a tree", file,
          joint->child_link_name, std::min(at->second, name), std::max(at->second, name)));
    }
  }
  std::vector<urdf::LinkSharedPtr> links;
  model.getLinks(links);
  for (const auto& start : links) {
    std::set<const urdf::Link*> seen;
    for (urdf::LinkConstSharedPtr link = start; link && link->parent_joint;
         link = link->getParent()) {
      if (!seen.insert(link.get()).second) {
        throw UrdfError(fmt::format(
            "{}: joint '{}' closes a loop of links (through link '{}'): URDF links form a tree",
            file, link->parent_joint->name, link->name));
      }
    }
  }
}

}  // namespace

Machine import_urdf(const std::filesystem::path& file, const UrdfImportOptions& options) {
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
  check_xml_depth(text, file_name);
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

  try {
    check_tree(*model, file_name);
  } catch (const UrdfError&) {
    // A graph that is no tree holds links among their own children, a cycle of shared pointers
    // that would never be freed: unlink every link's children before the model goes.
    std::vector<urdf::LinkSharedPtr> links;
    model->getLinks(links);
    for (const auto& link : links) {
      link->child_links.clear();
      link->child_joints.clear();
    }
    throw;
  }

  const std::string tip_name =
      options.tip_link.empty() ? find_tip_link(*model, file_name) : options.tip_link;
  const urdf::LinkConstSharedPtr tip = model->getLink(tip_name);
  if (!tip) {
    throw UrdfError(fmt::format("{}: no link named '{}' (--tip-link)", file_name, tip_name));
  }
  const auto chain = joints_above(tip);
  const auto moving = movable(chain);

  // Walking up from the tip, the movable joints are the bucket's, the arm's and the boom's.
  std::string chain_text;
  for (const auto& joint : moving) chain_text += (chain_text.empty() ? "" : ", ") + joint->name;
  constexpr std::array<const char*, 3> options_named{"--boom-joint", "--arm-joint",
                                                     "--bucket-joint"};
  const std::array<const std::string*, 3> requested{&options.boom_joint, &options.arm_joint,
                                                    &options.bucket_joint};
  std::array<urdf::JointConstSharedPtr, 3> joints;
  for (const Drive drive : drives) {
    const int i = index(drive);
    const std::size_t above_tip = 2 - i;  // the bucket's joint is the nearest to the tip
    const std::string& wanted = *requested[i];
    if (!wanted.empty() && !model->getJoint(wanted)) {
      throw UrdfError(
          fmt::format("{}: no joint named '{}' ({})", file_name, wanted, options_named[i]));
    }
    if (moving.size() <= above_tip) {
      throw UrdfError(fmt::format(
          "{}: the tip link '{}' has {} movable joints above it ({}); the {} needs a joint of "
          "its own above the {}",
          file_name, tip_name, moving.size(), chain_text.empty() ? "none" : chain_text, name(drive),
          i == 2 ? "tip" : std::string(name(drives[i + 1]))));
    }
    joints[i] = moving[above_tip];
    if (!wanted.empty() && joints[i]->name != wanted) {
      throw UrdfError(fmt::format(
          "{}: joint '{}' ({}) is not the {} movable joint above the tip link '{}' (the chain "
          "up from the tip is {}): boom, arm and bucket must be three consecutive movable "
          "joints",
          file_name, wanted, options_named[i], std::array{"third", "second", "first"}[i], tip_name,
          chain_text));
    }
    if (joints[i]->type != urdf::Joint::REVOLUTE) {
      throw UrdfError(fmt::format(
          "{}: joint '{}' ({}) is of type {}, not revolute: exmo needs revolute joints with "
          "limits",
          file_name, joints[i]->name, name(drive), type_name(joints[i]->type)));
    }
  }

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

  Machine machine;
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
    if (!(limits.upper > limits.lower && limits.upper - limits.lower <= 2.0 * std::numbers::pi)) {
      throw UrdfError(fmt::format(
          "{}: joint '{}' ({}) has limits [{}, {}] rad: the upper must exceed the lower, by at "
          "most 2π",
          file_name, joint.name, name(drive), limits.lower, limits.upper));
    }
    if (!(limits.velocity > 0.0)) {
      throw UrdfError(fmt::format(
          "{}: joint '{}' ({}) has velocity limit {} rad/s: exmo needs a positive one to time "
          "motions",
          file_name, joint.name, name(drive), limits.velocity));
    }
    JointLimits& out = machine.joints[i];
    out.min = offset + std::min(sign * limits.lower, sign * limits.upper);
    out.max = offset + std::max(sign * limits.lower, sign * limits.upper);
    out.max_speed = limits.velocity;
    out.urdf_joint = joint.name;
    out.urdf_sign = sign;
    out.urdf_offset = offset;
    if (options.max_acceleration) {
      out.max_acceleration = (*options.max_acceleration)[i];
      if (!(out.max_acceleration > 0.0) || !std::isfinite(out.max_acceleration)) {
        throw UrdfError(fmt::format("--max-acceleration: the {} joint's {} rad/s2 is not positive",
                                    name(drive), out.max_acceleration));
      }
    }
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
  return machine;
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
