#include "engine/hardware/hardware_backend.h"

#include <cmath>
#include <cstdio>

namespace capstan::hardware {
namespace {

std::string ms(double s) {
  char b[32];
  std::snprintf(b, sizeof(b), "%.1f ms", s * 1e3);
  return b;
}

}  // namespace

HardwareBackend::HardwareBackend(HardwareConfig config, const engine::RobotModel& robot)
    : config_(std::move(config)), robot_(robot) {
  right_.cfg = &config_.right;
  left_.cfg = &config_.left;
  right_.kin = &robot_.arm(engine::Arm::kRight);
  left_.kin = &robot_.arm(engine::Arm::kLeft);
}

HardwareBackend::~HardwareBackend() { stop(); }

bool HardwareBackend::connect(std::string& error) {
  if (connected_) return true;
  for (Arm* a : {&right_, &left_}) {
    a->egm = std::make_unique<EgmClient>(a->cfg->egm);
    a->ft = std::make_unique<NetFtClient>(a->cfg->ft);
    if (!a->egm->start(error) || !a->ft->start(error)) {
      right_.egm.reset();
      right_.ft.reset();
      left_.egm.reset();
      left_.ft.reset();
      return false;
    }
  }
  if (config_.bias_on_start) biasSensors();
  connected_ = true;
  stopped_ = false;
  t0_ = SteadyClock::now();
  return true;
}

bool HardwareBackend::biasSensors() {
  bool ok = true;
  for (Arm* a : {&right_, &left_}) ok = a->ft && a->ft->bias() && ok;
  return ok;
}

void HardwareBackend::clearFault() {
  fault_ = false;
  fault_text_.clear();
  for (Arm* a : {&right_, &left_}) {
    a->seeded = false;  // the reference restarts from the measured joints
    a->hold.resize(0);
  }
}

engine::BackendCapabilities HardwareBackend::capabilities() const {
  engine::BackendCapabilities c;
  c.name = "hardware";
  c.control_rate_hz = config_.control_rate_hz;
  c.ground_truth = false;
  c.joint_velocity = true;
  c.cartesian_twist = false;
  c.realtime = true;
  return c;
}

void HardwareBackend::latchFault(const std::string& why) {
  if (fault_) return;
  fault_ = true;
  fault_text_ = why;
}

bool HardwareBackend::fillArm(Arm& a, engine::ArmMeasurement& out, double dt, std::string& why) {
  const auto now = SteadyClock::now();
  const double period = 1.0 / config_.control_rate_hz;
  const EgmState st = a.egm->latest();
  a.ft_last = a.ft->take();
  const FtSample& ft = a.ft_last;
  bool ready = true;
  if (!st.valid) {
    why += (why.empty() ? "waiting for " : ", ") + a.cfg->egm.name;
    ready = false;
  }
  if (!ft.valid) {
    why += (why.empty() ? "waiting for " : ", ") + a.cfg->ft.name;
    ready = false;
  }
  if (st.valid) {
    const double age = std::chrono::duration<double>(now - st.received).count();
    const double limit = config_.egm_missed_cycles * period;
    if (streaming_ && age > limit) {
      latchFault(a.cfg->egm.name + ": no EgmRobot for " + ms(age) + " (watchdog " +
                 std::to_string(config_.egm_missed_cycles) + " cycles = " + ms(limit) + ")");
    }
    if (streaming_ && st.motor == EgmMotorState::kOff) latchFault(a.cfg->egm.name + ": motors off");
    if (streaming_ && (st.mci == EgmMciState::kStopped || st.mci == EgmMciState::kError)) {
      latchFault(a.cfg->egm.name + ": EGM " + (st.mci == EgmMciState::kError ? "error" : "stopped") +
                 " on the controller");
    }
    a.q_prev = a.q.size() == st.q_rad.size() ? a.q : st.q_rad;
    a.q = st.q_rad;
    out.q_rad = a.q;
    out.qdot_rad_s = (a.q - a.q_prev) / dt;
    out.X_BT = a.kin->tcpPose(a.q);
    out.X_BS = out.X_BT * a.cfg->calibration.X_TS;
    out.V_BT = a.kin->jacobian(a.q) * out.qdot_rad_s;
  }
  if (ft.valid) {
    const double age = std::chrono::duration<double>(now - ft.received).count();
    if (streaming_ && ft.records == 0 && age > config_.ft_timeout_s) {
      latchFault(a.cfg->ft.name + ": no RDT record for " + ms(age) + " (watchdog " + ms(config_.ft_timeout_s) + ")");
    }
    if (ft.status != 0) {
      char b[64];
      std::snprintf(b, sizeof(b), ": status word 0x%08X", ft.status);
      latchFault(a.cfg->ft.name + b);
    }
    const double f = ft.wrench.force_N.norm(), t = ft.wrench.torque_Nm.norm();
    if (!(f <= a.cfg->force_limit_N)) {
      latchFault(a.cfg->ft.name + ": force " + std::to_string(f) + " N above its limit " +
                 std::to_string(a.cfg->force_limit_N) + " N");
    }
    if (!(t <= a.cfg->torque_limit_Nm)) {
      latchFault(a.cfg->ft.name + ": torque " + std::to_string(t) + " N m above its limit " +
                 std::to_string(a.cfg->torque_limit_Nm) + " N m");
    }
    out.wrench_S = ft.wrench;
    out.wrench_time_s = std::chrono::duration<double>(ft.received - t0_).count();
    out.wrench_sequence = static_cast<long>(ft.rdt_sequence);
  }
  return ready;
}

engine::Measurement HardwareBackend::read() {
  engine::Measurement m;
  if (stopped_ || !connected_) {
    m.status = stopped_ ? engine::BackendStatus::kStopped : engine::BackendStatus::kFault;
    m.status_text = stopped_ ? "stopped" : "not connected";
    return m;
  }
  // EGM is the clock: wait for this cycle's message of both arms, at most
  // until the watchdog's bound after each arm's last message (then the fault
  // is seen on time), and at least one period (a silent cell is polled at
  // the control rate, not spun on).
  const double period = 1.0 / config_.control_rate_hz;
  const auto span = [](double s) {
    return std::chrono::duration_cast<SteadyClock::duration>(std::chrono::duration<double>(s));
  };
  for (Arm* a : {&right_, &left_}) {
    const EgmState st = a->egm->latest();
    const auto now = SteadyClock::now();
    auto deadline = now + span(period);
    if (st.valid) deadline = std::max(deadline, st.received + span(config_.egm_missed_cycles * period + 5e-4));
    a->egm->waitNewer(a->last_count, deadline);
    a->last_count = a->egm->latest().count;
  }
  m.t_s = std::chrono::duration<double>(SteadyClock::now() - t0_).count();
  const double dt = m.t_s - last_t_ > 1e-4 ? m.t_s - last_t_ : period;
  last_t_ = m.t_s;
  std::string waiting;
  const bool r = fillArm(right_, m.right, dt, waiting);
  const bool l = fillArm(left_, m.left, dt, waiting);
  if (r && l) streaming_ = true;
  if (fault_) {
    m.status = engine::BackendStatus::kFault;
    m.status_text = fault_text_;
  } else if (!streaming_) {
    m.status = engine::BackendStatus::kStarting;
    m.status_text = waiting;
  } else {
    m.status = engine::BackendStatus::kOk;
  }
  return m;
}

void HardwareBackend::commandArm(Arm& a, const Eigen::VectorXd& qdot_in, bool hold) {
  if (!a.egm || a.q.size() == 0) return;  // no feedback yet: nothing to answer
  const int n = static_cast<int>(a.q.size());
  if (!a.seeded) {
    a.q_ref = a.q;
    a.seeded = true;
  }
  Eigen::VectorXd qd = Eigen::VectorXd::Zero(n);
  if (hold) {
    if (a.hold.size() != n) a.hold = a.q;  // the joints as they were when the hold began
    a.q_ref = a.hold;
  } else {
    a.hold.resize(0);
    if (qdot_in.size() == n && qdot_in.allFinite()) qd = qdot_in;
    if (qd.isZero(0.0)) {
      a.q_ref = a.q;  // a zero command stops where the arm is
    } else {
      const Eigen::VectorXd vmax = a.kin->velocityLimits() * config_.velocity_scale;
      double ratio = 0.0;
      for (int i = 0; i < n; ++i) ratio = std::max(ratio, std::abs(qd[i]) / vmax[i]);
      if (ratio > 1.0) {
        qd /= ratio;
        ++velocity_clamps_;
      }
      a.q_ref += qd / config_.control_rate_hz;
      const double e = config_.max_tracking_error_rad;
      a.q_ref = a.q_ref.array().max(a.q.array() - e).min(a.q.array() + e).matrix();
      a.q_ref = a.kin->clampToLimits(a.q_ref);
    }
  }
  a.egm->sendJoints(a.q_ref, qd);
}

void HardwareBackend::write(const engine::Command& command) {
  if (!connected_ || stopped_) return;
  const bool hold = fault_ || !streaming_ || command.mode != engine::Command::Mode::kJointVelocity;
  commandArm(right_, command.qdot_right_rad_s, hold);
  commandArm(left_, command.qdot_left_rad_s, hold);
}

void HardwareBackend::stop() {
  if (!connected_ || stopped_) return;
  commandArm(right_, Eigen::VectorXd(), true);
  commandArm(left_, Eigen::VectorXd(), true);
  for (Arm* a : {&right_, &left_}) {
    a->ft->stop();
    a->egm->stop();
  }
  stopped_ = true;
}

std::uint16_t HardwareBackend::egmPort(engine::Arm arm) const {
  const Arm& a = arm == engine::Arm::kLeft ? left_ : right_;
  return a.egm ? a.egm->localPort() : 0;
}

std::uint16_t HardwareBackend::ftPort(engine::Arm arm) const {
  const Arm& a = arm == engine::Arm::kLeft ? left_ : right_;
  return a.ft ? a.ft->localPort() : 0;
}

std::vector<StreamStats> HardwareBackend::streamStats() const {
  std::vector<StreamStats> s;
  for (const Arm* a : {&right_, &left_}) {
    if (a->egm) s.push_back(a->egm->stats());
  }
  for (const Arm* a : {&right_, &left_}) {
    if (a->ft) s.push_back(a->ft->stats());
  }
  return s;
}

}  // namespace capstan::hardware
