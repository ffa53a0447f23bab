// Loading the robot model from a URDF (urdfdom): the kinematic chains, limits
// and visuals of both arms. The kinematics themselves are robot_model.cpp.
#include "engine/control/robot_model.h"

#include "engine/io/config_error.h"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <stdexcept>
#include <utility>

// URDF conventions this loader relies on (resources/robots/yumi.urdf):
// - {B} is the frame of the URDF's root link.
// - Each arm ends in two links named `<side>_ft_sensor` (wrist force-torque
//   sensor frame) and `<side>_tcp` (gripper TCP), side = "right" or "left".
// - The path from either link up to the root holds exactly 7 revolute joints
//   (the arm) and any number of fixed joints, which fold into the constant
//   offsets: the ones above the first revolute joint into X_BR, the ones
//   between two revolute joints into the next joint's X_PJ, the ones after
//   the last revolute joint into X_7S / X_7T. Both paths must share the same
//   7 revolute joints.

namespace capstan::engine {
namespace {

// ---------------------------------------------------------------- helpers

Eigen::Isometry3d toIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  X.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return X;
}

std::string num(double v) {
  std::ostringstream s;
  s.precision(9);
  s << v;
  return s.str();
}

std::string typeName(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE: return "revolute";
    case urdf::Joint::CONTINUOUS: return "continuous";
    case urdf::Joint::PRISMATIC: return "prismatic";
    case urdf::Joint::FLOATING: return "floating";
    case urdf::Joint::PLANAR: return "planar";
    case urdf::Joint::FIXED: return "fixed";
    default: return "unknown";
  }
}

// urdfdom reports why it rejected a file through console_bridge, not through
// its return value. This handler collects the errors while one parse runs so
// the ConfigError can say what urdfdom said (which joint, which element).
class CollectingHandler : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level < console_bridge::CONSOLE_BRIDGE_LOG_ERROR) return;
    if (!text_.empty()) text_ += "; ";
    text_ += text;
  }
  const std::string& text() const { return text_; }

 private:
  std::string text_;
};

// console_bridge's output handler is process-global: one parse at a time.
std::mutex& parseMutex() {
  static std::mutex m;
  return m;
}

urdf::ModelInterfaceSharedPtr parseWithUrdfdom(const std::string& xml, const std::string& name) {
  std::lock_guard<std::mutex> lock(parseMutex());
  CollectingHandler handler;
  console_bridge::useOutputHandler(&handler);
  urdf::ModelInterfaceSharedPtr model;
  std::string exception_text;
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    exception_text = e.what();
    model.reset();
  }
  console_bridge::restorePreviousOutputHandler();
  if (!model) {
    std::string why = handler.text();
    if (!exception_text.empty()) why += (why.empty() ? "" : "; ") + exception_text;
    if (why.empty()) why = "urdfdom gave no reason";
    throw ConfigError(name, "", "not a valid URDF: " + why);
  }
  return model;
}

// The chain from the root link down to `tip`: revolute joints with their
// folded fixed offsets.
struct Chain {
  std::vector<JointInfo> joints;
  Eigen::Isometry3d X_BR = Eigen::Isometry3d::Identity();   // chain root link in {B}
  Eigen::Isometry3d X_7E = Eigen::Isometry3d::Identity();   // tip in the last joint's child link
  std::vector<std::string> link_names;                      // chain root, then each joint's child
};

