#include "engine/model/tool_compensation.h"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace capstan::engine {

CableWrench compensateTool(const Wrench& w_S, const Eigen::Isometry3d& X_BS, const Eigen::Vector3d& p_BT,
                           const ToolParams& tool, double gravity_m_per_s2) {
  const Eigen::Matrix3d R_BS = X_BS.rotation();
  const Eigen::Vector3d weight_B(0.0, 0.0, -gravity_m_per_s2 * tool.mass_kg);
  CableWrench out;
  out.force_B_N = R_BS * (w_S.force_N - tool.force_bias_N) - weight_B;
  const Eigen::Vector3d tau_S_B = R_BS * (w_S.torque_Nm - tool.torque_bias_Nm) - (R_BS * tool.com_S_m).cross(weight_B);
  out.torque_T_B_Nm = tau_S_B - (p_BT - X_BS.translation()).cross(out.force_B_N);
  return out;
}

void tareTool(ToolParams& tool, const Eigen::Isometry3d& X_BS, const Eigen::Vector3d& p_BT,
              const Eigen::Vector3d& force_B, const Eigen::Vector3d& torque_B) {
  if (!force_B.allFinite() || !torque_B.allFinite()) return;
  const Eigen::Matrix3d R_SB = X_BS.rotation().transpose();
  tool.force_bias_N += R_SB * force_B;
  tool.torque_bias_Nm += R_SB * (torque_B + (p_BT - X_BS.translation()).cross(force_B));
}

void tareToolForce(ToolParams& tool, const Eigen::Isometry3d& X_BS, const Eigen::Vector3d& force_B) {
  if (!force_B.allFinite()) return;
  tool.force_bias_N += X_BS.rotation().transpose() * force_B;
}

namespace {
// A pull under this is a slack span: no bend to model [N].
constexpr double kMinPull_N = 0.1;
}  // namespace

Eigen::Vector3d elasticaLineShift(double EI_Nm2, const Eigen::Vector3d& f, const Eigen::Vector3d& f_other) {
  if (!(EI_Nm2 > 0.0) || f.norm() < kMinPull_N || f_other.norm() < kMinPull_N) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d u = f.normalized(), v = f_other.normalized();
  const double bend = std::numbers::pi - std::acos(std::clamp(u.dot(v), -1.0, 1.0));
  const Eigen::Vector3d push = u + v;  // the way the contact pushes the DLO (both pulls lean towards it)
  if (push.norm() < 1e-9) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d side = push - push.dot(u) * u;  // across this line, towards the push
  if (side.norm() < 1e-9) return Eigen::Vector3d::Zero();
  const double tension = 0.5 * (f.norm() + f_other.norm());
  const double moment = 2.0 * std::sqrt(EI_Nm2 * tension) * std::sin(0.25 * bend);
  return -(moment / f.norm()) * side.normalized();
}

Eigen::Vector3d fingerBendShift(double EI_Nm2, const Eigen::Vector3d& f, const Eigen::Vector3d& axis_out) {
  const double tension = f.norm();
  if (!(EI_Nm2 > 0.0) || tension < kMinPull_N || axis_out.norm() < 1e-9) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d u = f / tension, a = axis_out.normalized();
  const Eigen::Vector3d across = a - a.dot(u) * u;  // towards the fingers' axis, across the pull
  const double s = across.norm();
  if (s < 1e-9) return Eigen::Vector3d::Zero();
  const double psi = std::atan2(s, a.dot(u));
  return (2.0 * std::sqrt(EI_Nm2 / tension) * std::sin(0.5 * psi) / s) * across;
}

Eigen::Vector3d verticalFingerBendShift(double EI_Nm2, const Eigen::Vector3d& f, const Eigen::Vector3d& axis_out) {
  // Across the pull in its vertical plane: up, less its part along the pull.
  const double tension = f.norm();
  if (!(tension > 0.0)) return Eigen::Vector3d::Zero();
  const Eigen::Vector3d u = f / tension;
  const Eigen::Vector3d up_across = Eigen::Vector3d::UnitZ() - u.z() * u;
  if (up_across.norm() < 1e-3) return Eigen::Vector3d::Zero();  // a vertical pull: no vertical plane of its own
  const Eigen::Vector3d w = up_across.normalized();
  return fingerBendShift(EI_Nm2, f, axis_out).dot(w) * w;
}

}  // namespace capstan::engine
