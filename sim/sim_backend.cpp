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
    X0[a] = kin(robot_, a).tcpPose(arm_[a].q);
  }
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

void SimBackend::fillArm(Arm arm, engine::ArmMeasurement* out) {
  const int a = arm == Arm::kLeft ? 1 : 0;
  const auto& k = kin(robot_, a);
  out->q_rad = arm_[a].q;
  out->qdot_rad_s = arm_[a].qdot;
  out->X_BT = k.tcpPose(arm_[a].q);
  out->X_BS = k.sensorPose(arm_[a].q);
  out->V_BT = k.jacobian(arm_[a].q) * arm_[a].qdot;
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
  const double h = cell_->dt_s();
  for (int s = 0; s < substeps_; ++s) {
    Eigen::Isometry3d X[2];
    engine::Vector6d V[2];
    for (int a = 0; a < 2; ++a) {
      const auto& k = kin(robot_, a);
      Eigen::VectorXd qdot = qdot_cmd[a];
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
  if (cell_->diverged()) {
    fault_ = true;
    fault_text_ = "simulation diverged (non-finite cable state); arms held";
  }
}

void SimBackend::stop() {
  stopped_ = true;
  for (auto& a : arm_) a.qdot.setZero();
}

}  // namespace capstan::sim
