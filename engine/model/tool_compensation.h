#pragma once

#include "engine/core/types.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace capstan::engine {

/// What hangs below a wrist FT sensor and how the sensor is offset: the
/// calibration that turns a raw reading into the cable's pull.
struct ToolParams {
  double mass_kg = 0.0;                                  ///< gripper mass below the sensor [kg].
  Eigen::Vector3d com_S_m = Eigen::Vector3d::Zero();     ///< its centre of mass in {S} [m].
  Eigen::Vector3d force_bias_N = Eigen::Vector3d::Zero();    ///< sensor offset in {S} [N].
  Eigen::Vector3d torque_bias_Nm = Eigen::Vector3d::Zero();  ///< sensor offset in {S} [N m].
};

/// The wrench the DLO exerts on a gripper, in {B}: the force [N] and the
/// torque about the TCP [N m].
struct CableWrench {
  Eigen::Vector3d force_B_N = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque_T_B_Nm = Eigen::Vector3d::Zero();
};

/// Removes bias and tool weight from a raw reading w_S (the external load on
/// the tool, in {S} about its origin) and expresses it in {B}:
///   f_B = R_BS (f_S - b_f) - m g,
///   tau_S = R_BS (tau_S - b_tau) - (R_BS c) x (m g),  then moved to the TCP:
///   tau_T = tau_S - (p_T - p_S) x f_B.
/// g = (0, 0, -gravity). Pure arithmetic: never throws.
CableWrench compensateTool(const Wrench& w_S, const Eigen::Isometry3d& X_BS, const Eigen::Vector3d& p_BT,
                           const ToolParams& tool, double gravity_m_per_s2 = 9.81);

/// Re-zeroes a wrist where it is (WristTare): from now on compensateTool at
/// this pose gives `force_B` [N] and `torque_B` [N m, about the TCP] less,
/// both in {B}. The residual goes into the sensor's biases in {S}: b_f takes
/// R_SB df and b_tau R_SB (dtau + (p_T - p_S) x df), since taking df off the
/// force moves the torque about the TCP by (p_T - p_S) x df. Non-finite
/// residuals leave the tool as it was.
void tareTool(ToolParams& tool, const Eigen::Isometry3d& X_BS, const Eigen::Vector3d& p_BT,
              const Eigen::Vector3d& force_B, const Eigen::Vector3d& torque_B);
/// A force bias alone: b_f takes R_SB df, b_tau stays (the sensor's own
/// force reading was off; WristDrift). Non-finite: the tool as it was.
void tareToolForce(ToolParams& tool, const Eigen::Isometry3d& X_BS, const Eigen::Vector3d& force_B);

/// The DLO's pull on a gripper turned along its span's chord (Algorithm 2,
/// line 3's weight compensation): the tension at the gripper tilts down from
/// the chord to the span's other end by half the span's weight, so that is
/// added back: f + (0, 0, rho g |p_gripper - p_end| / 2). rho_g: the DLO's
/// weight per length [N/m]. The frictionless ideal (README "The pipeline").
inline Eigen::Vector3d chordForce(const Eigen::Vector3d& f_B, const Eigen::Vector3d& p_gripper,
                                  const Eigen::Vector3d& p_end, double rho_g_N_per_m) {
  return f_B + Eigen::Vector3d(0.0, 0.0, 0.5 * rho_g_N_per_m * (p_gripper - p_end).norm());
}

