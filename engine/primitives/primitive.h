#pragma once

#include "engine/backend/backend.h"
#include "engine/control/hybrid_controller.h"
#include "engine/model/dlo_graph.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cmath>

#include <string>

namespace capstan::engine {

/// Limits every primitive enforces; breaching one stops it with the reason.
struct SafetyLimits {
  double max_tension_N = 6.0;                                     ///< on either wrist's cable force [N].
  Eigen::Vector3d workspace_min_B_m = Eigen::Vector3d(0.15, -0.45, 0.0);  ///< TCP box [m].
  Eigen::Vector3d workspace_max_B_m = Eigen::Vector3d(0.70, 0.45, 0.45);  ///< [m].
  double max_tcp_speed_m_s = 0.10;     ///< linear TCP speed; faster commands are scaled down [m/s].
  double max_tcp_rate_rad_s = 0.8;     ///< angular TCP rate; likewise [rad/s].
};

/// What a primitive sees each tick: the arms and the compensated forces.
/// f_R_B / f_L_B are the forces the DLO exerts on each gripper in {B} (tool
/// weight and bias removed); the robot applies their opposite.
struct TickContext {
  double t_s = 0.0;                                        ///< [s]
  double dt_s = 0.004;                                     ///< control period [s].
  Eigen::Isometry3d X_R = Eigen::Isometry3d::Identity();   ///< right TCP in {B}.
  Eigen::Isometry3d X_L = Eigen::Isometry3d::Identity();   ///< left TCP in {B}.
  Vector6d V_R = Vector6d::Zero();                         ///< right TCP twist [m/s; rad/s].
  Vector6d V_L = Vector6d::Zero();                         ///< left TCP twist.
  Eigen::Vector3d f_R_B = Eigen::Vector3d::Zero();         ///< DLO force on the right gripper [N].
  Eigen::Vector3d f_L_B = Eigen::Vector3d::Zero();         ///< DLO force on the left gripper [N].
  Eigen::Vector3d tau_R_B = Eigen::Vector3d::Zero();       ///< its torque about the right TCP, in {B} [N m].
  Eigen::Vector3d tau_L_B = Eigen::Vector3d::Zero();       ///< about the left TCP [N m].
  const DloGraph* graph = nullptr;                         ///< the live graph (may be null in unit tests).
  double elasticity_N_per_m = 0.0;                         ///< estimated DLO elasticity (0: unknown).
  const SafetyLimits* safety = nullptr;
  const HybridGains* gains = nullptr;

  const Eigen::Isometry3d& pose(Arm a) const { return a == Arm::kLeft ? X_L : X_R; }
  const Eigen::Vector3d& force(Arm a) const { return a == Arm::kLeft ? f_L_B : f_R_B; }
  /// The control period, 250 Hz's when the context gives none [s].
  double period_s() const { return dt_s > 0.0 ? dt_s : 0.004; }
  /// A duration in whole ticks of the period. Durations are counted in
  /// ticks, not compared in seconds: a replay's times are the recording's
  /// to 12 digits, and a boundary met exactly must not move.
  long ticksIn(double seconds) const { return std::lround(seconds / period_s()); }
};

/// The Cartesian command of both arms for one tick: TCP twists in {B}.
struct ArmTwists {
  Vector6d V_R = Vector6d::Zero();
  Vector6d V_L = Vector6d::Zero();
  Vector6d& of(Arm a) { return a == Arm::kLeft ? V_L : V_R; }
};

enum class PrimitiveState { kIdle, kRunning, kDone, kFailed };
std::string_view toString(PrimitiveState s);

/// A primitive's state and, when it ended, why.
struct PrimitiveStatus {
  PrimitiveState state = PrimitiveState::kIdle;
  std::string reason;       ///< why it is done or failed ("distance reached", "tension 7.1 N above 6 N", ...).
  double progress = 0.0;    ///< 0..1 of its end condition.
};

/// A manipulation primitive (paper Section V and Fig. 5; METHOD.md section 5
/// for our reading). start() latches the starting poses; step() returns the
/// arms' twists for one tick and updates the status. After done or failed,
/// step() returns zero twists. Never throws.
class Primitive {
 public:
  virtual ~Primitive() = default;
  virtual std::string name() const = 0;
  void start(const TickContext& ctx);
  ArmTwists step(const TickContext& ctx);
  const PrimitiveStatus& status() const { return status_; }
  bool running() const { return status_.state == PrimitiveState::kRunning; }
  /// Stops it from outside (operator, pipeline) with a reason.
  void abort(const std::string& reason);

 protected:
  virtual void onStart(const TickContext& ctx) = 0;
  virtual ArmTwists onStep(const TickContext& ctx) = 0;
  void finish(const std::string& reason, double progress = 1.0);
  void fail(const std::string& reason);
  void setProgress(double p) { status_.progress = p; }
  double k_f(const TickContext& ctx) const;
  static Vector6d twist(const TaskSpaceCommand& cmd, const Eigen::Isometry3d& X, const Eigen::Vector3d& f_applied,
                        const TickContext& ctx, double k_f);

 private:
  PrimitiveStatus status_;
};

/// Applies the safety limits: scales each arm's twist down to the speed
/// limits (returns the smallest scale), and reports a breach of the tension
/// limit or the workspace box as a reason (empty when none).
std::string safetyBreach(const TickContext& ctx);
double limitSpeed(ArmTwists* twists, const SafetyLimits& limits);

/// Rotation about the base z axis by angle [rad].
Eigen::Matrix3d rotZ(double angle_rad);

}  // namespace capstan::engine
