#include "engine/estimation/contact_estimator.h"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

namespace capstan::engine {

ContactEstimator::ContactEstimator(EstimatorParams params) : params_(params) { reset(); }

void ContactEstimator::reset(const Eigen::Vector3d& p0_B) {
  p_ = p0_B;
  P_ = params_.eps_m2 * Eigen::Matrix3d::Identity();
  steps_ = 0;
}

Eigen::Matrix3d ContactEstimator::observationMatrix(const Eigen::Vector3d& f) {
  return f.squaredNorm() * Eigen::Matrix3d::Identity() - f * f.transpose();
}

bool ContactEstimator::updateOneForce(const Eigen::Vector3d& f_B, const Eigen::Vector3d& p_B) {
  return update(&f_B, &p_B, 1, params_.sigma_one_force_N2m);
}

bool ContactEstimator::updateOneForce(const Eigen::Vector3d& f_B, const Eigen::Vector3d& p_B, double sigma_N2m) {
  return update(&f_B, &p_B, 1, sigma_N2m);
}

bool ContactEstimator::updateTwoForces(const Eigen::Vector3d& f_i_B, const Eigen::Vector3d& p_ip1_B,
                                       const Eigen::Vector3d& f_im1_B, const Eigen::Vector3d& p_im1_B) {
  const Eigen::Vector3d f[2] = {f_i_B, f_im1_B};
  const Eigen::Vector3d p[2] = {p_ip1_B, p_im1_B};
  return update(f, p, 2, params_.sigma_N2m);
}

bool ContactEstimator::update(const Eigen::Vector3d* f, const Eigen::Vector3d* p, int n, double sigma) {
  double total = 0.0;
  for (int k = 0; k < n; ++k) {
    if (!f[k].allFinite() || !p[k].allFinite()) return false;
    total += f[k].squaredNorm();
  }
  if (total < 1e-12) return false;

  // eq. (3) may run with its own sigma (see EstimatorParams); its prior keeps
  // the paper's ratio of prior to measurement information, P(0) = eps
  // (sigma_1/sigma)^2, or the prior at the base origin would pull the
  // estimate by centimetres. (With the paper's sigma, r = 1.)
  if (steps_ == 0 && n == 1) {
    const double r = sigma / params_.sigma_N2m;
    P_ *= r * r;
  }
  // Prediction: static point, random-walk uncertainty.
  const Eigen::Matrix3d P_prior = P_ + params_.q_m2 * Eigen::Matrix3d::Identity();

  // H^T H / sigma^2 and H^T (z - H p^-) / sigma^2 without forming the 6x3 H.
  const double inv_r = 1.0 / (sigma * sigma);
  Eigen::Matrix3d info = Eigen::Matrix3d::Zero();
  Eigen::Vector3d rhs = Eigen::Vector3d::Zero();
  for (int k = 0; k < n; ++k) {
    const Eigen::Matrix3d G = observationMatrix(f[k]);
    const Eigen::Matrix3d GtG = f[k].squaredNorm() * G;  // G symmetric, G^2 = |f|^2 G
    info.noalias() += inv_r * GtG;
    rhs.noalias() += inv_r * GtG * (p[k] - p_);
  }
  Eigen::Matrix3d P_post = (P_prior.inverse() + info).inverse();
  P_post = 0.5 * (P_post + P_post.transpose());
  if (!P_post.allFinite()) return false;
  p_ += P_post * rhs;  // K (z - H p^-)
  P_ = P_post;
  ++steps_;
  return true;
}

Eigen::Vector3d ContactEstimator::eigenvalues() const {
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
  es.computeDirect(P_, Eigen::EigenvaluesOnly);
  return es.eigenvalues();
}

}  // namespace capstan::engine
