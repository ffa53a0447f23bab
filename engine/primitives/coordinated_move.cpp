#include "engine/primitives/coordinated_move.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace capstan::engine {

namespace {
// The feed-forward needs both spans taut enough to show their direction (a
// quarter of f_d: 0.5 N at 2 N, 25 times the sensors' noise at rest) and is
// bounded by twice the motion's speed (a span at 60 deg from u asks 1.7 times).
constexpr double kFeedForwardPull = 0.25;
constexpr double kFeedForwardMaxRate = 2.0;
constexpr double kFeedForwardMinPull_N = 0.05;  // whatever f_d: a direction needs a pull
// Spans turned farther than this from the gripper line give none.
constexpr double kFeedForwardMaxTurn_rad = 60.0 * std::numbers::pi / 180.0;
}  // namespace

PathPoint sweepPath(double t, double D, double v, int cycles, bool symmetric) {
  PathPoint out;
  if (D <= 0.0 || v <= 0.0) {
    out.done = true;
    return out;
  }
  const double leg = D / v;
  if (symmetric && cycles > 0) {
    // 0 -> +D -> -D -> 0 per cycle: four quarter legs.
    const double period = 4.0 * leg;
    if (t >= period * cycles) {
      out.done = true;
      return out;
    }
    const double ph = std::fmod(t, period);
    if (ph < leg) {
      out.s_m = v * ph;
    } else if (ph < 3.0 * leg) {
      out.s_m = D - v * (ph - leg);
      out.sign = -1;
    } else {
      out.s_m = -D + v * (ph - 3.0 * leg);
    }
    return out;
  }
  if (cycles <= 0) {
    out.s_m = std::min(v * t, D);
    out.done = t >= leg;
    return out;
  }
  const double total = 2.0 * leg * cycles;
  if (t >= total) {
    out.done = true;
    return out;
  }
  const double phase = std::fmod(t, 2.0 * leg);
  if (phase < leg) {
    out.s_m = v * phase;
  } else {
    out.s_m = D - v * (phase - leg);
    out.sign = -1;
  }
  return out;
}

Eigen::Matrix3d lineFrame(const Eigen::Vector3d& line_B) {
  const Eigen::Vector3d x = line_B.norm() > 1e-9 ? Eigen::Vector3d(line_B.normalized()) : Eigen::Vector3d::UnitY();
  Eigen::Vector3d z = Eigen::Vector3d::UnitZ() - x.z() * x;
  z = z.norm() > 1e-6 ? Eigen::Vector3d(z.normalized()) : Eigen::Vector3d(x.unitOrthogonal());
  Eigen::Matrix3d R;
  R.col(0) = x;
  R.col(1) = z.cross(x);
  R.col(2) = z;
  return R;
}

double pathHoldingSeparationRate(const Eigen::Vector3d& f_R_B, const Eigen::Vector3d& f_L_B,
                                 const Eigen::Vector3d& u_B, const Eigen::Vector3d& v_abs_B, double min_pull_N,
                                 double max_rate_m_s) {
  const auto planar = [](const Eigen::Vector3d& v) { return Eigen::Vector2d(v.x(), v.y()); };
  const Eigen::Vector2d fR = planar(f_R_B), fL = planar(f_L_B), v = planar(v_abs_B);
  const Eigen::Vector2d u = planar(u_B).normalized();
  if (!(fR.norm() >= min_pull_N && fL.norm() >= min_pull_N) || !u.allFinite() || !v.allFinite()) return 0.0;
  const Eigen::Vector2d dR = fR.normalized(), dL = fL.normalized();
  const double across = (dR - dL).dot(u);  // 2 on a straight DLO
  if (across < 2.0 * std::cos(kFeedForwardMaxTurn_rad)) return 0.0;
  const double rate = 2.0 * (dR + dL).dot(v) / across;
  return std::clamp(rate, -max_rate_m_s, max_rate_m_s);
}

