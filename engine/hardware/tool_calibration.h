#pragma once

#include "engine/backend/backend.h"
#include "engine/model/tool_compensation.h"

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace capstan::hardware {

/// One static pose of the calibration: the TCP's orientation in {B} (from
/// the joints' FK) and the sensor's raw reading with nothing but the tool
/// hanging below it.
struct StaticPose {
  Eigen::Matrix3d R_BT = Eigen::Matrix3d::Identity();
  engine::Wrench wrench_S;
};

struct ToolCalibrationResult {
  bool ok = false;
  std::string error;                 ///< why not ok.
  engine::ToolParams tool;           ///< mass, centre of mass in {S}, biases.
  Eigen::Matrix3d R_TS = Eigen::Matrix3d::Identity();  ///< the sensor's orientation on the TCP.
  int iterations = 0;
  double force_rms_N = 0.0;          ///< residual of the force fit.
  double torque_rms_Nm = 0.0;        ///< residual of the torque fit.
};

/// Estimates the tool's mass, centre of mass, the sensor's biases and the
/// sensor's orientation on the TCP from static poses, on the model
/// compensateTool() inverts (no load but the tool; g = (0, 0, -gravity) in
/// {B}; R_BS = R_BT R_TS):
///   f_S   = b_f   + m R_SB g                   (unknowns b_f, m, R_TS)
///   tau_S = b_tau - [m R_SB g]x c              (unknowns b_tau, c)
/// Alternates a linear least-squares fit of (b_f, m) for the current R_TS
/// with the rotation that best aligns the measured gravity (f_S - b_f) with
/// the predicted one (Kabsch, by SVD), from R_TS_initial (the URDF's or the
/// file's); then fits (b_tau, c) linearly. The translation of {S} on the TCP
/// is not observable from gravity and stays as measured. It needs at least
/// three poses whose gravity directions span more than a plane, else the
/// result says so.
ToolCalibrationResult estimateToolCalibration(const std::vector<StaticPose>& poses,
                                              const Eigen::Matrix3d& R_TS_initial = Eigen::Matrix3d::Identity(),
                                              double gravity_m_per_s2 = 9.81);

}  // namespace capstan::hardware
