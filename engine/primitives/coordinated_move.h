#pragma once

#include "engine/primitives/primitive.h"

namespace capstan::engine {

/// Primitive A (Fig. 5, METHOD.md 5): coordinated control. The absolute
/// motion is position-controlled along a direction (one way, or back and
/// forth); the relative motion is force-controlled along the gripper-gripper
/// line to hold the tension, position-controlled across it; both
/// orientations are held.
///   {C}_abs = {B}; Sigma_abs = 0.
///   {C}_rel: x along p_L - p_R at the start, z as near to z_B as possible;
///   Sigma_rel = diag(1 0 0 0 0 0),
///   C f_d = (tension, 0, 0) (the pull the robot applies between the grippers).
/// Ends when the path is done ("distance reached").
struct CoordinatedMoveParams {
  Eigen::Vector3d direction_B = -Eigen::Vector3d::UnitZ();  ///< absolute motion direction (normalised on start).
  double distance_m = 0.05;   ///< path length one way [m].
  double speed_m_s = 0.02;    ///< [m/s].
  int back_and_forth = 0;     ///< 0: one way; N: N cycles out and back.
  bool symmetric = false;     ///< back and forth about the start: out +d, back to -d, return to 0.
  double tension_N = 2.0;     ///< f_d on the gripper-gripper line [N].
};

class CoordinatedMove : public Primitive {
 public:
  explicit CoordinatedMove(CoordinatedMoveParams p) : p_(std::move(p)) {}
  std::string name() const override { return "A"; }
  /// Distance travelled along the path so far [m].
  double travelled_m() const { return travelled_m_; }
  /// Sign of the current leg: +1 out, -1 back.
  int leg() const { return leg_; }
  const CoordinatedMoveParams& params() const { return p_; }

 protected:
  void onStart(const TickContext& ctx) override;
  ArmTwists onStep(const TickContext& ctx) override;

 private:
  CoordinatedMoveParams p_;
  Eigen::Vector3d p_abs0_, dir_;
  Eigen::Quaterniond Q_abs0_, Q_rel0_;
  Eigen::Matrix3d R_BC_rel_ = Eigen::Matrix3d::Identity();
  double t0_ = 0.0, travelled_m_ = 0.0;
  int leg_ = 1;
};

/// Path parameter of a one-way or back-and-forth motion at time t from its
/// start: position along the direction in [0, distance] and its velocity
/// sign; done when the path is complete. Shared by A and B.
struct PathPoint {
  double s_m = 0.0;
  int sign = 1;
  bool done = false;
};
PathPoint sweepPath(double t_s, double distance_m, double speed_m_s, int back_and_forth, bool symmetric = false);

/// A right-handed frame with x along line_B and z as near to z_B as possible.
Eigen::Matrix3d lineFrame(const Eigen::Vector3d& line_B);

/// Ours: the rate of separation along u (the unit gripper-gripper line) that
/// keeps the DLO's path length between the grippers constant while both move
/// at v_abs, from the directions the cable leaves each gripper (its pull on
/// it, f_R and f_L in {B}), in the board's plane [m/s]. With the path
/// L = |p_R - c_1| + ... + |c_n - p_L| over fixed contacts c_i,
///   dL/dt = -(d_R + d_L) . v_abs + (d_R - d_L) . u s / 2 = 0.
/// A straight DLO gives 0; one wrapped on a post behind the motion gives the
/// approach the wrap asks for, and its reverse the moment the motion reverses.
/// 0 when either pull is under min_pull_N (a slack DLO shows no direction) or
/// the spans turn by more than 60 deg from u; at most max_rate_m_s.
double pathHoldingSeparationRate(const Eigen::Vector3d& f_R_B, const Eigen::Vector3d& f_L_B,
                                 const Eigen::Vector3d& u_B, const Eigen::Vector3d& v_abs_B, double min_pull_N,
                                 double max_rate_m_s);

}  // namespace capstan::engine
