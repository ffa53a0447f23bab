#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace capstan::hardware {

/// ABB Externally Guided Motion (EGM), the messages as ABB's public schema
/// `egm.proto` (package abb.egm, proto2) defines them; field numbers in the
/// comments. Units on the wire: joints in degrees, positions in mm.
enum class EgmMessageType { kUndefined = 0, kCommand = 1, kData = 2, kCorrection = 3, kPathCorrection = 4 };
enum class EgmMotorState { kUndefined = 0, kOn = 1, kOff = 2 };
enum class EgmMciState { kUndefined = 0, kError = 1, kStopped = 2, kRunning = 3 };
enum class EgmRapidState { kUndefined = 0, kStopped = 1, kRunning = 2 };

/// EgmRobot: what the controller sends every cycle (250 Hz).
struct EgmRobotMessage {
  bool has_header = false;                 ///< header = 1
  std::uint32_t seqno = 0;                 ///< header.seqno = 1
  std::uint32_t tm_ms = 0;                 ///< header.tm = 2: controller send time [ms]
  EgmMessageType mtype = EgmMessageType::kUndefined;  ///< header.mtype = 3
  std::vector<double> feedback_joints_deg;           ///< feedBack = 2 .joints = 1 .joints = 1
  std::vector<double> feedback_external_deg;         ///< feedBack.externalJoints = 3
  bool has_feedback_pose = false;
  Eigen::Vector3d feedback_pos_mm = Eigen::Vector3d::Zero();  ///< feedBack.cartesian = 2 .pos = 1
  Eigen::Vector4d feedback_quat = Eigen::Vector4d(1, 0, 0, 0);  ///< .orient = 2: u0 (w), u1, u2, u3
  bool has_feedback_time = false;
  std::uint64_t feedback_sec = 0, feedback_usec = 0;  ///< feedBack.time = 4
  std::vector<double> planned_joints_deg;            ///< planned = 3 .joints = 1
  std::vector<double> planned_external_deg;          ///< planned.externalJoints = 3
  EgmMotorState motor_state = EgmMotorState::kUndefined;  ///< motorState = 4 .state = 1
  EgmMciState mci_state = EgmMciState::kUndefined;        ///< mciState = 5 .state = 1
  bool mci_convergence_met = false;                       ///< mciConvergenceMet = 6
  EgmRapidState rapid_state = EgmRapidState::kUndefined;  ///< rapidExecState = 8 .state = 1
  bool has_utilization = false;
  double utilization_rate = 0.0;                          ///< utilizationRate = 10
};

/// EgmSensor: our answer, joint position guidance with a speed reference.
struct EgmSensorMessage {
  std::uint32_t seqno = 0;
  std::uint32_t tm_ms = 0;
  EgmMessageType mtype = EgmMessageType::kCorrection;
  std::vector<double> planned_joints_deg;    ///< planned = 2 .joints = 1
  std::vector<double> planned_external_deg;  ///< planned.externalJoints = 3
  std::vector<double> speed_joints_deg_s;    ///< speedRef = 3 .joints = 1
  std::vector<double> speed_external_deg_s;  ///< speedRef.externalJoints = 3
};

/// Decodes an EgmRobot datagram. Unknown fields are skipped (forward
/// compatible, as protobuf requires); malformed input returns false with
/// `error` saying what, and never reads outside the buffer.
bool decodeEgmRobot(const std::uint8_t* data, std::size_t size, EgmRobotMessage& out, std::string& error);

/// Encodes an EgmSensor datagram (repeated doubles unpacked, proto2's default).
std::vector<std::uint8_t> encodeEgmSensor(const EgmSensorMessage& msg);

/// YuMi (IRB 14000) on EGM: each arm is a 6-axis robot plus its arm-angle
/// axis (the 7th axis, kinematically third), which travels as the first
/// external joint. The URDF order is joint 1, 2, 7, 3, 4, 5, 6.
struct YumiJointMap {
  static constexpr int kUrdfIndexOfExternal = 2;
  /// 6 robot joints + >= 1 external [deg] -> 7 URDF joints [rad]. False when too few values.
  static bool toUrdf(const std::vector<double>& robot_deg, const std::vector<double>& external_deg,
                     Eigen::VectorXd& q_rad);
  /// 7 URDF joints [rad] -> 6 robot joints and 1 external [deg].
  static void fromUrdf(const Eigen::VectorXd& q_rad, std::vector<double>& robot_deg,
                       std::vector<double>& external_deg);
};

}  // namespace capstan::hardware
