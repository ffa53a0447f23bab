#include "engine/hardware/tool_calibration.h"

#include <Eigen/Dense>

#include <cmath>

namespace capstan::hardware {
namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d s;
  s << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return s;
}

}  // namespace

ToolCalibrationResult estimateToolCalibration(const std::vector<StaticPose>& poses, const Eigen::Matrix3d& R_TS_initial,
                                              double gravity) {
  ToolCalibrationResult res;
  const int n = static_cast<int>(poses.size());
  if (n < 3) {
    res.error = "at least 3 static poses are needed, got " + std::to_string(n);
    return res;
  }
  const Eigen::Vector3d g_B(0, 0, -gravity);
  // Gravity directions in {T}: they must not all lie in one plane.
  Eigen::MatrixXd dirs(3, n);
  for (int k = 0; k < n; ++k) dirs.col(k) = poses[k].R_BT.transpose() * g_B.normalized();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd_dirs(dirs);
  const double smallest = svd_dirs.singularValues()(2) / std::sqrt(static_cast<double>(n));
  if (smallest < 0.05) {
    res.error = "the poses' gravity directions nearly lie in one plane (spread " + std::to_string(smallest) +
                " < 0.05): tilt the wrist about another axis";
    return res;
  }
  Eigen::Matrix3d R_TS = R_TS_initial;
  Eigen::MatrixXd A(3 * n, 4);
  Eigen::VectorXd b(3 * n);
  Eigen::VectorXd xf;
  for (res.iterations = 1; res.iterations <= 50; ++res.iterations) {
    // Forces for this R_TS: [I3, R_SB g] [b_f; m] = f_S.
    for (int k = 0; k < n; ++k) {
      const Eigen::Matrix3d R_BS = poses[k].R_BT * R_TS;
      A.block<3, 3>(3 * k, 0).setIdentity();
      A.block<3, 1>(3 * k, 3) = R_BS.transpose() * g_B;
      b.segment<3>(3 * k) = poses[k].wrench_S.force_N;
    }
    xf = A.colPivHouseholderQr().solve(b);
    // The rotation aligning the measured gravity load (in {S}) with the
    // predicted one (in {T}): R_TS v_k ~ u_k.
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector3d v = poses[k].wrench_S.force_N - xf.head<3>();
      const Eigen::Vector3d u = xf(3) * (poses[k].R_BT.transpose() * g_B);
      H += v * u.transpose();
    }
    const Eigen::JacobiSVD<Eigen::Matrix3d> svd(H, Eigen::ComputeFullU | Eigen::ComputeFullV);
    Eigen::Matrix3d D = Eigen::Matrix3d::Identity();
    D(2, 2) = (svd.matrixV() * svd.matrixU().transpose()).determinant() < 0 ? -1.0 : 1.0;
    const Eigen::Matrix3d R_new = svd.matrixV() * D * svd.matrixU().transpose();
    const double change = Eigen::AngleAxisd(R_new.transpose() * R_TS).angle();
    R_TS = R_new;
    if (change < 1e-9) break;
  }
  res.R_TS = R_TS;
  res.tool.force_bias_N = xf.head<3>();
  res.tool.mass_kg = xf(3);
  res.force_rms_N = std::sqrt((A * xf - b).squaredNorm() / (3.0 * n));
  if (!(res.tool.mass_kg > 0.0)) {
    res.error = "the fitted tool mass is not positive (" + std::to_string(res.tool.mass_kg) +
                " kg): check the sensor's axes against the URDF";
    return res;
  }
  // Torques: [I3, -[w_S]x] [b_tau; c] = tau_S with w_S = m R_SB g.
  Eigen::MatrixXd At(3 * n, 6);
  Eigen::VectorXd bt(3 * n);
  for (int k = 0; k < n; ++k) {
    const Eigen::Vector3d w_S = res.tool.mass_kg * ((poses[k].R_BT * R_TS).transpose() * g_B);
    At.block<3, 3>(3 * k, 0).setIdentity();
    At.block<3, 3>(3 * k, 3) = -skew(w_S);
    bt.segment<3>(3 * k) = poses[k].wrench_S.torque_Nm;
  }
  const Eigen::VectorXd xt = At.colPivHouseholderQr().solve(bt);
  res.tool.torque_bias_Nm = xt.head<3>();
  res.tool.com_S_m = xt.tail<3>();
  res.torque_rms_Nm = std::sqrt((At * xt - bt).squaredNorm() / (3.0 * n));
  res.ok = res.tool.com_S_m.allFinite() && res.tool.torque_bias_Nm.allFinite();
  if (!res.ok) res.error = "the torque fit is singular";
  return res;
}

}  // namespace capstan::hardware
