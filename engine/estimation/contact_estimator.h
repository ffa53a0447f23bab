#pragma once

#include "engine/estimation/estimator_params.h"

#include <Eigen/Core>

namespace capstan::engine {

/// Kalman filter on a static contact point p_i in {B} (paper Section IV).
///
/// A taut span pulls the sensor at p_s along f, so the contact lies on the
/// line through p_s along f. With G(f) = (f^T f) I_3 - f f^T, which
/// annihilates f and scales the plane normal to f by |f|^2, the line gives
/// the linear observation G(f) p_s = G(f) p_i  (eq. 2 and 4).
///
/// Prediction: p^- = p, P^- = P + q I. Update with R = sigma^2 I:
///  - eq. (3), one force:  z = G_{i-1} p_{i-1},                H = G_{i-1};
///  - eq. (5), two forces: z = [G_i p_{i+1}; G_{i-1} p_{i-1}], H = [G_i; G_{i-1}].
/// With R = sigma^2 I the gain K = P^- H^T (H P^- H^T + R)^{-1} is computed
/// in its equivalent information form, P = (P^-^{-1} + H^T H / sigma^2)^{-1},
/// K = P H^T / sigma^2, using H^T H = sum G^2 and G^2 = |f|^2 G: only 3x3
/// algebra. Initial state p(0) = 0 (base origin), P(0) = eps I.
class ContactEstimator {
 public:
  explicit ContactEstimator(EstimatorParams params = {});

  /// Restarts the filter at p0 [m] with P = eps I.
  void reset(const Eigen::Vector3d& p0_B = Eigen::Vector3d::Zero());
  /// Moves p_hat by dp [m], P and the steps kept: a correction of the forces
  /// it integrated that moves their lines' crossing by dp (the fixture's
  /// slack end re-zeroed, FixtureBehaviour). Non-finite dp is ignored.
  void translate(const Eigen::Vector3d& dp_B) {
    if (dp_B.allFinite()) p_ += dp_B;
  }

  /// eq. (3): one weight-compensated force f_B [N] acting along the span
  /// through the point p_B [m]. Returns false (state unchanged) when an input
  /// is not finite or the force is (near) zero.
  bool updateOneForce(const Eigen::Vector3d& f_B, const Eigen::Vector3d& p_B);
  /// The same with the measurement noise sigma [N^2 m] given: the one-sensor
  /// baseline runs eq. (3) with the paper's sigma (sigma_N2m), the fixture
  /// branch with sigma_one_force_N2m.
  bool updateOneForce(const Eigen::Vector3d& f_B, const Eigen::Vector3d& p_B, double sigma_N2m);

  /// eq. (5): f_i [N] along the span through p_{i+1} [m] and f_{i-1} [N]
  /// along the span through p_{i-1} [m]. The forces' signs do not matter
  /// (G(-f) = G(f)). Returns false (state unchanged) on non-finite input or
  /// when both forces vanish.
  bool updateTwoForces(const Eigen::Vector3d& f_i_B, const Eigen::Vector3d& p_ip1_B,
                       const Eigen::Vector3d& f_im1_B, const Eigen::Vector3d& p_im1_B);

  const Eigen::Vector3d& estimate() const { return p_; }      ///< p_hat in {B} [m].
  const Eigen::Matrix3d& covariance() const { return P_; }    ///< P [m^2].
  /// Eigenvalues of P in increasing order [m^2].
  Eigen::Vector3d eigenvalues() const;
  /// Number of updates since reset.
  long steps() const { return steps_; }
  const EstimatorParams& params() const { return params_; }

  /// G(f) = (f^T f) I - f f^T: rank 2 for f != 0, G f = 0 [N^2].
  static Eigen::Matrix3d observationMatrix(const Eigen::Vector3d& f);

 private:
  bool update(const Eigen::Vector3d* f, const Eigen::Vector3d* p, int n, double sigma_N2m);

  EstimatorParams params_;
  Eigen::Vector3d p_ = Eigen::Vector3d::Zero();
  Eigen::Matrix3d P_ = Eigen::Matrix3d::Identity();
  long steps_ = 0;
};

}  // namespace capstan::engine
