#pragma once

#include "engine/model/dlo_graph.h"
#include "engine/pipeline/contact_record.h"
#include "eval/contact_scorer.h"

#include <Eigen/Core>

#include <string>
#include <string_view>
#include <vector>

namespace capstan::eval {

/// Why a run did not do its job (a run may fail in several ways at once).
enum class FailureMode {
  kMissed,          ///< an expected contact has no point in the final graph.
  kExtra,           ///< a point of the final graph matches no expected contact (or a second point on one).
  kMisclassified,   ///< a matched point has the wrong class (or a hook's j are not 1..n).
  kNotConverged,    ///< a point was classified but never estimated (its estimate never converged).
  kPipelineFailed,  ///< the pipeline or the engine failed (the reason beside it).
  kTimedOut,        ///< the pipeline did not finish within the run's time bound.
};
/// "missed", "extra", "misclassified", "not_converged", "pipeline_failed", "timed_out".
std::string_view toString(FailureMode m);
constexpr FailureMode kFailureModes[] = {FailureMode::kMissed,        FailureMode::kExtra,
                                         FailureMode::kMisclassified, FailureMode::kNotConverged,
                                         FailureMode::kPipelineFailed, FailureMode::kTimedOut};

/// One expected truth element after the strict match.
struct ElementResult {
  std::string obstacle, element;
  engine::FeatureClass true_class = engine::FeatureClass::kUnilateral;
  int true_j = 0;                   ///< a hook post's j.
  bool matched = false;             ///< a graph point lies within the gate.
  int point_id = -1;
  engine::FeatureClass cls = engine::FeatureClass::kUnilateral;  ///< the matched point's class.
  int j = 0;                        ///< and its j.
  bool converged = false;
  double distance_m = -1.0;         ///< from the point to the element's surface (or clamp) at the match [m].
  Eigen::Vector3d estimate_B = Eigen::Vector3d::Zero();
  /// Mean |p_hat - p_true| per axis over the contact's scored window (-1 none):
  Eigen::Vector3d error_surface_m = Eigen::Vector3d::Constant(-1.0);  ///< the contacted surface (the paper's).
  Eigen::Vector3d error_centre_m = Eigen::Vector3d::Constant(-1.0);   ///< the DLO's centre line at the contact.
  Eigen::Vector3d error_axis_m = Eigen::Vector3d::Constant(-1.0);     ///< a post's axis (x, y).
  Eigen::Vector3d error_running_m = Eigen::Vector3d::Constant(-1.0);  ///< the running centre-line mean.
};

/// A run under strict scoring.
struct RunVerdict {
  bool success = false;
  struct Failure {
    FailureMode mode;
    std::string detail;  ///< for a person: which contact, which point, why.
  };
  std::vector<Failure> failures;
  std::vector<ElementResult> elements;  ///< the expected elements in truth order.
  int extra_points = 0;
  bool has(FailureMode m) const;
};

/// How strict.
struct StrictOptions {
  /// A point matches an element within this of the element's surface (a
  /// post) or clamp point, beyond the cable's radius [m].
  double gate_m = 0.010;
};

/// Judges a run (issue "An evaluation a user can trust", Deliver 3): the
/// final graph's contact points matched one to one to the expected truth
/// elements, nearest pairs first, within the gate. The run succeeds only if
/// the pipeline ended without failure or timeout, every expected element
/// has exactly one point of the right class (a hook's points j = 1..n), every
/// point converged, and no point is left over. No point defaults to a class.
RunVerdict judgeRun(bool pipeline_ok, bool timed_out, const std::string& failure,
                    const std::vector<std::string>& expected_obstacles, const engine::GroundTruth& truth,
                    const engine::DloGraph& graph, const std::vector<engine::ContactRecord>& records,
                    const ContactScorer& scorer, const StrictOptions& options = {});

/// The distance of a point from a truth element: from a post's surface in
/// the horizontal plane, from a clamp's point in 3D [m].
double distanceToElement(const Eigen::Vector3d& p_B, const engine::ContactTruth& element);

}  // namespace capstan::eval
