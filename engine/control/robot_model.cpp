#include "engine/control/robot_model.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace capstan::engine {

// ---------------------------------------------------------- ArmKinematics

ArmKinematics::ArmKinematics(std::vector<JointInfo> joints, Eigen::Isometry3d X_BR, Eigen::Isometry3d X_7S,
                             Eigen::Isometry3d X_7T, std::vector<std::string> link_names)
    : joints_(std::move(joints)), X_BR_(X_BR), X_7S_(X_7S), X_7T_(X_7T), link_names_(std::move(link_names)) {
  if (link_names_.size() != joints_.size() + 1) {
    throw std::invalid_argument("ArmKinematics: " + std::to_string(link_names_.size()) + " link names for " +
                                std::to_string(joints_.size()) + " joints (need joints + 1)");
  }
  for (JointInfo& j : joints_) {
    const double n = j.axis_J.norm();
    if (!(n > 1e-9) || !std::isfinite(n)) {
      throw std::invalid_argument("ArmKinematics: joint '" + j.name + "' has a zero axis");
    }
    j.axis_J /= n;
  }
}

namespace {

// Pose in {B} of the child link of every joint, X_BL[i] (i = 0..dof-1), for q.
void chainPoses(const std::vector<JointInfo>& joints, const Eigen::Isometry3d& X_BR, const Eigen::VectorXd& q,
                std::vector<Eigen::Isometry3d>* X_BJ, std::vector<Eigen::Isometry3d>* X_BL) {
  assert(q.size() == static_cast<Eigen::Index>(joints.size()));
  Eigen::Isometry3d X = X_BR;
  for (std::size_t i = 0; i < joints.size(); ++i) {
    X = X * joints[i].X_PJ;  // joint frame J_i before its rotation
    if (X_BJ) X_BJ->push_back(X);
    X = X * Eigen::AngleAxisd(q[static_cast<Eigen::Index>(i)], joints[i].axis_J);
    if (X_BL) X_BL->push_back(X);
  }
}

Eigen::Isometry3d lastLinkPose(const std::vector<JointInfo>& joints, const Eigen::Isometry3d& X_BR,
                               const Eigen::VectorXd& q) {
  assert(q.size() == static_cast<Eigen::Index>(joints.size()));
  Eigen::Isometry3d X = X_BR;
  for (std::size_t i = 0; i < joints.size(); ++i) {
    X = X * joints[i].X_PJ * Eigen::AngleAxisd(q[static_cast<Eigen::Index>(i)], joints[i].axis_J);
  }
  return X;
}

}  // namespace

Eigen::Isometry3d ArmKinematics::tcpPose(const Eigen::VectorXd& q) const {
  return lastLinkPose(joints_, X_BR_, q) * X_7T_;
}

Eigen::Isometry3d ArmKinematics::sensorPose(const Eigen::VectorXd& q) const {
  return lastLinkPose(joints_, X_BR_, q) * X_7S_;
}

std::vector<Eigen::Isometry3d> ArmKinematics::linkPoses(const Eigen::VectorXd& q) const {
  std::vector<Eigen::Isometry3d> poses;
  poses.reserve(joints_.size() + 1);
  poses.push_back(X_BR_);
  chainPoses(joints_, X_BR_, q, nullptr, &poses);
  return poses;
}

Eigen::Matrix<double, 6, Eigen::Dynamic> ArmKinematics::jacobian(const Eigen::VectorXd& q) const {
  std::vector<Eigen::Isometry3d> X_BJ, X_BL;
  X_BJ.reserve(joints_.size());
  X_BL.reserve(joints_.size());
  chainPoses(joints_, X_BR_, q, &X_BJ, &X_BL);
  const Eigen::Vector3d p_BT = (X_BL.empty() ? X_BR_ : X_BL.back()) * X_7T_.translation();
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, dof());
  for (int i = 0; i < dof(); ++i) {
    // Revolute joint i: axis w_i through the joint origin p_i (both in {B});
    // TCP velocity w_i x (p_T - p_i), angular velocity w_i.
    const Eigen::Vector3d w = X_BJ[i].linear() * joints_[i].axis_J;
    const Eigen::Vector3d p = X_BJ[i].translation();
    J.col(i).head<3>() = w.cross(p_BT - p);
    J.col(i).tail<3>() = w;
  }
  return J;
}

bool ArmKinematics::withinLimits(const Eigen::VectorXd& q, double tol) const {
  if (q.size() != dof()) return false;
  for (int i = 0; i < dof(); ++i) {
    if (!(q[i] >= joints_[i].lower_rad - tol && q[i] <= joints_[i].upper_rad + tol)) return false;
  }
  return true;
}

Eigen::VectorXd ArmKinematics::clampToLimits(const Eigen::VectorXd& q) const {
  assert(q.size() == dof());
  Eigen::VectorXd out = q;
  for (int i = 0; i < dof(); ++i) out[i] = std::clamp(q[i], joints_[i].lower_rad, joints_[i].upper_rad);
  return out;
}

Eigen::VectorXd ArmKinematics::lowerLimits() const {
  Eigen::VectorXd v(dof());
  for (int i = 0; i < dof(); ++i) v[i] = joints_[i].lower_rad;
  return v;
}

Eigen::VectorXd ArmKinematics::upperLimits() const {
  Eigen::VectorXd v(dof());
  for (int i = 0; i < dof(); ++i) v[i] = joints_[i].upper_rad;
  return v;
}

Eigen::VectorXd ArmKinematics::velocityLimits() const {
  Eigen::VectorXd v(dof());
  for (int i = 0; i < dof(); ++i) v[i] = joints_[i].velocity_rad_s;
  return v;
}

}  // namespace capstan::engine
