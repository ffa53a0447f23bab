#pragma once

#include "engine/pipeline/contact_tracker.h"

#include <string>

namespace capstan::engine {

/// Algorithm 2's search: lower the taut DLO to peg height with A (guarded:
/// a wrist's vertical force changing by f_d / 4 means the DLO met something
/// below; the DLO is lifted 5 mm and searched at that height; ours; a wrist
/// low enough for the end hanging beyond its grasp to reach the table no
/// longer guards, setHanging), then three legs of A along x_B about where it
/// started, forward to +d, back to -d and forward to the start
/// (PipelineParams::sweep_distance_m; so it can resume after the two-peg
/// manoeuvre or a route), the ContactTracker estimating every contact met on
/// the way. A leg turns back before the tension limit would stop A
/// (turn_back_fraction). Each leg the sweep steps on to does so only once
/// the pull has fallen under the re-arm level on it, or has risen halfway
/// from the turn-back level to the limit (turn_back_rearm_per_leg). With the
/// DLO straight and no contact in hand it backs off and runs on again
/// instead, once (turn_back_retry). A leg that reverses ends what it found
/// (its contacts unwrap). After the last leg the contacts are classified
/// (classifyContacts). It hands over to the two-peg manoeuvre and, with
/// motion: route, to Algorithm 3's route; both resume it with startLeg().
/// A leg that ends with a chained contact unestimated hands over to the
/// probe first (kProbe, once per contact; ProbeBehaviour), which hands back
/// with the leg's primitive ended: the next step goes on to the next leg.
class SearchBehaviour {
 public:
  enum class Result { kRunning, kTwoPegs, kRoute, kProbe, kDone };

  SearchBehaviour(const EstimatorParams& estimator, const PipelineParams& pipeline)
      : estimator_(estimator), pipeline_(pipeline) {}

  /// The free DLO hanging beyond each grasp [m] (0: none or unknown): once a
  /// wrist is within that (plus kEndReachMargin_m) of the table its end
  /// lands there, and the change of its vertical pull is the end's, not an
  /// obstacle's.
  void setHanging(double right_m, double left_m) {
    hanging_R_m_ = right_m;
    hanging_L_m_ = left_m;
  }
  /// Lowers the DLO to search_height_m; the legs follow.
  void start(const TickContext& ctx, MotionPort& port);
  Result step(const TickContext& ctx, ContactTracker& tracker, ContactBook& book, MotionPort& port);
  /// The current leg again, from where the DLO is (after the two-peg
  /// manoeuvre or a route).
  void startLeg(const TickContext& ctx, MotionPort& port);
  /// The two-peg manoeuvre is made once per leg.
  void markTwoPegsDone() { two_pegs_done_leg_ = sweep_index_ + 1; }
  /// What the tracker is told while this search is the caller
  /// (`searching`: a leg runs, not the two-peg manoeuvre or a route).
  ContactTracker::Mode trackerMode(bool searching, bool routing) const;
  /// The current leg's direction: +1 forward, -1 backward.
  int leg() const { return leg_; }
  bool lowering() const { return lowering_; }
  /// The leg under way, 1 to kLegs (the lowering counts as leg 1's start).
  int legNumber() const { return sweep_index_ + 1; }
  static constexpr int kLegs = 3;
  std::string stateName() const {
    return lowering_ ? "lower to peg height (A)" : "search back and forth (A)";
  }

 private:
  /// A of the search along x_B (`sign` +1 forwards), at the search's speed.
  void runAlongX(double sign, double distance_m, MotionPort& port);

  EstimatorParams estimator_;
  PipelineParams pipeline_;
  bool lowering_ = true;
  bool backing_off_ = false;              // lifting after the guarded descent met something
  double fz_R0_ = 0.0, fz_L0_ = 0.0;      // the wrists' vertical pulls as the descent started [N]
  double hanging_R_m_ = 0.0, hanging_L_m_ = 0.0;  // the free ends beyond the grasps [m]
  int leg_ = 1;
  int bent_checked_leg_ = -1;             // the sweep index whose end looked for a bent span
  int extended_leg_ = -1;                 // the sweep index whose leg went on past its end
  int turned_back_leg_ = -1;              // the sweep index whose leg turned back at the tension limit
  double run_sign_ = 1.0;                 // the way A of the search runs along x (+1 forwards)
  int retried_leg_ = -1;                  // the sweep index whose leg backed off to run on again
  bool retry_backoff_ = false;            // backing off after the straight DLO stuck on a contact
  TurnBack turn_back_{true};              // a leg may turn back at the tension limit (re-armed under it)
  int sweep_index_ = 0;                   // 0, 1, 2
  double sweep_origin_x_m_ = 0.0;         // x of the absolute TCP pose at the start [m]
  int two_pegs_done_leg_ = 0;             // the leg the manoeuvre was last made on (sweep_index + 1)
  int probed_key_ = -1;                   // the contact last handed to the probe
};

}  // namespace capstan::engine
