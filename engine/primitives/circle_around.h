#pragma once

#include "engine/primitives/primitive.h"

#include <cmath>

namespace capstan::engine {

/// Primitive C (METHOD.md 5): one arm moves on a circle about the vertical
/// axis through p_i, the radial direction force-controlled (it holds the
/// tension of its span), tangential and vertical position-controlled, the
/// gripper turning with the circle; the other arm holds its pose.
///   {C}: origin on the axis, x radial out to the TCP, z = z_B, y tangential;
///   Sigma = diag(1 0 0 0 0 0), C f_d = (tension, 0, 0), tangential velocity
///   omega r. Ends when the signed angle spanned reaches `angle_rad`.
struct CircleAroundParams {
  Arm mover = Arm::kLeft;
  Eigen::Vector3d center_B = Eigen::Vector3d::Zero();  ///< p_i: a point on the vertical axis [m].
  double angle_rad = 1.0471975511965976;   ///< signed: + counterclockwise about z_B [rad].
  double angular_speed_rad_s = 0.25;       ///< [rad/s].
  double tension_N = 2.0;                  ///< f_d of the mover's span [N].
  bool turn_gripper = true;                ///< rotate the gripper with the circle.
  /// Radius of the round the cable wraps at p_i: the peg's plus the DLO's
  /// [m]. 0 = a point contact (the paper's model). Circling wraps (or
  /// unwraps) the cable by wrap_radius per radian, so the free length, and
  /// the commanded radius, shrink (grow) by that much: it is fed forward on
  /// the radial (force) row.
  double wrap_radius_m = 0.0;
};

class CircleAround : public Primitive {
 public:
  explicit CircleAround(CircleAroundParams p) : p_(std::move(p)) {}
  std::string name() const override { return "C"; }
  /// What it was asked: the mover, the centre, the signed angle to span.
  const CircleAroundParams& params() const { return p_; }
  /// Signed angle spanned so far [rad].
  double spanned_rad() const { return spanned_rad_; }
  /// Starting radius [m].
  double radius0_m() const { return r0_; }
  /// The commanded radius now: r0 -+ wrap_radius |angle spanned| [m].
  double commandedRadius_m() const { return r0_ + wrap_sign_ * p_.wrap_radius_m * std::abs(spanned_rad_); }

 protected:
  void onStart(const TickContext& ctx) override;
  ArmTwists onStep(const TickContext& ctx) override;

 private:
  CircleAroundParams p_;
  Arm other_ = Arm::kRight;
  Eigen::Vector3d p_mover0_, p_other0_;
  Eigen::Quaterniond Q_mover0_, Q_other0_;
  double z0_ = 0.0, r0_ = 0.0, spanned_rad_ = 0.0;
  double wrap_sign_ = -1.0;  // -1: circling wraps more cable on p_i (the radius shrinks); +1: unwraps
};

/// The circle frame {C} about a vertical axis through c for a TCP at p.
Eigen::Matrix3d circleFrame(const Eigen::Vector3d& c_B, const Eigen::Vector3d& p_B);
/// Signed angle about z_B from (a - c) to (b - c), horizontal parts [rad].
double angleAboutZ(const Eigen::Vector3d& c_B, const Eigen::Vector3d& a_B, const Eigen::Vector3d& b_B);
/// The hybrid command of an arm circling the vertical axis through c (C and
/// D): {C} the circle frame, radial force f_d, tangential velocity
/// sign * omega * r, the start height z0, the gripper turned by the angle
/// spanned from its start orientation R0.
TaskSpaceCommand circleCommand(const Eigen::Vector3d& c_B, const Eigen::Vector3d& p_B, double z0_m, double sign,
                               double omega_rad_s, double tension_N, double spanned_rad, const Eigen::Matrix3d& R0,
                               bool turn_gripper = true);
/// The hybrid command of an arm pulling along a line (B's holder, D's
/// follower): {C} x along line_B, force f_d along it, the rest held at the
/// start position p0 and orientation Q0.
TaskSpaceCommand pullAlongLine(const Eigen::Vector3d& line_B, double tension_N, const Eigen::Vector3d& p0_B,
                               const Eigen::Quaterniond& Q0);
/// How far a circle about the vertical axis through c has come from p0 to p
/// towards the signed angle target (C and D): the signed angle spanned, the
/// fraction done, whether it is reached, and the sign of the target.
struct CircleProgress {
  double spanned_rad = 0.0;
  double progress = 0.0;
  bool reached = false;
  double sign = 1.0;
};
CircleProgress circleProgress(const Eigen::Vector3d& c_B, const Eigen::Vector3d& p0_B, const Eigen::Vector3d& p_B,
                              double target_rad);
/// Adds to a line-pulling arm's twist the lead arm's velocity along the
/// command's line (x of its {C}), so the span between them keeps its length
/// and the force loop only corrects what is left (B's holder, D's follower).
void feedForwardAlongLine(const TaskSpaceCommand& pull, const Vector6d& lead, Vector6d* twist);
/// The twist that holds an arm at its start pose.
Vector6d holdPose(const Eigen::Isometry3d& X, const Eigen::Vector3d& p0, const Eigen::Quaterniond& Q0,
                  const TickContext& ctx);

}  // namespace capstan::engine