void CoordinatedMove::onStart(const TickContext& ctx) {
  const Eigen::Isometry3d X_abs = DualArm::absolutePose(ctx.X_R, ctx.X_L);
  p_abs0_ = X_abs.translation();
  Q_abs0_ = Eigen::Quaterniond(X_abs.rotation());
  Q_rel0_ = Eigen::Quaterniond(ctx.X_R.rotation().transpose() * ctx.X_L.rotation());
  R_BC_rel_ = lineFrame(ctx.X_L.translation() - ctx.X_R.translation());
  dir_ = p_.direction_B.norm() > 1e-9 ? Eigen::Vector3d(p_.direction_B.normalized()) : Eigen::Vector3d::Zero();
  t0_ = ctx.t_s;
  travelled_m_ = 0.0;
}

ArmTwists CoordinatedMove::onStep(const TickContext& ctx) {
  const PathPoint path = sweepPath(ctx.t_s - t0_, p_.distance_m, p_.speed_m_s, p_.back_and_forth, p_.symmetric);
  leg_ = path.sign;
  const Eigen::Isometry3d X_abs = DualArm::absolutePose(ctx.X_R, ctx.X_L);
  travelled_m_ = (X_abs.translation() - p_abs0_).dot(dir_);
  if (path.done) {
    finish("distance reached");
    return {};
  }
  setProgress(p_.back_and_forth > 0 ? (ctx.t_s - t0_) / ((p_.symmetric ? 4.0 : 2.0) * p_.back_and_forth *
                                                           p_.distance_m / p_.speed_m_s)
                                    : path.s_m / p_.distance_m);
  // Absolute: position along the path, orientation held. {C}_abs = {B}.
  TaskSpaceCommand abs;
  abs.x_d_C = p_abs0_ + dir_ * path.s_m;
  abs.v_ff_C = dir_ * (p_.speed_m_s * path.sign);
  abs.Q_d_C = Q_abs0_;
  // Relative: force along the gripper-gripper line, relative orientation held.
  const Eigen::Vector3d p_rel = ctx.X_L.translation() - ctx.X_R.translation();
  TaskSpaceCommand rel;
  rel.R_BC = R_BC_rel_;
  rel.force_linear = {true, false, false};
  rel.f_d_C = Eigen::Vector3d(p_.tension_N, 0.0, 0.0);
  rel.x_d_C = Eigen::Vector3d::Zero();  // across the start line: stay on it
  // Orientation of the left gripper relative to the right one, in {B}.
  rel.Q_d_C = Eigen::Quaterniond(rel.R_BC.transpose() * ctx.X_R.rotation() * Q_rel0_.toRotationMatrix());
  Eigen::Isometry3d X_rel = Eigen::Isometry3d::Identity();
  X_rel.translation() = p_rel;
  X_rel.linear() = ctx.X_L.rotation();
  const Eigen::Vector3d f_rel = DualArm::relativeForce(-ctx.f_R_B, -ctx.f_L_B);
  const double kf = k_f(ctx);
  Vector12d zeta;
  zeta.head<6>() = twist(abs, X_abs, Eigen::Vector3d::Zero(), ctx, kf);
  zeta.tail<6>() = twist(rel, X_rel, f_rel, ctx, kf);
  // Ours: the force row's velocity feed-forward. Eq. (10) alone is a
  // proportional loop of k_f = bandwidth / elasticity, a few mm/s per N on a
  // stiff cable: with the DLO wrapped on posts behind the motion it lagged
  // the path's shortening, the tension climbed to twice f_d (and turned legs
  // back on the limit), and when the sweep reversed the DLO went slack for
  // 18 s (two-slot cell 36 of tuning seed 4), blind to the slot's other post.
  // The feed-forward moves the grippers as the path asks, so the loop only
  // corrects what the geometry does not say (friction, elasticity).
  const double ff = pathHoldingSeparationRate(ctx.f_R_B, ctx.f_L_B, R_BC_rel_.col(0), abs.v_ff_C,
                                              std::max(kFeedForwardPull * p_.tension_N, kFeedForwardMinPull_N),
                                              kFeedForwardMaxRate * p_.speed_m_s);
  zeta.segment<3>(6) += ff * R_BC_rel_.col(0);
  const Vector12d ind = DualArm::individualFromCoordinated(zeta);
  ArmTwists out;
  out.V_R = ind.head<6>();
  out.V_L = ind.tail<6>();
  return out;
}

}  // namespace capstan::engine