Chain extractChain(const urdf::ModelInterface& model, const std::string& tip, const std::string& role,
                   const std::string& name) {
  const urdf::LinkConstSharedPtr tip_link = model.getLink(tip);
  if (!tip_link) throw ConfigError(name, "link " + tip, "missing (the " + role + ")");

  // Walk up: joints from the tip to the root.
  std::vector<urdf::JointConstSharedPtr> path;
  for (urdf::LinkConstSharedPtr l = tip_link; l->parent_joint;) {
    path.push_back(l->parent_joint);
    const urdf::LinkConstSharedPtr parent = l->getParent();
    if (!parent) {
      throw ConfigError(name, "joint " + l->parent_joint->name,
                        "parent link '" + l->parent_joint->parent_link_name + "' not found");
    }
    l = parent;
  }

  Chain c;
  Eigen::Isometry3d pending = Eigen::Isometry3d::Identity();  // fixed offsets since the last revolute joint
  int revolute = 0;
  for (auto it = path.rbegin(); it != path.rend(); ++it) {
    const urdf::Joint& j = **it;
    const Eigen::Isometry3d X_PJ = toIsometry(j.parent_to_joint_origin_transform);
    if (j.type == urdf::Joint::FIXED) {
      pending = pending * X_PJ;
      continue;
    }
    const std::string field = "joint " + j.name;
    if (j.type != urdf::Joint::REVOLUTE) {
      throw ConfigError(name, field + "/type",
                        "is '" + typeName(j.type) + "', but joints between the root and " + tip +
                            " must be revolute or fixed");
    }
    if (!j.limits) throw ConfigError(name, field + "/limit", "missing (a revolute joint needs limits)");
    const double lo = j.limits->lower, hi = j.limits->upper, vel = j.limits->velocity;
    if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi)) {
      throw ConfigError(name, field + "/limit",
                        "needs finite lower < upper, got lower " + num(lo) + " upper " + num(hi) + " [rad]");
    }
    if (!std::isfinite(vel) || !(vel > 0.0)) {
      throw ConfigError(name, field + "/limit", "needs velocity > 0, got " + num(vel) + " [rad/s]");
    }
    const Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
    if (!axis.allFinite() || axis.norm() < 1e-9) {
      throw ConfigError(name, field + "/axis",
                        "needs a non-zero axis, got " + num(axis.x()) + " " + num(axis.y()) + " " + num(axis.z()));
    }
    JointInfo info;
    info.name = j.name;
    info.lower_rad = lo;
    info.upper_rad = hi;
    info.velocity_rad_s = vel;
    info.axis_J = axis.normalized();
    if (revolute == 0) {
      c.X_BR = pending;
      info.X_PJ = X_PJ;
      c.link_names.push_back(j.parent_link_name);
    } else {
      info.X_PJ = pending * X_PJ;
    }
    c.link_names.push_back(j.child_link_name);
    c.joints.push_back(std::move(info));
    pending = Eigen::Isometry3d::Identity();
    ++revolute;
  }
  if (revolute != 7) {
    throw ConfigError(name, "link " + tip,
                      "the path from the root link '" + model.getRoot()->name + "' holds " +
                          std::to_string(revolute) + " revolute joints, expected 7 (the " + role + ")");
  }
  c.X_7E = pending;
  return c;
}

ArmKinematics extractArm(const urdf::ModelInterface& model, const std::string& side, const std::string& name) {
  const std::string sensor = side + "_ft_sensor";
  const std::string tcp = side + "_tcp";
  Chain to_tcp = extractChain(model, tcp, side + " arm's TCP frame", name);
  const Chain to_sensor = extractChain(model, sensor, side + " arm's force-torque sensor frame", name);
  for (int i = 0; i < 7; ++i) {
    if (to_sensor.joints[i].name != to_tcp.joints[i].name) {
      throw ConfigError(name, "link " + sensor,
                        "its joint " + std::to_string(i + 1) + " is '" + to_sensor.joints[i].name +
                            "' but the TCP's is '" + to_tcp.joints[i].name + "': " + sensor + " and " + tcp +
                            " must end the same arm");
    }
  }
  return ArmKinematics(std::move(to_tcp.joints), to_tcp.X_BR, to_sensor.X_7E, to_tcp.X_7E,
                       std::move(to_tcp.link_names));
}

