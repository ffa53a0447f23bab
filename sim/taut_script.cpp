#include "sim/taut_script.h"

#include "sim/sim_backend.h"

#include <algorithm>
#include <cmath>

namespace capstan::sim {

TautScript::TautScript(const SimBackend& backend) : backend_(backend) {
  const Scenario& sc = backend.scenario();
  const double l = sc.cable.length_m / backend.cellConst().segments();
  const ObstacleSpec* fixture = nullptr;
  for (const auto& o : sc.obstacles) {
    if (o.type == ObstacleSpec::Type::kFixture) fixture = &o;
  }
  // The first link of each gripper's span, and a point 6 cm along it that
  // gives the direction to move in.
  span_s_[0] = sc.grasp_right_s_m + l;
  span_s_[1] = sc.grasp_left_s_m - l;
  if (fixture && fixture->clamps_start) span_s_[0] = sc.grasp_right_s_m - l;
  if (fixture && !fixture->clamps_start) span_s_[1] = sc.grasp_left_s_m + l;
  aim_s_[0] = span_s_[0] + (span_s_[0] > sc.grasp_right_s_m ? 0.06 : -0.06);
  aim_s_[1] = span_s_[1] + (span_s_[1] > sc.grasp_left_s_m ? 0.06 : -0.06);
  // A quarter of the deadbeat gain of a 25 cm span.
  k_f_ = 0.25 / ((1.0 / sc.sim.control_hz) * sc.cable.axial_stiffness_N / 0.25);
}

engine::Command TautScript::command(const engine::Measurement& m) const {
  const Scenario& sc = backend_.scenario();
  const double t = m.t_s;
  const double l = sc.cable.length_m / backend_.cellConst().segments();
  engine::Command cmd;
  cmd.mode = engine::Command::Mode::kCartesianTwist;
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  if (t < 2.0) v.z() = -sc.pull_drop_m / 2.0;
  else if (t < 4.0) v.x() = sc.pull_push_m / 2.0;
  cmd.V_right.head<3>() = v;
  cmd.V_left.head<3>() = v;
  if (t < 2.0 || m.truth.cable_B.empty()) return cmd;
  const engine::ArmMeasurement* arm[2] = {&m.right, &m.left};
  const double f_d = sc.desired_tension_N;
  for (int a = 0; a < 2; ++a) {
    const double f = backend_.cellConst().linkTension_N(span_s_[a]);
    const int node = std::clamp<int>(static_cast<int>(std::lround(aim_s_[a] / l)), 0,
                                     static_cast<int>(m.truth.cable_B.size()) - 1);
    const Eigen::Vector3d d = m.truth.cable_B[node] - arm[a]->X_BT.translation();
    if (d.norm() < 1e-6) continue;
    const double speed = f < 0.5 * f_d ? -0.03 : std::clamp(-k_f_ * (f_d - f), -0.03, 0.03);
    (a == 0 ? cmd.V_right : cmd.V_left).head<3>() += speed * d.normalized();
  }
  return cmd;
}

ScriptedArms::ScriptedArms(SimBackend& backend) : backend_(backend), script_(backend) {}

engine::BackendCapabilities ScriptedArms::capabilities() const { return backend_.capabilities(); }

engine::Measurement ScriptedArms::read() {
  last_ = backend_.read();
  return last_;
}

void ScriptedArms::write(const engine::Command&) { backend_.write(script_.command(last_)); }

void ScriptedArms::stop() { backend_.stop(); }

}  // namespace capstan::sim
