#pragma once

#include "engine/core/types.h"
#include "engine/control/robot_model.h"

#include <Eigen/Core>

namespace capstan::engine {

/// Parameters of the differential IK (params `ik:`).
struct IkParams {
  double damping = 0.02;             ///< maximum DLS damping lambda, used near singularities [-].
  double singular_threshold = 0.05;  ///< sigma_min below which damping grows from 0 to lambda [-].
  double limit_margin_rad = 0.05;    ///< no joint is driven closer than this to a position limit [rad].
  double nullspace_gain = 0.5;       ///< gain of the secondary task pulling joints to mid-range [1/s].
};

/// The joint velocities for one arm and how well they meet the twist.
struct IkResult {
  Eigen::VectorXd qdot_rad_s;   ///< joint velocities within every limit [rad/s].
  double scale = 1.0;           ///< factor the whole command was scaled by to meet the velocity limits (<= 1).
  double residual = 0.0;        ///< |J qdot - scale V| / |V| after limits (0 for V = 0).
  int clamped_joints = 0;       ///< joints held at a position-limit margin this tick.
  bool ok() const { return scale > 0.999 && clamped_joints == 0 && residual < 0.05; }
};

/// Differential inverse kinematics of one 7-DoF arm: damped least squares
/// qdot = J^T (J J^T + lambda^2 I)^-1 V with lambda growing only near a
/// singularity, plus the redundancy used to keep the joints away from their
/// limits (a null-space pull towards mid-range). A joint that would pass its
/// position-limit margin within dt is clamped there and the twist re-solved
/// with the others. When a joint velocity would exceed its limit the whole
/// command is scaled down (direction kept) and the scale is reported, never
/// clipped per joint. Never throws; non-finite input gives zero velocities.
class DifferentialIk {
 public:
  explicit DifferentialIk(IkParams params = {}) : params_(params) {}
  IkResult solve(const ArmKinematics& arm, const Eigen::VectorXd& q, const Vector6d& V_BT, double dt_s) const;
  const IkParams& params() const { return params_; }

 private:
  IkParams params_;
};

}  // namespace capstan::engine
