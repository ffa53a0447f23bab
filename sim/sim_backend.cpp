#include "sim/sim_backend.h"

#include "engine/control/pose_ik.h"
#include "engine/io/config_error.h"

#include <cmath>

namespace capstan::sim {

using engine::Arm;

namespace {
const engine::ArmKinematics& kin(const engine::RobotModel& r, int a) { return r.arm(a == 0 ? Arm::kRight : Arm::kLeft); }
}  // namespace

SimBackend::SimBackend(const Scenario& scenario, const engine::RobotModel& robot)
    : scenario_(scenario), robot_(robot) {
  const Eigen::Vector3d u = (scenario_.start_left_tcp_B_m - scenario_.start_right_tcp_B_m).normalized();
  const Eigen::Quaterniond Q = graspOrientation(u);
  Eigen::Isometry3d X0[2];
  const Eigen::Vector3d* start[2] = {&scenario_.start_right_tcp_B_m, &scenario_.start_left_tcp_B_m};
  for (int a = 0; a < 2; ++a) {
    const Arm arm = a == 0 ? Arm::kRight : Arm::kLeft;
    Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
    X.linear() = Q.toRotationMatrix();
    X.translation() = *start[a];
    arm_[a].q = robot_.home(arm);
    if (!engine::solveTcpPose(kin(robot_, a), X, &arm_[a].q)) {
      char buf[128];
      std::snprintf(buf, sizeof buf, "value [%g, %g, %g] is out of the %s arm's reach", start[a]->x(), start[a]->y(),
                    start[a]->z(), a == 0 ? "right" : "left");
      throw engine::ConfigError(scenario_.file, a == 0 ? "start.right_tcp_m" : "start.left_tcp_m", buf);
    }
    arm_[a].qdot = Eigen::VectorXd::Zero(arm_[a].q.size());
    acting_[a] = arm_[a].qdot;
    X0[a] = kin(robot_, a).tcpPose(arm_[a].q);
  }
  feedback_.push_back({arm_[0], arm_[1]});
  cell_ = std::make_unique<SimCell>(scenario_, X0[0], X0[1]);
  for (int a = 0; a < 2; ++a) {
    const auto& k = kin(robot_, a);
    cell_->setSensorOffset(a == 0 ? Arm::kRight : Arm::kLeft,
                           k.tcpPose(arm_[a].q).inverse() * k.sensorPose(arm_[a].q));
  }
  substeps_ = static_cast<int>(std::lround(scenario_.sim.physics_hz / scenario_.sim.control_hz));
}

engine::BackendCapabilities SimBackend::capabilities() const {
  engine::BackendCapabilities c;
  c.name = "sim";
  c.control_rate_hz = scenario_.sim.control_hz;
  c.ground_truth = true;
  c.joint_velocity = true;
  c.cartesian_twist = true;
  c.realtime = false;
  return c;
}

const SimBackend::ArmState& SimBackend::reported(int a) const {
  // feedback_ holds at most feedback_delay + 1 states; its front is the one
  // that many cycles old (or the oldest there is, in the first cycles).
  return feedback_.front()[a];
}

void SimBackend::fillArm(Arm arm, engine::ArmMeasurement* out) {
  const int a = arm == Arm::kLeft ? 1 : 0;
  const auto& k = kin(robot_, a);
  const ArmState& st = reported(a);
  out->q_rad = st.q;
  out->qdot_rad_s = st.qdot;
  out->X_BT = k.tcpPose(st.q);
  out->X_BS = k.sensorPose(st.q);
  out->V_BT = k.jacobian(st.q) * st.qdot;
  // The mean of the samples since the previous read that had new ones, as
  // the Net F/T client gives a tick; reading again without a physics step
  // (for the time, say) gives the same.
  if (cell_->sensorSequence(arm) != wrench_seq_[a]) {
    wrench_[a] = cell_->takeSensorMean(arm);
    wrench_seq_[a] = cell_->sensorSequence(arm);
  }
  out->wrench_S = wrench_[a];
  out->wrench_time_s = cell_->sensorTime_s(arm);
  out->wrench_sequence = cell_->sensorSequence(arm);
}

engine::Measurement SimBackend::read() {
  engine::Measurement m;
  m.t_s = cell_->time_s();
  fillArm(Arm::kRight, &m.right);
  fillArm(Arm::kLeft, &m.left);
  m.truth = cell_->truth();
  if (stopped_) {
    m.status = engine::BackendStatus::kStopped;
    m.status_text = "stopped";
  } else if (fault_) {
    m.status = engine::BackendStatus::kFault;
    m.status_text = fault_text_;
  } else {
    m.status = engine::BackendStatus::kOk;
  }
  return m;
}

void SimBackend::write(const engine::Command& command) {
  if (stopped_ || fault_) return;
  Eigen::VectorXd qdot_cmd[2];
  bool saturated = false;
  for (int a = 0; a < 2; ++a) {
    const auto& k = kin(robot_, a);
    const auto n = arm_[a].q.size();
    if (command.mode == engine::Command::Mode::kCartesianTwist) {
      const engine::Vector6d& V = a == 0 ? command.V_right : command.V_left;
      qdot_cmd[a] = engine::dampedLeastSquares(k.jacobian(arm_[a].q), V, 1e-3);
    } else {
      const Eigen::VectorXd& v = a == 0 ? command.qdot_right_rad_s : command.qdot_left_rad_s;
      qdot_cmd[a] = v.size() == n ? v : Eigen::VectorXd::Zero(n);
    }
    if (!qdot_cmd[a].allFinite()) qdot_cmd[a].setZero();  // a bad command becomes a stop
    const Eigen::VectorXd vmax = k.velocityLimits();
    saturated = saturated || (qdot_cmd[a].cwiseAbs().array() > vmax.array()).any();
    qdot_cmd[a] = qdot_cmd[a].cwiseMax(-vmax).cwiseMin(vmax);
  }
  if (saturated) ++saturated_ticks_;
  // The command acts command_delay_cycles later.
  pending_.push_back({qdot_cmd[0], qdot_cmd[1]});
  if (static_cast<int>(pending_.size()) > scenario_.arms.command_delay_cycles) {
    acting_[0] = pending_.front()[0];
    acting_[1] = pending_.front()[1];
    pending_.pop_front();
  }
  const double h = cell_->dt_s();
  // The joints' first-order lag, exact for a command held over the step.
  const double follow = scenario_.arms.joint_lag_s > 0.0 ? 1.0 - std::exp(-h / scenario_.arms.joint_lag_s) : 1.0;
  for (int s = 0; s < substeps_; ++s) {
    Eigen::Isometry3d X[2];
    engine::Vector6d V[2];
    for (int a = 0; a < 2; ++a) {
      const auto& k = kin(robot_, a);
      Eigen::VectorXd qdot = arm_[a].qdot + follow * (acting_[a] - arm_[a].qdot);
      const Eigen::VectorXd lo = k.lowerLimits(), hi = k.upperLimits();
      for (int j = 0; j < qdot.size(); ++j) {  // a joint at its limit does not push beyond it
        if ((arm_[a].q[j] <= lo[j] && qdot[j] < 0) || (arm_[a].q[j] >= hi[j] && qdot[j] > 0)) qdot[j] = 0;
      }
      arm_[a].q = k.clampToLimits(arm_[a].q + qdot * h);
      arm_[a].qdot = qdot;
      X[a] = k.tcpPose(arm_[a].q);
      V[a] = k.jacobian(arm_[a].q) * qdot;
    }
    cell_->step(X[0], V[0], X[1], V[1]);
  }
  feedback_.push_back({arm_[0], arm_[1]});
  while (static_cast<int>(feedback_.size()) > scenario_.arms.feedback_delay_cycles + 1) feedback_.pop_front();
  if (cell_->diverged()) {
    fault_ = true;
    fault_text_ = "simulation diverged (non-finite cable state); arms held";
  }
}

void SimBackend::stop() {
  stopped_ = true;
  for (auto& a : arm_) a.qdot.setZero();
  for (auto& v : acting_) v.setZero();
  pending_.clear();
  feedback_.clear();
  feedback_.push_back({arm_[0], arm_[1]});  // stopped: the joints read as they stand
}

}  // namespace capstan::sim
