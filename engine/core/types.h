#pragma once

// The ground floor: the value types every layer shares (a measurement of
// the cell, a command to it, the simulator's truth, the feature classes and
// arms). Includes nothing of the engine.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>
#include <string_view>
#include <vector>

namespace capstan::engine {

/// Semantic class S of a feature point v_{i,S} (paper Section III-A).
enum class FeatureClass {
  kGripper,           ///< G: a gripper holding the DLO; pose from forward kinematics.
  kUnilateral,        ///< U: a peg blocking one direction of motion.
  kBilateral,         ///< B: one point of a one-peg (j=1,2) or two-peg (j=1..4) hook.
  kFullyConstrained,  ///< F: a fixture clamping the DLO (all DoFs of the inserted part).
};

/// One-letter name of a class: "G", "U", "B" or "F".
std::string_view toString(FeatureClass c);
/// Parses "G"/"U"/"B"/"F" (or the long names "gripper", "unilateral",
/// "bilateral", "fixture"/"fully_constrained"). Returns false if unknown.
bool parseFeatureClass(std::string_view text, FeatureClass* out);

/// Which arm a gripper feature point is.
enum class Arm { kNone, kRight, kLeft };

using Vector6d = Eigen::Matrix<double, 6, 1>;

/// A wrench as a 6-axis FT sensor reports it, in the sensor frame {S}, about
/// the sensor origin.
struct Wrench {
  Eigen::Vector3d force_N = Eigen::Vector3d::Zero();    ///< [N], in {S}.
  Eigen::Vector3d torque_Nm = Eigen::Vector3d::Zero();  ///< [N m], in {S}, about the origin of {S}.
};

/// The measured state of one arm and its wrist sensor.
struct ArmMeasurement {
  Eigen::VectorXd q_rad;                                  ///< joint positions, URDF order [rad].
  Eigen::VectorXd qdot_rad_s;                             ///< joint velocities [rad/s].
  Eigen::Isometry3d X_BT = Eigen::Isometry3d::Identity(); ///< TCP pose in {B}.
  Vector6d V_BT = Vector6d::Zero();                       ///< TCP twist in {B}: [v (m/s); w (rad/s)].
  Eigen::Isometry3d X_BS = Eigen::Isometry3d::Identity(); ///< FT sensor frame in {B}.
  Wrench wrench_S;                                        ///< the sensor's reading (raw: tool weight and bias in it).
  double wrench_time_s = 0.0;                             ///< time of the sensor sample [s].
  long wrench_sequence = 0;                               ///< sensor sample counter.
};

/// Ground truth of one feature point of the environment (sim only).
struct ContactTruth {
  std::string obstacle;          ///< scenario obstacle name.
  std::string element;           ///< the post or clamp within it ("post1", "clamp").
  FeatureClass cls = FeatureClass::kUnilateral;  ///< its true class.
  int bilateral_index = 0;       ///< j for hook posts, 0 otherwise.
  bool in_contact = false;       ///< the cable touches it this tick.
  /// The feature point: the DLO's own point at the contact (on the cable's
  /// axis, the obstacle's contact point moved out by the cable radius), the
  /// point the force lines pass through and the estimators estimate.
  Eigen::Vector3d contact_now_B = Eigen::Vector3d::Zero();   ///< mean over this tick's contacts [m].
  Eigen::Vector3d contact_mean_B = Eigen::Vector3d::Zero();  ///< running mean over all contact ticks [m].
  /// The paper's "average position of the contacted surface": the obstacle's
  /// contact points themselves.
  Eigen::Vector3d surface_now_B = Eigen::Vector3d::Zero();   ///< mean over this tick's contacts [m].
  Eigen::Vector3d surface_mean_B = Eigen::Vector3d::Zero();  ///< running mean over all contact ticks [m].
  long contact_ticks = 0;        ///< ticks with contact so far.
  Eigen::Vector3d surface_axis_point_B = Eigen::Vector3d::Zero();  ///< a point on the post axis (or the clamp point) [m].
  double surface_radius_m = 0.0; ///< post radius (0 for a clamp).
};

/// What a simulator knows and a real cell does not.
struct GroundTruth {
  bool valid = false;                          ///< false on hardware and replay without truth.
  std::vector<ContactTruth> contacts;          ///< one per post / clamp.
  std::vector<Eigen::Vector3d> cable_B;        ///< cable node positions along the cable [m].
  double cable_tension_right_N = 0.0;          ///< internal cable force next to the right grasp [N].
  double cable_tension_left_N = 0.0;           ///< internal cable force next to the left grasp [N].
  double max_segment_gap_m = 0.0;              ///< largest joint separation in the chain [m].
  double max_stretch = 0.0;                    ///< elongation of the whole chain: sum of joint gaps / length [-].
  double cable_radius_m = 0.0;                 ///< the cable's radius [m] (the scoring gate's allowance).
};

/// Health of a backend.
enum class BackendStatus { kOk, kStarting, kFault, kStopped };

/// One reading of the whole cell, taken at the start of an engine tick.
struct Measurement {
  double t_s = 0.0;                            ///< backend time [s].
  ArmMeasurement right;                        ///< right arm (the lower end of the DLO graph).
  ArmMeasurement left;                         ///< left arm.
  BackendStatus status = BackendStatus::kStarting;
  std::string status_text;                     ///< why, when not kOk.
  GroundTruth truth;                           ///< sim only.
};

/// What the engine asks of the arms for the next control period.
struct Command {
  enum class Mode { kJointVelocity, kCartesianTwist };
  Mode mode = Mode::kJointVelocity;
  Eigen::VectorXd qdot_right_rad_s;  ///< kJointVelocity: right joint velocities [rad/s] (empty = zero).
  Eigen::VectorXd qdot_left_rad_s;   ///< kJointVelocity: left joint velocities [rad/s] (empty = zero).
  Vector6d V_right = Vector6d::Zero();  ///< kCartesianTwist: right TCP twist in {B} [m/s; rad/s].
  Vector6d V_left = Vector6d::Zero();   ///< kCartesianTwist: left TCP twist in {B} [m/s; rad/s].

  /// A command that stops both arms.
  static Command zero() { return {}; }
};

}  // namespace capstan::engine
