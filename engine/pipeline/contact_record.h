#pragma once

#include "engine/estimation/estimator_params.h"
#include "engine/model/feature_point.h"

#include <Eigen/Core>

#include <optional>
#include <string_view>

namespace capstan::engine {

/// Which estimator the pipeline runs for unilateral and bilateral contacts.
enum class EstimatorKind {
  /// eq. (5): both wrists' forces (the paper). A chained contact's
  /// propagated force points where the DLO's length puts the contact on the
  /// near wrist's line, and, once the near lines (from 1 s before the span
  /// turned off the chain's end) have turned by
  /// PipelineParams::triangulation_spread_rad, at their crossing (ours,
  /// docs/method.md "Chained contacts").
  kTwoSensor,
  kOneSensor,  ///< the prior work's [7] baseline: one net force (the left wrist), eq. (3) form.
  /// eq. (5) as kTwoSensor with the DLO's length alone for a chained
  /// contact (the default until the crossing was found the better one).
  kTwoSensorLength,
};

/// "two-sensor", "one-sensor", "two-sensor-length" (the command line's and the logs' names).
std::string_view toString(EstimatorKind k);
std::optional<EstimatorKind> parseEstimatorKind(std::string_view name);
/// "search", "route".
std::string_view toString(PipelineParams::Motion m);
std::optional<PipelineParams::Motion> parseMotion(std::string_view name);

/// One contact the pipeline estimated: what it knows of it. Nothing here
/// comes from ground truth (the evaluation keeps its own books, keyed by
/// `key`).
struct ContactRecord {
  int key = -1;                            ///< unique within a run, in order of detection.
  int point_id = -1;                       ///< in the graph (-1 until converged; fixtures at detection).
  FeatureClass cls = FeatureClass::kUnilateral;
  int bilateral_index = 0;                 ///< j for B points.
  int sweep_leg = 1;                       ///< +1: the side met moving forward (pushed back), -1: the other.
  Eigen::Vector3d estimate_B = Eigen::Vector3d::Zero();  ///< the latest p_hat [m]: the DLO's centre line.
  /// From p_hat to the contacted surface under the DLO (contactSurfacePoint:
  /// a cable radius towards the obstacle; zero for a fixture or an unknown
  /// diameter), frozen when the contact is fixed [m].
  Eigen::Vector3d surface_offset_B = Eigen::Vector3d::Zero();
  /// The contact's location as the paper scores it: the contacted surface [m].
  Eigen::Vector3d surfaceB() const { return estimate_B + surface_offset_B; }
  Eigen::Matrix3d covariance_m2 = Eigen::Matrix3d::Zero();
  bool converged = false;
  bool fixed = false;
  bool routed = false;                     ///< Algorithm 3's E, B, C made about it (motion: route).
  /// Met off the known contacts (ContactTracker's watch, or a span found bent
  /// at a leg's end): converging within 2 T_c1 of the chain's end it is that
  /// contact round its wrap, and the record is dropped.
  bool off_known = false;
  /// Chained in a two-peg hold (TwoPegBehaviour) with the near lines'
  /// crossing on: located by that crossing alone, once the probe's turn
  /// spread them. (Its length-constrained crossing, with the DLO on three
  /// or more contacts, converged 30 mm along the near line off the post on
  /// two-slot cell 38 of tuning seed 1.) Since stop 35 every chained contact
  /// is placed so while the crossing is on (ContactTracker::estimate); the
  /// flag says the hold chained it, and nothing reads it to decide.
  bool near_lines_only = false;
  /// Where the probe should look along the near line (the point on it
  /// nearest this): the two-peg manoeuvre's p_i, which the DLO's length
  /// misplaces on three or more contacts [m].
  std::optional<Eigen::Vector3d> probe_hint_B;
  /// The DLO's bend at the contact at convergence, and whether p_i now holds
  /// because it bends more (EstimatorParams::hold_bend_rad) [rad].
  double bend_at_convergence_rad = 0.0;
  /// The grippers' positions at convergence: how far they moved since, the
  /// estimate staying, tells a peg from two pegs' crossing (TwoPegBehaviour) [m].
  Eigen::Vector3d p_R_at_convergence_B = Eigen::Vector3d::Zero();
  Eigen::Vector3d p_L_at_convergence_B = Eigen::Vector3d::Zero();
  bool held = false;
  int hold_ticks = 0;                      ///< consecutive ticks past the hold bend.
  /// The sum and count of the estimates from convergence until p_i holds
  /// (it holds at their mean).
  Eigen::Vector3d converged_sum_B = Eigen::Vector3d::Zero();
  long converged_samples = 0;
  double detected_s = -1.0, converged_s = -1.0, fixed_s = -1.0;
};

/// The estimate of a converged contact not yet fixed, as the pipeline made
/// it this tick (after the filter's update): the sample the error metrics
/// average from convergence until the contact is fixed. Published in the
/// Snapshot; the evaluation scores it against the truth.
struct ConvergedEstimate {
  int key = -1;                                          ///< ContactRecord::key.
  Eigen::Vector3d p_B = Eigen::Vector3d::Zero();         ///< the DLO's centre line at the contact [m].
  Eigen::Vector3d surface_B = Eigen::Vector3d::Zero();   ///< the contacted surface under it [m].
};

}  // namespace capstan::engine