/// Where the line along a span's chord passes the gripper: not through the
/// TCP when the gripper holds a bending moment (the DLO is clamped in the
/// fingers and bends as it leaves them). The DLO's pull on the gripper is a
/// force g along its line of action, and its torque tau about the TCP p is
/// that line's moment about p: the line passes through p + g x tau / |g|^2
/// (tau's twist about g drops out). The span's straight part lies on it
/// wherever the span carries no load between the fingers and its far end
/// C; at C the DLO's own moment M_C puts C off it by M_C / |g|, which
/// elasticaLineShift models.
/// - tau's component about the horizontal axis across the span (the
///   vertical plane's bending in the fingers) is always taken.
/// - `in_plane`: tau's vertical component too (the fingers' bending in the
///   board's plane: a DLO clamped along the gripper line whose span leaves
///   it turned by beta bends over sqrt(EI / T) and its straight part passes
///   the TCP by about beta sqrt(EI / T)). Ours, stop 47: left out, the two
///   lines' crossing at a contact slides along the DLO towards the nearer
///   gripper (estimator.torque_line_in_plane).
/// Returns the TCP when g has no horizontal part.
inline Eigen::Vector3d chordLineOrigin(const Eigen::Vector3d& p_gripper, const Eigen::Vector3d& g,
                                       const Eigen::Vector3d& tau_B, bool in_plane) {
  Eigen::Vector3d across(-g.y(), g.x(), 0.0);
  if (across.norm() < 1e-9 || g.squaredNorm() < 1e-12) return p_gripper;
  across.normalize();
  const Eigen::Vector3d tau_kept = in_plane ? tau_B : Eigen::Vector3d(tau_B.dot(across) * across);
  return p_gripper + g.cross(tau_kept) / g.squaredNorm();
}

/// How far the straight part of a span passes beside the contact it leaves
/// when the DLO has a bending stiffness EI (ours; the paper's spans are
/// straight up to the contact). Under tension T an elastic DLO bends over a
/// contact in a rounded corner, not a kink: away from it each span runs
/// straight on a line (its asymptote) that misses the contact point by the
/// moment there over the tension, d = M / T, on the side the contact pushes
/// the DLO. Where the DLO touches at a point the moment is the free
/// elastica's, whose first integral EI theta'^2 / 2 = T (1 - cos phi) gives
/// M = 2 sqrt(EI T) sin(phi / 2), phi the angle between the span and the
/// DLO's tangent at the contact: half the bend delta between the two spans
/// (the tensions about equal). Returns the vector that moves the line of
/// force f (the pull on one gripper towards the contact) onto the contact;
/// f_other is the other span's pull. Zero when EI is 0, the DLO is straight
/// or a pull is under 0.1 N. It overstates d where the DLO wraps a post's
/// arc (the curvature M / EI above 1 / the post's radius: past about 46 deg
/// on configuration 2); on the search the pipeline's point holds well
/// before that (about 20 deg there), not while Algorithm 3's C wraps it.
Eigen::Vector3d elasticaLineShift(double EI_Nm2, const Eigen::Vector3d& f, const Eigen::Vector3d& f_other);

/// Where the straight part of a DLO clamped in a gripper's fingers passes
/// the TCP (ours, stop 49; docs/method.md "The fixture's line leaves the
/// fingers' bend"). The fingers hold the DLO along their axis `axis_out`
/// (unit, pointing out of the grasp along the span); a span that pulls
/// along f at psi to that axis bends over about sqrt(EI / T) beside the
/// fingers and runs straight on a line that misses the TCP by the fingers'
/// moment over the tension, d = 2 sqrt(EI / T) sin(psi / 2) (the same first
/// integral as elasticaLineShift, the fingers' tangent the axis), towards
/// the axis across the pull. Returns the vector from the TCP onto that line;
/// zero when EI is 0, the pull is under 0.1 N or along the axis.
Eigen::Vector3d fingerBendShift(double EI_Nm2, const Eigen::Vector3d& f, const Eigen::Vector3d& axis_out);
/// The part of fingerBendShift in the vertical plane through the pull (its
/// component across the pull in that plane; continuous as the pull turns
/// about the vertical): the fixture branch's, whose whole bend, its part in
/// the board's plane too, moved the simulated fixtures' y the wrong way.
/// Zero for a pull within 0.06 deg of the vertical.
Eigen::Vector3d verticalFingerBendShift(double EI_Nm2, const Eigen::Vector3d& f, const Eigen::Vector3d& axis_out);

}  // namespace capstan::engine
