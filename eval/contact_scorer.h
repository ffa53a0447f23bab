#pragma once

#include "engine/run/run_driver.h"

#include <Eigen/Core>

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace capstan::eval {

/// What the evaluation keeps of one contact the pipeline estimated: the
/// truth element it is scored against and the error sums (docs/method.md
/// "Scoring").
struct ContactScore {
  /// The truth element the estimate is nearest to at its first scored tick
  /// (its convergence), among those touched so far and the fixtures.
  int truth_index = -1;
  /// Sum of |p_hat - p_true| per axis, converged..fixed, p_true the running
  /// mean of the contacted point over every tick it was touched so far.
  Eigen::Vector3d error_sum_m = Eigen::Vector3d::Zero();
  long error_samples = 0;
  /// Converged..fixed: p_hat at every tick, and the sum of the contacted
  /// point over the ticks it was touched (the scored window's own truth).
  std::vector<Eigen::Vector3d> scored_estimates_B;
  std::vector<Eigen::Vector3d> scored_surfaces_B;  ///< the pipeline's contacted-surface point, the same ticks.
  Eigen::Vector3d window_truth_sum_m = Eigen::Vector3d::Zero();
  long window_truth_samples = 0;
  /// Mean |p_hat - p_true| per axis over the scored window, p_true the mean
  /// of the contacted point over that same window (the evaluation's
  /// metric); -1 without samples.
  Eigen::Vector3d windowMeanAbsErrorM() const;
  /// Per truth element (the strict match scores against the element a
  /// point is matched to, not the one nearest at convergence): over the
  /// scored window, the sums of the element's DLO centre-line point and of
  /// its contacted surface point on the ticks it was touched.
  struct ElementWindow {
    Eigen::Vector3d centre_sum_m = Eigen::Vector3d::Zero();
    Eigen::Vector3d surface_sum_m = Eigen::Vector3d::Zero();
    long touched = 0;
    Eigen::Vector3d running_abs_sum_m = Eigen::Vector3d::Zero();  ///< sum |p_hat - running centre mean|.
  };
  std::vector<ElementWindow> elements;
  /// What an error is measured against.
  enum class Truth { kSurface, kCentreLine, kAxis, kRunningCentre };
  /// Mean |p_hat - truth| per axis over the scored window against element
  /// `i` of `truth` (for kAxis: the post's axis at the surface's mean height);
  /// -1 without samples.
  Eigen::Vector3d meanAbsErrorM(std::size_t i, Truth kind, const engine::GroundTruth& truth) const;
  /// The same with p_true the running mean at each tick; -1 without samples.
  Eigen::Vector3d runningMeanAbsErrorM() const;
};

/// Scores each tick's converged estimate (Snapshot::converged_estimate)
/// against the backend's ground truth (Snapshot::measurement.truth), keyed
/// by the contact's ContactRecord::key. Does nothing without a truth.
class ContactScorer : public engine::RunObserver {
 public:
  void onSnapshot(const engine::Snapshot& s) override;
  /// Forgets every score (a new engine: its keys start again).
  void reset() { scores_.clear(); }
  /// The score of a contact (nullptr: never scored).
  const ContactScore* find(int key) const;
  /// The active estimate's error against its truth element [mm] (NaN when
  /// nothing is estimated or it was not scored yet).
  Eigen::Vector3d activeErrorMm(const engine::Snapshot& s) const;
  /// The truth element of the active estimate (the console's marker).
  std::optional<Eigen::Vector3d> activeTruthB(const engine::Snapshot& s) const;

 private:
  std::map<int, ContactScore> scores_;
};

/// One expected truth element of a run, scored.
struct ScoredContact {
  std::string obstacle, element;          ///< the truth element.
  engine::FeatureClass true_class = engine::FeatureClass::kUnilateral;
  std::string classified = "none";        ///< U / B / F, or "none" when not found.
  bool converged = false;
  double convergence_s = -1.0;            ///< from detection to convergence [s].
  /// Mean |p_hat - p_true| per axis, converged..fixed, p_true the mean
  /// contacted point over that window (ContactScore::windowMeanAbsErrorM).
  Eigen::Vector3d mean_abs_error_m = Eigen::Vector3d::Constant(-1.0);
  /// The same against the running mean since first touch (our reading before).
  Eigen::Vector3d running_truth_error_m = Eigen::Vector3d::Constant(-1.0);
  Eigen::Vector3d estimate_B = Eigen::Vector3d::Zero();
  Eigen::Vector3d truth_B = Eigen::Vector3d::Zero();
};

/// The expected obstacles' truth elements, in the truth's order, each with
/// the first converged contact scored against it.
std::vector<ScoredContact> scoreContacts(const std::vector<std::string>& expected_obstacles,
                                         const engine::GroundTruth& truth,
                                         const std::vector<engine::ContactRecord>& contacts,
                                         const ContactScorer& scorer);

}  // namespace capstan::eval
