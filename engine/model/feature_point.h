#pragma once

#include "engine/core/types.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace capstan::engine {

/// A feature point v_i = (p_i, Q_i, m_i, S_i) of the DLO path graph, all in
/// the base frame {B} (z up), SI units.
struct FeaturePoint {
  int id = -1;                                          ///< stable identity; survives re-indexing.
  FeatureClass cls = FeatureClass::kGripper;            ///< semantic class S.
  Arm arm = Arm::kNone;                                 ///< for grippers: which arm.
  Eigen::Vector3d p_B = Eigen::Vector3d::Zero();        ///< position of the point in {B} [m]: the DLO's
                                                        ///< centre line (the path runs through it).
  /// The contacted surface under the DLO at a contact (U, B: a cable radius
  /// from p_B towards the obstacle; F: p_B): where the contact is, as the
  /// paper scores it [m].
  Eigen::Vector3d surface_B = Eigen::Vector3d::Zero();
  Eigen::Quaterniond Q_B = Eigen::Quaterniond::Identity();  ///< orientation of frame {h_i} in {B}.
  double mass_kg = 0.0;                                 ///< m_i: equal share of the DLO mass [kg].
  int bilateral_index = 0;                              ///< j in 1..4 for class B, 0 otherwise.
  int constraint_id = -1;                               ///< B points of one hook share it; -1 otherwise.
  double thickness_m = 0.0;                             ///< t_i = |p^k - p^s|, (k,s) in {(1,2),(3,4)} [m].
  double width_m = 0.0;                                 ///< w_i = |p^k - p^s|, (k,s) in {(1,3),(2,4)} [m].
  Eigen::Matrix3d covariance_m2 = Eigen::Matrix3d::Zero();  ///< P of the estimate of p_B [m^2].
  bool converged = false;                               ///< the estimate met the convergence test.
  bool fixed = false;                                   ///< p_B is fixed in the model (no longer estimated).
  bool held = false;                                    ///< p_B holds as the DLO wraps it (the pipeline's hold).
  bool linked = true;                                   ///< on the path (B points: see DloGraph).
  double hanging_mass_kg = 0.0;                         ///< for an end gripper: untensioned DLO beyond it [kg].

  /// The x axis of the point's frame (chi_i for U and B), in {B}.
  Eigen::Vector3d xAxis() const { return Q_B * Eigen::Vector3d::UnitX(); }
  bool isContact() const { return cls != FeatureClass::kGripper; }
};

}  // namespace capstan::engine
