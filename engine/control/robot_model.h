#pragma once

#include "engine/model/feature_point.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace capstan::engine {

/// One revolute joint of an arm chain, from the URDF.
struct JointInfo {
  std::string name;              ///< URDF joint name.
  double lower_rad = 0.0;        ///< position limit [rad].
  double upper_rad = 0.0;        ///< position limit [rad].
  double velocity_rad_s = 0.0;   ///< velocity limit [rad/s].
  Eigen::Isometry3d X_PJ = Eigen::Isometry3d::Identity();  ///< joint frame in its parent link (origin).
  Eigen::Vector3d axis_J = Eigen::Vector3d::UnitZ();       ///< rotation axis in the joint frame (unit).
};

/// A simple visual of a link for the console: a primitive in the link frame.
struct LinkVisual {
  enum class Shape { kBox, kCylinder, kSphere };
  std::string link;                                           ///< URDF link name.
  Shape shape = Shape::kBox;
  Eigen::Vector3d size_m = Eigen::Vector3d::Zero();           ///< box: x y z; cylinder: radius, length, 0; sphere: radius.
  Eigen::Isometry3d X_LV = Eigen::Isometry3d::Identity();     ///< visual origin in the link frame.
  Eigen::Vector4d rgba = Eigen::Vector4d(0.7, 0.7, 0.7, 1.0);
};

/// Kinematics of one serial arm: base frame {B} -> 7 revolute joints -> the
/// wrist force-torque sensor frame {S} -> the gripper TCP frame {T}.
/// Poses are X_BT (pose of T in B); positions in m, angles in rad.
class ArmKinematics {
 public:
  ArmKinematics() = default;
  ArmKinematics(std::vector<JointInfo> joints, Eigen::Isometry3d X_BR, Eigen::Isometry3d X_7S,
                Eigen::Isometry3d X_7T, std::vector<std::string> link_names);

  int dof() const { return static_cast<int>(joints_.size()); }
  const std::vector<JointInfo>& joints() const { return joints_; }

  /// Pose of the TCP in {B} for joint positions q (size dof()).
  Eigen::Isometry3d tcpPose(const Eigen::VectorXd& q) const;
  /// Pose of the FT sensor frame in {B}.
  Eigen::Isometry3d sensorPose(const Eigen::VectorXd& q) const;
  /// Poses in {B} of every link frame of the chain (dof() + 1: the chain's
  /// root link, then the child link of each joint), for drawing.
  std::vector<Eigen::Isometry3d> linkPoses(const Eigen::VectorXd& q) const;
  /// Names of the links linkPoses() returns, in the same order.
  const std::vector<std::string>& linkNames() const { return link_names_; }
  /// Geometric Jacobian of the TCP in {B}: [v; w] = J(q) qdot, 6 x dof().
  Eigen::Matrix<double, 6, Eigen::Dynamic> jacobian(const Eigen::VectorXd& q) const;
  /// True if every q_j lies within its limits (inclusive, tol in rad).
  bool withinLimits(const Eigen::VectorXd& q, double tol = 1e-9) const;
  /// q clamped into the limits.
  Eigen::VectorXd clampToLimits(const Eigen::VectorXd& q) const;
  Eigen::VectorXd lowerLimits() const;
  Eigen::VectorXd upperLimits() const;
  Eigen::VectorXd velocityLimits() const;

 private:
  std::vector<JointInfo> joints_;
  Eigen::Isometry3d X_BR_ = Eigen::Isometry3d::Identity();  // chain root link in {B}
  Eigen::Isometry3d X_7S_ = Eigen::Isometry3d::Identity();  // sensor in the last joint's child link
  Eigen::Isometry3d X_7T_ = Eigen::Isometry3d::Identity();  // TCP in the last joint's child link
  std::vector<std::string> link_names_;
};

/// The dual-arm robot from its URDF (resources/robots/yumi.urdf).
class RobotModel {
 public:
  /// Parses the URDF with urdfdom and extracts both arms: the chains from the
  /// root link to the links named `<side>_ft_sensor` and `<side>_tcp`
  /// (side = "right" / "left" prefixes given by the URDF's convention, see
  /// the .cpp). Throws ConfigError naming the file and the missing or bad
  /// element (not a file, malformed XML, a missing link, a non-revolute joint
  /// in an arm, a joint without limits).
  static RobotModel loadUrdf(const std::string& file);
  /// The same from URDF text; `name` stands for the file in messages.
  static RobotModel parseUrdf(const std::string& xml, const std::string& name);
  /// resources/robots/yumi.urdf of this build.
  static std::string defaultUrdfPath();
  /// The model of defaultUrdfPath(), loaded once per process (thread-safe)
  /// for the runners that share it. Throws ConfigError as loadUrdf does.
  static const RobotModel& defaultModel();

  const ArmKinematics& arm(Arm a) const { return a == Arm::kLeft ? left_ : right_; }
  /// A joint configuration away from limits and singularities with both
  /// TCPs in front of the robot above the table (the URDF's "home").
  Eigen::VectorXd home(Arm a) const { return a == Arm::kLeft ? home_left_ : home_right_; }
  const std::vector<LinkVisual>& visuals() const { return visuals_; }

 private:
  ArmKinematics right_, left_;
  Eigen::VectorXd home_right_, home_left_;
  std::vector<LinkVisual> visuals_;
};

}  // namespace capstan::engine
