#include "engine/engine.h"

#include <cmath>
#include <exception>

namespace capstan::engine {

Engine::Engine(const RobotModel& robot, EngineConfig config)
    : robot_(robot),
      config_(std::move(config)),
      graph_(DloGraph::betweenGrippers(config_.params.model, Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity(),
                                       Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity())),
      ik_(config_.params.ik),
      calibrated_right_(config_.tool_right),
      calibrated_left_(config_.tool_left) {
  setHangingMasses();
  config_.safety.max_tcp_speed_m_s = config_.params.max_tcp_speed_m_s;
  config_.safety.max_tcp_rate_rad_s = config_.params.max_tcp_rate_rad_s;
}

void Engine::setHangingMasses() {
  // The untensioned DLO hanging beyond each gripper (eq. 1's weight term).
  for (const auto& p : graph_.points()) {
    if (FeaturePoint* g = graph_.find(p.id); g && g->cls == FeatureClass::kGripper) {
      g->hanging_mass_kg = config_.params.model.mass_per_length_kg_per_m *
                           (g->arm == Arm::kRight ? config_.hanging_right_m : config_.hanging_left_m);
    }
  }
}

void Engine::reset() {
  graph_ = DloGraph::betweenGrippers(config_.params.model, Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity(),
                                     Eigen::Vector3d::Zero(), Eigen::Quaterniond::Identity());
  setHangingMasses();
  ik_ = DifferentialIk(config_.params.ik);
  config_.tool_right = calibrated_right_;  // a tare lasts until the engine is reset
  config_.tool_left = calibrated_left_;
  primitive_.reset();
  pipeline_.reset();
  primitive_pending_ = false;
  ctx_ = TickContext{};
  snapshot_ = Snapshot{};
  dt_s_ = 0.004;
}

void Engine::run(std::unique_ptr<Primitive> primitive) {
  primitive_ = std::move(primitive);
  primitive_pending_ = primitive_ != nullptr;
}

void Engine::startPipeline(EstimatorKind estimator) {
  const Params& p = config_.params;
  pipeline_ = std::make_unique<Pipeline>(p.model, p.estimator, p.pipeline, estimator);
  pipeline_->setDlo(config_.dlo_between_grippers_m, config_.dlo_axial_stiffness_N, config_.hanging_right_m,
                    config_.hanging_left_m);
  pipeline_->setDloDiameter(config_.dlo_diameter_m);
}

void Engine::tare(Arm arm, const Eigen::Vector3d& force_B, const Eigen::Vector3d& torque_B) {
  const ArmMeasurement& m = arm == Arm::kRight ? snapshot_.measurement.right : snapshot_.measurement.left;
  tareTool(arm == Arm::kRight ? config_.tool_right : config_.tool_left, m.X_BS, m.X_BT.translation(), force_B, torque_B);
}

void Engine::tareForce(Arm arm, const Eigen::Vector3d& force_B) {
  const ArmMeasurement& m = arm == Arm::kRight ? snapshot_.measurement.right : snapshot_.measurement.left;
  tareToolForce(arm == Arm::kRight ? config_.tool_right : config_.tool_left, m.X_BS, force_B);
}

void Engine::stopPipeline(const std::string& reason) {
  abortPrimitive(reason);
  pipeline_.reset();
}

void Engine::abortPrimitive(const std::string& reason) {
  if (primitive_) primitive_->abort(reason);
}

const Snapshot& Engine::tick(Backend& backend) {
  try {
    tickUnsafe(backend);
  } catch (const std::exception& e) {
    writeZero(backend, EngineStatus::kFault, std::string("internal error: ") + e.what());
  } catch (...) {
    writeZero(backend, EngineStatus::kFault, "internal error");
  }
  try {
    publish();
  } catch (...) {
    snapshot_.status = EngineStatus::kFault;
    snapshot_.status_text = "internal error publishing the snapshot";
  }
  return snapshot_;
}

void Engine::publish() {
  Snapshot& s = snapshot_;
  s.graph = graph_;
  s.estimate = ActiveEstimate{};
  s.converged_estimate.reset();
  s.events.clear();
  s.pipeline_running = pipeline_ != nullptr;
  s.pipeline_done = pipeline_ && pipeline_->done();
  s.pipeline_failed = pipeline_ && pipeline_->failed();
  if (!pipeline_) {
    s.contacts.clear();
    return;
  }
  s.contacts = pipeline_->contacts();
  s.events = pipeline_->takeNewEvents();
  s.converged_estimate = pipeline_->convergedEstimate();
  if (const ContactRecord* a = pipeline_->active()) {
    ActiveEstimate& e = s.estimate;
    e.valid = true;
    e.key = a->key;
    e.point_id = a->point_id;
    e.cls = a->cls;
    e.p_B = a->estimate_B;
    e.P_m2 = a->covariance_m2;
    e.eigenvalues_m2 = pipeline_->estimator().eigenvalues();
    e.converged = a->converged;
    e.held = a->held;
    e.monitor_converged = pipeline_->monitor().converged();
    e.accepted_B = pipeline_->monitor().accepted();
    e.bound_m2 = config_.params.estimator.T_v_m2;
  }
}

void Engine::writeZero(Backend& backend, EngineStatus status, const std::string& why) {
  if (primitive_ && primitive_->running()) primitive_->abort(why);
  snapshot_.status = status;
  snapshot_.status_text = why;
  snapshot_.twists = {};
  snapshot_.command = Command::zero();
  snapshot_.command.qdot_right_rad_s = Eigen::VectorXd::Zero(robot_.arm(Arm::kRight).dof());
  snapshot_.command.qdot_left_rad_s = Eigen::VectorXd::Zero(robot_.arm(Arm::kLeft).dof());
  backend.write(snapshot_.command);
}

void Engine::tickUnsafe(Backend& backend) {
  Snapshot& s = snapshot_;
  ++s.tick;
  const Measurement m = backend.read();
  const double dt = s.tick > 1 ? m.t_s - s.t_s : 1.0 / backend.capabilities().control_rate_hz;
  dt_s_ = dt > 1e-6 ? dt : 1.0 / backend.capabilities().control_rate_hz;
  s.t_s = m.t_s;
  s.measurement = m;
  s.status = EngineStatus::kOk;
  s.status_text.clear();
  if (m.status != BackendStatus::kOk) {
    const char* what = m.status == BackendStatus::kStopped    ? "stopped"
                       : m.status == BackendStatus::kStarting ? "starting"
                                                              : "fault";
    writeZero(backend, EngineStatus::kFault,
              "backend " + std::string(what) + (m.status_text.empty() ? "" : ": " + m.status_text));
    return;
  }
  // Wrenches -> the DLO's pull on each gripper, in {B}.
  const CableWrench wR = compensateTool(m.right.wrench_S, m.right.X_BS, m.right.X_BT.translation(),
                                        config_.tool_right, config_.params.model.gravity_m_per_s2);
  const CableWrench wL = compensateTool(m.left.wrench_S, m.left.X_BS, m.left.X_BT.translation(), config_.tool_left,
                                        config_.params.model.gravity_m_per_s2);
  if (!wR.force_B_N.allFinite() || !wL.force_B_N.allFinite() || !m.right.X_BT.matrix().allFinite() ||
      !m.left.X_BT.matrix().allFinite()) {
    writeZero(backend, EngineStatus::kFault, "non-finite measurement");
    return;
  }
  s.f_R_B = wR.force_B_N;
  s.f_L_B = wL.force_B_N;
  s.tau_R_B = wR.torque_T_B_Nm;
  s.tau_L_B = wL.torque_T_B_Nm;
  graph_.setGripperPose(Arm::kRight, m.right.X_BT.translation(), Eigen::Quaterniond(m.right.X_BT.rotation()));
  graph_.setGripperPose(Arm::kLeft, m.left.X_BT.translation(), Eigen::Quaterniond(m.left.X_BT.rotation()));
  graph_.update(s.f_R_B, s.f_L_B);

  // The primitives' view.
  ctx_.t_s = m.t_s;
  ctx_.dt_s = dt_s_;
  ctx_.X_R = m.right.X_BT;
  ctx_.X_L = m.left.X_BT;
  ctx_.V_R = m.right.V_BT;
  ctx_.V_L = m.left.V_BT;
  ctx_.f_R_B = s.f_R_B;
  ctx_.f_L_B = s.f_L_B;
  ctx_.tau_R_B = wR.torque_T_B_Nm;
  ctx_.tau_L_B = wL.torque_T_B_Nm;
  ctx_.graph = &graph_;
  ctx_.safety = &config_.safety;
  ctx_.gains = &config_.params.controller;
  ctx_.elasticity_N_per_m = 0.0;
  for (const auto& e : graph_.edges()) ctx_.elasticity_N_per_m = std::max(ctx_.elasticity_N_per_m, e.elasticity_N_per_m);

  if (estop_.load()) {
    writeZero(backend, EngineStatus::kEstop, "e-stop");
    return;
  }
  if (pipeline_) {
    pipeline_->step(ctx_, port_);
    s.pipeline_state = pipeline_->stateName();
    s.pipeline_progress = pipeline_->progress();
  }
  ArmTwists twists;
  if (primitive_) {
    if (primitive_pending_) {
      primitive_->start(ctx_);
      primitive_pending_ = false;
    }
    twists = primitive_->step(ctx_);
    s.primitive = primitive_->name();
    s.primitive_status = primitive_->status();
    if (!primitive_->running()) s.primitive = "";
  }
  s.twists = twists;
  // Differential IK per arm.
  Command cmd;
  cmd.mode = Command::Mode::kJointVelocity;
  const IkResult ikR = ik_.solve(robot_.arm(Arm::kRight), m.right.q_rad, twists.V_R, dt_s_);
  const IkResult ikL = ik_.solve(robot_.arm(Arm::kLeft), m.left.q_rad, twists.V_L, dt_s_);
  cmd.qdot_right_rad_s = ikR.qdot_rad_s;
  cmd.qdot_left_rad_s = ikL.qdot_rad_s;
  s.ik_scale_R = ikR.scale;
  s.ik_scale_L = ikL.scale;
  s.ik_residual_R = ikR.residual;
  s.ik_residual_L = ikL.residual;
  if (ikR.scale < 0.999 || ikL.scale < 0.999) {
    s.status_text = "command scaled to the joint velocity limits";
  } else if (ikR.clamped_joints + ikL.clamped_joints > 0) {
    s.status_text = "joint held at its limit margin";
  }
  s.command = cmd;
  backend.write(cmd);
}

}  // namespace capstan::engine
