#pragma once

#include "engine/backend/backend.h"
#include "engine/control/robot_model.h"
#include "engine/hardware/egm_client.h"
#include "engine/hardware/hardware_config.h"
#include "engine/hardware/netft_client.h"

#include <memory>
#include <string>
#include <vector>

namespace capstan::hardware {

/// The real cell: YuMi's two arms over EGM, two ATI sensors over Net F/T.
///
/// read() blocks until both arms' controllers have sent this cycle's
/// EgmRobot (EGM is the clock: 250 Hz), takes each sensor's sample for the
/// tick, runs FK for the TCP and sensor poses and the watchdog; write()
/// answers each arm with joint position references (integrated from the
/// commanded velocities, never more than max_tracking_error ahead of the
/// measured joints, inside the URDF limits) and the velocities as speed
/// references.
///
/// Safety: the watchdog faults the backend when an arm is silent for
/// egm_missed_cycles cycles or a sensor for ft_timeout; a raw force or
/// torque above its limit, a sensor status word or an arm whose motors or
/// EGM stop does too. A fault latches (clearFault() releases it) and, while
/// it holds, write() sends the joints as they were when it fired, with zero
/// speed, whatever it is asked.
class HardwareBackend : public engine::Backend {
 public:
  HardwareBackend(HardwareConfig config, const engine::RobotModel& robot);
  ~HardwareBackend() override;

  /// Opens the four streams. False (error set) when a socket cannot be bound.
  bool connect(std::string& error);
  /// Asks both boxes to zero their reading (Net F/T software bias).
  bool biasSensors();
  /// Releases a latched fault (the operator's reset).
  void clearFault();

  engine::BackendCapabilities capabilities() const override;
  engine::Measurement read() override;
  void write(const engine::Command& command) override;
  void stop() override;

  /// The four streams' counters, in the order egm right, egm left, ft right, ft left.
  std::vector<StreamStats> streamStats() const;
  const HardwareConfig& config() const { return config_; }
  /// The port an arm's EGM client listens on (after connect()).
  std::uint16_t egmPort(engine::Arm arm) const;
  /// The port an arm's Net F/T client receives records on (after connect()).
  std::uint16_t ftPort(engine::Arm arm) const;
  /// Velocity commands scaled down to the joint limits so far.
  long velocityClamps() const { return velocity_clamps_; }

 private:
  struct Arm {
    const ArmConfig* cfg = nullptr;
    const engine::ArmKinematics* kin = nullptr;
    std::unique_ptr<EgmClient> egm;
    std::unique_ptr<NetFtClient> ft;
    std::uint64_t last_count = 0;
    Eigen::VectorXd q, q_prev, q_ref, hold;
    bool seeded = false;
    FtSample ft_last;
  };
  bool fillArm(Arm& a, engine::ArmMeasurement& out, double dt, std::string& why);
  void commandArm(Arm& a, const Eigen::VectorXd& qdot, bool hold);
  void latchFault(const std::string& why);

  HardwareConfig config_;
  const engine::RobotModel& robot_;
  Arm right_, left_;
  bool connected_ = false;
  bool stopped_ = false;
  bool streaming_ = false;   ///< every stream has delivered once.
  bool fault_ = false;
  std::string fault_text_;
  SteadyClock::time_point t0_{};
  double last_t_ = 0.0;
  long velocity_clamps_ = 0;
};

}  // namespace capstan::hardware
