#include "engine/pipeline/wrist_drift.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace capstan::engine {

void WristDrift::start() {
  followed_R_.setZero();
  followed_L_.setZero();
  taken_R_.setZero();
  taken_L_.setZero();
  followed_s_ = 0.0;
  still_ticks_ = 0;
  applied_ = false;
  closed_ = false;
}

void WristDrift::close(const TickContext& ctx, ContactBook& book) {
  if (closed_) return;
  closed_ = true;
  if (!applied_) return;
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "the wrists' drift across the gripper line, followed for %.1f s while the DLO hung free and the "
                "grippers did not move across it: right [%.4f %.4f %.4f] N, left [%.4f %.4f %.4f] N taken off",
                followed_s_, taken_R_.x(), taken_R_.y(), taken_R_.z(), taken_L_.x(), taken_L_.y(), taken_L_.z());
  book.events.push(PipelineEvent::Kind::kTared, ctx.t_s, -1, buf);
}

void WristDrift::step(const TickContext& ctx, bool contact, bool free_taut, bool apply, ContactBook& book,
                      MotionPort& port) {
  if (!(pipeline_.drift_tau_s > 0.0) || !(pipeline_.drift_max_N > 0.0) || closed_) return;
  if (contact) {
    close(ctx, book);  // the DLO may now lie on what it met: it no longer tells the drift
    return;
  }
  const Eigen::Vector3d u = ctx.X_L.translation() - ctx.X_R.translation();
  const Eigen::Vector3d across = Eigen::Vector3d(-u.y(), u.x(), 0.0).normalized();  // zero for grippers one above the other
  const bool still = free_taut && !across.isZero() && std::abs(ctx.V_R.head<3>().dot(across)) < kStill_m_s &&
                     std::abs(ctx.V_L.head<3>().dot(across)) < kStill_m_s;
  still_ticks_ = still ? still_ticks_ + 1 : 0;
  if (still_ticks_ > ctx.ticksIn(kStillFor_s)) {
    // What a wrist reads across the line plus what was taken off already:
    // the drift since the tare; followed by dt / tau, along this line only.
    const double gain = std::min(1.0, ctx.period_s() / pipeline_.drift_tau_s);
    const auto follow = [&](const Eigen::Vector3d& f, const Eigen::Vector3d& taken, Eigen::Vector3d& followed) {
      const double seen = (f + taken).dot(across), had = followed.dot(across);
      followed = (had + gain * (seen - had)) * across;
      if (followed.norm() > pipeline_.drift_max_N) followed *= pipeline_.drift_max_N / followed.norm();
    };
    follow(ctx.f_R_B, taken_R_, followed_R_);
    follow(ctx.f_L_B, taken_L_, followed_L_);
    followed_s_ += ctx.period_s();
  }
  if (!apply) return;
  const Eigen::Vector3d d_R = followed_R_ - taken_R_, d_L = followed_L_ - taken_L_;
  if (d_R.squaredNorm() > 0.0) port.tareForce(Arm::kRight, d_R);
  if (d_L.squaredNorm() > 0.0) port.tareForce(Arm::kLeft, d_L);
  taken_R_ = followed_R_;
  taken_L_ = followed_L_;
  applied_ = true;
}

}  // namespace capstan::engine
