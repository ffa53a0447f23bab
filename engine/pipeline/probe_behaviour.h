#pragma once

#include "engine/pipeline/search_behaviour.h"

#include <optional>
#include <string>
#include <vector>

namespace capstan::engine {

/// A span the probe could turn: the arm at its end, where the pending
/// chained contact would lie were it on this span, the chain's end there,
/// and what the near lines on it hold so far.
struct ProbeCandidate {
  Arm arm = Arm::kLeft;
  Eigen::Vector3d gripper_B = Eigen::Vector3d::Zero();      ///< the arm's TCP now [m].
  Eigen::Vector3d guess_B = Eigen::Vector3d::Zero();        ///< the contact, were it on this span [m].
  Eigen::Vector3d chain_end_B = Eigen::Vector3d::Zero();    ///< the chain's end on this span [m].
  Eigen::Matrix2d information = Eigen::Matrix2d::Zero();    ///< ContactTracker::nearInformation [1].
};

/// The probe chosen: C of `arm` about `center_B` by the signed `angle_rad`
/// (+ counterclockwise about z_B) at `angular_speed_rad_s`, and the
/// smallest eigenvalue of the near lines' information after it, as
/// predicted.
struct ProbePlan {
  Arm arm = Arm::kLeft;
  Eigen::Vector3d center_B = Eigen::Vector3d::Zero();
  double angle_rad = 0.0;
  double angular_speed_rad_s = 0.0;
  double min_eigenvalue = 0.0;
};

/// Chooses the probe that adds the most information (ours, the issue's
/// "active sensing"): for each candidate span, C of its arm about the guess
/// by `turn_rad` in the sense that bends the DLO more at the contact (the
/// other unwraps it and the contact is lost), its gripper moving at
/// `gripper_speed_m_s` (at most `max_rate_rad_s` about the guess) and kept
/// within the workspace; the near line of each tick of the turn (`dt_s`
/// apart) passes through the contact, and the plan is the one whose lines,
/// added to those the span has, give the largest smallest eigenvalue of the
/// planar information. nullopt when no candidate fits.
std::optional<ProbePlan> planProbe(const std::vector<ProbeCandidate>& candidates, double turn_rad,
                                   double gripper_speed_m_s, double max_rate_rad_s, double dt_s,
                                   const SafetyLimits& limits);

/// Active sensing where the search's motion was not informative (ours): a
/// search leg ended with a chained contact in hand whose lines never crossed
/// at a useful angle (met near the leg's end, or the leg turned back on the
/// tension). Before the leg reverses (which unwraps the contact), the near
/// span is turned about the contact with C on its arm, chosen by planProbe
/// from the spans the span test has not ruled out, and stopped as soon as
/// the estimate converges (within 2 T_c1 of the chain's end it is that
/// contact itself, seen through its wrap, and dropped); a span the test
/// rules out mid-turn, or a turn
/// that ends without convergence or stalls (its arm no longer follows C,
/// pipeline.probe_stall_s), hands over to the other span once. Then
/// the arms circle back to where the leg ended and the search goes on; a
/// contact still unestimated is said (one event: when it was met, what was
/// tried).
class ProbeBehaviour {
 public:
  enum class Result { kRunning, kDone };

  ProbeBehaviour(const EstimatorParams& estimator, const PipelineParams& pipeline)
      : estimator_(estimator), pipeline_(pipeline) {}

  /// `from_hold`: a two-peg hold asked for it (the way back is to the hold's
  /// pose, which the state's name says).
  void start(const TickContext& ctx, ContactTracker& tracker, ContactBook& book, MotionPort& port,
             bool from_hold = false);
  Result step(const TickContext& ctx, const SearchBehaviour& search, ContactTracker& tracker, ContactBook& book,
              MotionPort& port);
  std::string stateName() const;

 private:
  /// Plans and starts a turn on a span not yet turned; false when none fits.
  bool startTurn(const TickContext& ctx, ContactTracker& tracker, ContactBook& book, MotionPort& port);
  /// Stops the running turn (its angle is kept for the way back).
  void stopTurn(const TickContext& ctx, MotionPort& port);
  /// The next way back (the last turn first); kDone when none is left.
  Result startReturn(MotionPort& port);

  struct Turn {
    Arm arm = Arm::kLeft;
    Eigen::Vector3d center_B = Eigen::Vector3d::Zero();
    Eigen::Vector3d start_B = Eigen::Vector3d::Zero();  // the gripper as the turn started [m]
    double speed_rad_s = 0.0;
    double spanned_rad = 0.0;
    double gained_rad = 0.0;  // the most of the turn made so far, unsigned [rad]
    double gained_s = 0.0;    // when it last grew by kStallStep (or the turn started) [s]
    /// The angle turned so far about center_B, signed [rad].
    double angleMade(const TickContext& ctx) const;
  };
  /// Whether the running turn has stalled (pipeline.probe_stall_s): its
  /// gripper has not gone on round the circle by half a degree for that long.
  bool stalled(const TickContext& ctx);
  enum class Phase { kTurn, kReturn };

  EstimatorParams estimator_;
  PipelineParams pipeline_;
  Phase phase_ = Phase::kTurn;
  int key_ = -1;               // the record probed
  double detected_s_ = 0.0;    // when it was met
  double start_s_ = 0.0;
  std::vector<Turn> turns_;    // made so far, in order
  TurnBack turn_back_{false};  // a turn stops near the tension limit once it was under it
  bool from_hold_ = false;  // started by a two-peg hold
};

}  // namespace capstan::engine
