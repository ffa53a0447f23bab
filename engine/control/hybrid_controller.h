#pragma once

#include "engine/core/types.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>

namespace capstan::engine {

using Vector12d = Eigen::Matrix<double, 12, 1>;

/// What one controlled space j in {R, L, abs, rel} must do this tick, in its
/// constraint frame {C} (paper Section V, eq. 8-11).
///
/// {C} is given by R_BC (its orientation in {B}) and p_BC (its origin in
/// {B}); eq. (9)'s translation is t_CB = -R_CB p_BC. The selection matrix of
/// the space is Sigma = diag(force_linear, 0 0 0): a 1 makes that linear
/// direction of {C} force-controlled; angular directions are always motion
/// controlled (hold_orientation) or free, never force controlled: the paper
/// sets w_F = 0 so as not to twist the cable.
struct TaskSpaceCommand {
  Eigen::Matrix3d R_BC = Eigen::Matrix3d::Identity();      ///< orientation of {C} in {B}.
  Eigen::Vector3d p_BC = Eigen::Vector3d::Zero();          ///< origin of {C} in {B} [m].
  std::array<bool, 3> force_linear = {false, false, false};///< Sigma_3's diagonal: force-controlled axes of {C}.
  bool hold_orientation = true;                            ///< orientation rows motion-controlled (else left free).
  Eigen::Vector3d x_d_C = Eigen::Vector3d::Zero();         ///< desired position in {C} (motion rows) [m].
  Eigen::Vector3d v_ff_C = Eigen::Vector3d::Zero();        ///< desired velocity in {C} (motion rows) [m/s].
  Eigen::Quaterniond Q_d_C = Eigen::Quaterniond::Identity();  ///< desired orientation in {C}.
  Eigen::Vector3d f_d_C = Eigen::Vector3d::Zero();         ///< desired applied force in {C} (force rows) [N].
};

/// Gains of the hybrid controller (params `controller:`).
struct HybridGains {
  double k_p_per_s = 4.0;          ///< position gain k_p [1/s].
  double k_o_per_s = 4.0;          ///< orientation gain k_o [1/s].
  double k_f_m_per_Ns = 0.0;       ///< force gain k_f [m/(N s)]; 0: the inverse of the estimated elasticity (eq. 10).
  double k_f_default_m_per_Ns = 0.01;  ///< k_f when 0 above: the default, and the most an elasticity estimate may give.
  double k_f_bandwidth_per_s = 20.0;   ///< k_f = bandwidth / k_elastic when derived from the elasticity.
};

/// k_f from the gains and an elasticity estimate [N/m] (<= 0: unknown).
double forceGain(const HybridGains& gains, double elasticity_N_per_m);

/// The selection matrix Sigma of one space (6x6): 1 on the force-controlled
/// linear rows, 0 elsewhere.
Eigen::Matrix<double, 6, 6> selectionMatrix(const std::array<bool, 3>& force_linear);
/// Sigma for both arms (12x12) from the two spaces' force axes.
Eigen::Matrix<double, 12, 12> selectionMatrix(const std::array<bool, 3>& first, const std::array<bool, 3>& second);

/// Hybrid force-position law for one space: zeta = zeta_M + zeta_F with
///   eq. (9)  C x_c = (I - Sigma_3) [R_CB x_c + t_CB],
///   eq. (8)  xdot_M = R_BC ((I - Sigma_3) v_ff + k_p (C x_d - C x_c)),  w_M = k_o R_BC C e_o,
///   eq. (11) C f_c = Sigma_3 R_CB f_c,
///   eq. (10) xdot_F = k_f R_BC (Sigma_3 C f_d - C f_c),  w_F = 0.
/// X_c: the space's current pose in {B}; f_c_B: the force the robot applies
/// in that space, in {B} [N]. Returns [xdot; w] in {B}.
Vector6d hybridTwist(const TaskSpaceCommand& cmd, const Eigen::Isometry3d& X_c, const Eigen::Vector3d& f_c_B,
                     double k_p, double k_o, double k_f);

/// Orientation error C e_o that turns Q_c into Q_d, both in {C}: the vector
/// part of Q_d Q_c^-1 times 2, on the short way round (a rotation vector for
/// small errors) [rad].
Eigen::Vector3d orientationError(const Eigen::Quaterniond& Q_d, const Eigen::Quaterniond& Q_c);

/// Coordinated (absolute / relative) description of the two grippers (paper
/// eq. 7, after its reference [28]):
///   absolute frame: p_abs = (p_R + p_L)/2, R_abs = R_R (R_R^T R_L)^(1/2);
///   relative: p_rel = p_L - p_R, R_rel = R_R^T R_L;
///   twists: v_abs = (v_R + v_L)/2, w_abs = (w_R + w_L)/2, v_rel = v_L - v_R, w_rel = w_L - w_R;
///   applied forces: f_abs = f_R + f_L, f_rel = (f_L - f_R)/2 (a pull between the grippers along p_rel is positive).
struct DualArm {
  static Eigen::Isometry3d absolutePose(const Eigen::Isometry3d& X_R, const Eigen::Isometry3d& X_L);
  static Eigen::Isometry3d relativePose(const Eigen::Isometry3d& X_R, const Eigen::Isometry3d& X_L);
  static Eigen::Vector3d absoluteForce(const Eigen::Vector3d& f_R, const Eigen::Vector3d& f_L) { return f_R + f_L; }
  static Eigen::Vector3d relativeForce(const Eigen::Vector3d& f_R, const Eigen::Vector3d& f_L) { return 0.5 * (f_L - f_R); }
  /// zeta_individual = [v_R w_R v_L w_L] from zeta_coordinated = [v_abs w_abs v_rel w_rel].
  static Vector12d individualFromCoordinated(const Vector12d& zeta);
  /// The inverse map.
  static Vector12d coordinatedFromIndividual(const Vector12d& zeta);
};

}  // namespace capstan::engine