void appendVisuals(const urdf::ModelInterface& model, std::vector<LinkVisual>* out) {
  std::vector<urdf::LinkSharedPtr> links;
  model.getLinks(links);
  for (const auto& link : links) {
    std::vector<urdf::VisualSharedPtr> visuals = link->visual_array;
    if (visuals.empty() && link->visual) visuals.push_back(link->visual);
    for (const auto& v : visuals) {
      if (!v || !v->geometry) continue;
      LinkVisual lv;
      lv.link = link->name;
      lv.X_LV = toIsometry(v->origin);
      switch (v->geometry->type) {
        case urdf::Geometry::BOX: {
          const auto& box = static_cast<const urdf::Box&>(*v->geometry);
          lv.shape = LinkVisual::Shape::kBox;
          lv.size_m = Eigen::Vector3d(box.dim.x, box.dim.y, box.dim.z);
          break;
        }
        case urdf::Geometry::CYLINDER: {
          const auto& cyl = static_cast<const urdf::Cylinder&>(*v->geometry);
          lv.shape = LinkVisual::Shape::kCylinder;
          lv.size_m = Eigen::Vector3d(cyl.radius, cyl.length, 0.0);
          break;
        }
        case urdf::Geometry::SPHERE: {
          const auto& sph = static_cast<const urdf::Sphere&>(*v->geometry);
          lv.shape = LinkVisual::Shape::kSphere;
          lv.size_m = Eigen::Vector3d(sph.radius, 0.0, 0.0);
          break;
        }
        default:
          continue;  // meshes: not drawn by the console
      }
      if (v->material) {
        const urdf::Color& col = v->material->color;
        lv.rgba = Eigen::Vector4d(col.r, col.g, col.b, col.a);
      }
      out->push_back(lv);
    }
  }
}

// Home configurations of the YuMi in resources/robots/yumi.urdf, joint order
// 1, 2, 7, 3, 4, 5, 6 [rad]. Found offline by damped least-squares IK, seeded
// with a common elbows-out YuMi rest posture and pulled towards it in the null
// space, for the TCP poses
//   right: p_BT = (0.40, -0.15, 0.15) m,   left: p_BT = (0.40, +0.15, 0.15) m,
//   R_BT = diag(-1, 1, -1) (gripper z axis straight down, x axis pointing back
//   at the robot, fingers closing along y of {B}),
// then rounded to 1e-4 rad (TCP within 0.05 mm and 0.1 mrad of those poses). Each
// joint is at least 0.59 rad from its limits (the closest is axis 3); the
// singular values of the 6x7 Jacobian are all >= 0.15. Checked by
// RobotModel.HomeIsWithinLimitsAndInFrontOfTheRobot in robot_model_test.cpp.
// For another URDF with 7-DoF arms these are clamped into its limits.
const double kHomeRight[7] = {1.0250, -1.0796, -1.1017, 0.7919, -1.9827, 1.2722, -2.0668};
const double kHomeLeft[7] = {-1.0634, -1.1503, 1.0894, 0.8027, 2.0102, 1.3422, 2.0928};

Eigen::VectorXd homeFor(const ArmKinematics& arm, const double (&q)[7]) {
  Eigen::VectorXd v(7);
  for (int i = 0; i < 7; ++i) v[i] = q[i];
  return arm.clampToLimits(v);
}

}  // namespace

// ------------------------------------------------------------- RobotModel

RobotModel RobotModel::loadUrdf(const std::string& file) {
  std::error_code ec;
  if (!std::filesystem::exists(file, ec)) throw ConfigError(file, "", "cannot open the file (it does not exist)");
  if (!std::filesystem::is_regular_file(file, ec)) throw ConfigError(file, "", "cannot open: not a regular file");
  std::ifstream in(file);
  if (!in) throw ConfigError(file, "", "cannot open the file");
  std::stringstream text;
  text << in.rdbuf();
  return parseUrdf(text.str(), file);
}

RobotModel RobotModel::parseUrdf(const std::string& xml, const std::string& name) {
  const urdf::ModelInterfaceSharedPtr model = parseWithUrdfdom(xml, name);
  RobotModel m;
  m.right_ = extractArm(*model, "right", name);
  m.left_ = extractArm(*model, "left", name);
  m.home_right_ = homeFor(m.right_, kHomeRight);
  m.home_left_ = homeFor(m.left_, kHomeLeft);
  appendVisuals(*model, &m.visuals_);
  return m;
}

std::string RobotModel::defaultUrdfPath() { return std::string(CAPSTAN_RESOURCE_DIR) + "/robots/yumi.urdf"; }

const RobotModel& RobotModel::defaultModel() {
  static const RobotModel m = loadUrdf(defaultUrdfPath());
  return m;
}

}  // namespace capstan::engine

