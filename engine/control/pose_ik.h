#pragma once

#include "engine/core/types.h"
#include "engine/control/robot_model.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace capstan::engine {

/// Pose error of X_c towards X_d in {B}: [p_d - p_c; theta], with theta the
/// rotation vector of R_d R_c^T (so that a twist k * error drives X_c to X_d).
Vector6d poseError(const Eigen::Isometry3d& X_c, const Eigen::Isometry3d& X_d);

/// Damped least squares: qdot = J^T (J J^T + lambda^2 I)^{-1} V.
Eigen::VectorXd dampedLeastSquares(const Eigen::Matrix<double, 6, Eigen::Dynamic>& J, const Vector6d& V,
                                   double lambda);

/// Iterative position IK from *q towards the TCP pose X_BT_d (damped least
/// squares, steps clamped into the joint limits). Returns true when the
/// position error is below tol_m and the rotation error below tol_rad;
/// *q holds the last iterate either way.
bool solveTcpPose(const ArmKinematics& arm, const Eigen::Isometry3d& X_BT_d, Eigen::VectorXd* q,
                  double tol_m = 1e-6, double tol_rad = 1e-5, int max_iterations = 500);

}  // namespace capstan::engine
