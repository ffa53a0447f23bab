#pragma once

#include "engine/estimation/estimator_params.h"

#include <Eigen/Core>

#include <optional>

namespace capstan::engine {

/// What the monitor concluded at one step.
enum class EstimateEvent {
  kNone,        ///< nothing new.
  kConverged,   ///< the estimate was accepted for the first time (N > T_n).
  kTwoPegs,     ///< within W of the first acceptance it moved by more than T_c2.
  kNewContact,  ///< after acceptance it re-converged more than T_c1 away.
};

/// Convergence and jump tests of Algorithms 2 and 3 (paper Section VI).
///
/// A step is good when every eigenvalue of P is below T_v and the estimate is
/// at least T_p from the TCP midpoint (x_L + x_R)/2; N counts consecutive
/// good steps and the estimate is accepted while N > T_n.
///
/// Our reading of the jump tests (the paper's "p_i^old" is ambiguous for an
/// estimate updated every step): the accepted point p_i is the running mean
/// of the accepted estimates that stay within T_p of it. Within W seconds of
/// the first acceptance, an accepted estimate farther than T_c2 from p_i
/// means two pegs are touched at once (reported once); after that, one
/// farther than T_c1 means a new contact (reported once until reset()).
class ConvergenceMonitor {
 public:
  explicit ConvergenceMonitor(EstimatorParams params = {});
  void reset();

  /// One step: t_s [s], p_hat [m] and P [m^2] of the filter, TCP positions [m].
  EstimateEvent step(double t_s, const Eigen::Vector3d& p_hat_B, const Eigen::Matrix3d& P,
                     const Eigen::Vector3d& x_L_B, const Eigen::Vector3d& x_R_B);

  bool converged() const { return n_ > params_.T_n; }  ///< N > T_n now.
  int count() const { return n_; }                     ///< N.
  /// The accepted contact position p_i, once accepted [m].
  const std::optional<Eigen::Vector3d>& accepted() const { return accepted_; }
  /// Moves the accepted p_i with the estimate (ContactEstimator::translate).
  void translate(const Eigen::Vector3d& dp_B) {
    if (accepted_ && dp_B.allFinite()) *accepted_ += dp_B;
  }
  /// Time of the first acceptance [s].
  std::optional<double> acceptedAt_s() const { return accepted_at_s_; }
  /// Distance of the latest accepted estimate from p_i [m].
  double lastJump_m() const { return last_jump_m_; }
  const Eigen::Vector3d& eigenvalues() const { return lambda_; }  ///< of the last P [m^2].

 private:
  EstimatorParams params_;
  int n_ = 0;
  std::optional<Eigen::Vector3d> accepted_;
  std::optional<double> accepted_at_s_;
  long accepted_samples_ = 0;
  bool two_pegs_reported_ = false;
  bool new_contact_reported_ = false;
  double last_jump_m_ = 0.0;
  Eigen::Vector3d lambda_ = Eigen::Vector3d::Zero();
};

}  // namespace capstan::engine
