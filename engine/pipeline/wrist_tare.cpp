#include "engine/pipeline/wrist_tare.h"

#include "engine/pipeline/contact_geometry.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace capstan::engine {
namespace {
// A's relative loop settles within a fifth of a second after the descent
// (its bandwidth is 5 /s, k_f_bandwidth_per_s); the mean starts after it.
constexpr double kSettle_s = 0.2;
}  // namespace

void WristTare::start() {
  taken_.reset();
  ticks_ = 0;
  n_ = 0;
  f_R_.setZero();
  f_L_.setZero();
  tau_R_.setZero();
  tau_L_.setZero();
}

WristTare::Result WristTare::step(const TickContext& ctx, ContactBook& book, MotionPort& port) {
  const long settle = ctx.ticksIn(kSettle_s), span = std::max(1L, ctx.ticksIn(pipeline_.tare_s));
  if (ticks_++ < settle) return Result::kRunning;
  if (n_ < span) {
    f_R_ += ctx.f_R_B;
    f_L_ += ctx.f_L_B;
    tau_R_ += ctx.tau_R_B;
    tau_L_ += ctx.tau_L_B;
    ++n_;
    return Result::kRunning;
  }
  if (n_ == 0) return Result::kDone;
  const double inv = 1.0 / static_cast<double>(n_);
  const Eigen::Vector3d fR = f_R_ * inv, fL = f_L_ * inv, tR = tau_R_ * inv, tL = tau_L_ * inv;
  const Eigen::Vector3d p_R = ctx.X_R.translation(), p_L = ctx.X_L.translation();
  const Eigen::Vector3d u = (p_L - p_R).normalized();
  char buf[256];
  const double off_R = planarAngle(fR, u), off_L = planarAngle(fL, -u);
  if (!bothTaut(fR, fL, pipeline_.tension_N) || off_R > pipeline_.contact_angle_rad ||
      off_L > pipeline_.contact_angle_rad) {
    std::snprintf(buf, sizeof buf,
                  "wrists left as calibrated: the DLO is not straight and taut (pulls %.2f %.2f N, %.1f %.1f deg off "
                  "the gripper line)",
                  fR.norm(), fL.norm(), off_R * 180.0 / std::numbers::pi, off_L * 180.0 / std::numbers::pi);
    book.events.push(PipelineEvent::Kind::kTared, ctx.t_s, -1, buf);
    return Result::kDone;
  }
  // What each wrist should read across the line: the DLO's weight it holds
  // (half the span, the end beyond the grasp), downwards.
  const Eigen::Matrix3d across = Eigen::Matrix3d::Identity() - u * u.transpose();
  const double rho_g = model_.weightPerLength_N_per_m();
  const Eigen::Vector3d w_R(0.0, 0.0, -rho_g * (0.5 * dlo_length_m_ + hanging_right_m_));
  const Eigen::Vector3d w_L(0.0, 0.0, -rho_g * (0.5 * dlo_length_m_ + hanging_left_m_));
  const Eigen::Vector3d res_f_R = across * (fR - w_R), res_f_L = across * (fL - w_L);
  port.tare(Arm::kRight, res_f_R, tR);
  port.tare(Arm::kLeft, res_f_L, tL);
  taken_ = Taken{ctx.X_R, ctx.X_L, u, Eigen::Vector3d(0.0, 0.0, -rho_g * hanging_right_m_),
                 Eigen::Vector3d(0.0, 0.0, -rho_g * hanging_left_m_)};
  std::snprintf(buf, sizeof buf,
                "wrists re-zeroed on the straight DLO: right [%.3f %.3f %.3f] N [%.4f %.4f %.4f] N m, left [%.3f %.3f "
                "%.3f] N [%.4f %.4f %.4f] N m taken off",
                res_f_R.x(), res_f_R.y(), res_f_R.z(), tR.x(), tR.y(), tR.z(), res_f_L.x(), res_f_L.y(), res_f_L.z(),
                tL.x(), tL.y(), tL.z());
  book.events.push(PipelineEvent::Kind::kTared, ctx.t_s, -1, buf);
  return Result::kDone;
}

}  // namespace capstan::engine
