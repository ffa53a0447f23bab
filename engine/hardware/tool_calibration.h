#pragma once

#include "engine/backend/backend.h"
#include "engine/model/tool_compensation.h"

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace capstan::hardware {

/// One static pose of the calibration: the sensor's orientation in {B} and
/// its raw reading with nothing but the tool hanging below it.
struct StaticPose {
  Eigen::Matrix3d R_BS = Eigen::Matrix3d::Identity();
  engine::Wrench wrench_S;
};

struct ToolCalibrationResult {
  bool ok = false;
  std::string error;                 ///< why not ok.
  engine::ToolParams tool;           ///< mass, centre of mass in {S}, biases.
  double force_rms_N = 0.0;          ///< residual of the force fit.
  double torque_rms_Nm = 0.0;        ///< residual of the torque fit.
};

/// Estimates the tool's mass, centre of mass and the sensor's biases from
/// static poses, by linear least squares on the model compensateTool()
/// inverts (no load but the tool; g = (0, 0, -gravity) in {B}):
///   f_S   = b_f   + m R_SB g                   (unknowns b_f, m)
///   tau_S = b_tau - [m R_SB g]x c              (unknowns b_tau, c)
/// It needs at least three poses whose gravity directions in {S} span more
/// than a plane: otherwise the centre of mass is not observable and the
/// result says so.
ToolCalibrationResult estimateToolCalibration(const std::vector<StaticPose>& poses, double gravity_m_per_s2 = 9.81);

}  // namespace capstan::hardware
