#pragma once

#include "engine/hardware/egm_messages.h"
#include "engine/hardware/stream_stats.h"
#include "engine/hardware/udp_socket.h"

#include <Eigen/Core>

#include <condition_variable>
#include <mutex>
#include <string>

namespace capstan::hardware {

struct EgmConfig {
  std::string name = "egm";    ///< for messages: "egm right".
  Endpoint local;              ///< where the controller sends (default port 6511 left, 6512 right).
  Endpoint controller;         ///< the only address accepted (its port is learned from its datagrams).
};

/// The latest state one arm's controller reported.
struct EgmState {
  bool valid = false;
  std::uint64_t count = 0;                 ///< accepted messages so far (a new one each cycle).
  std::uint32_t seqno = 0;
  std::uint32_t tm_ms = 0;
  Eigen::VectorXd q_rad;                   ///< feedback joints, URDF order [rad].
  Eigen::VectorXd q_planned_rad;           ///< planned joints (empty when absent).
  EgmMotorState motor = EgmMotorState::kUndefined;
  EgmMciState mci = EgmMciState::kUndefined;
  EgmRapidState rapid = EgmRapidState::kUndefined;
  SteadyClock::time_point received{};
};

/// An EGM client for one arm: the controller sends EgmRobot at its cycle
/// (250 Hz) to our port; a thread receives, checks the peer, decodes, keeps
/// the latest state; send() answers with an EgmSensor to whoever sent the
/// last accepted message.
class EgmClient {
 public:
  explicit EgmClient(EgmConfig config);
  ~EgmClient();
  EgmClient(const EgmClient&) = delete;
  EgmClient& operator=(const EgmClient&) = delete;

  bool start(std::string& error);
  void stop();
  /// The latest state.
  EgmState latest() const;
  /// Waits until a message newer than `after_count` arrives or the deadline passes.
  bool waitNewer(std::uint64_t after_count, SteadyClock::time_point deadline) const;
  /// Sends a joint reference [rad, URDF order] with its speed [rad/s].
  bool sendJoints(const Eigen::VectorXd& q_ref_rad, const Eigen::VectorXd& qdot_ref_rad_s);
  StreamStats stats() const;
  const EgmConfig& config() const { return config_; }
  /// The port bound (the configured one, or the ephemeral one when it was 0).
  std::uint16_t localPort() const { return receiver_.localPort(); }

 private:
  void onDatagram(const std::vector<std::uint8_t>& buf, const Endpoint& from);  // the receiver's thread

  EgmConfig config_;
  mutable std::mutex mutex_;
  mutable std::condition_variable cv_;
  StreamStats stats_;
  SequenceTracker sequence_;
  RateMeter rate_;
  EgmState state_;
  Endpoint reply_to_;
  bool have_peer_ = false;
  std::uint32_t out_seq_ = 0;
  UdpReceiver receiver_;  // last: its thread is joined before the state above goes
};

}  // namespace capstan::hardware
