#pragma once

#include "engine/model/model_params.h"
#include "engine/pipeline/contact_geometry.h"
#include "engine/pipeline/search_behaviour.h"

#include <optional>
#include <string>
#include <vector>

namespace capstan::engine {

/// Algorithm 3's manoeuvre for two pegs met at once (lines 6-11): R
/// forwards and L backwards about p_i (C) turns the DLO off one peg, and
/// the peg left is estimated with eq. (5) holding still. The paper turns
/// both by theta_d; ours, the arm whose span turns off the pegs (L, then R
/// in the mirror, on a leg that met them forwards) by two_peg_leave only,
/// so that a hook's span is not swung onto its slot's far post. Ours, to
/// estimate each peg with both wrists' forces rather than one through the
/// propagated force: then the mirror (R backwards, L forwards, each arm as
/// far past where the pegs were met as the other went) for the other peg,
/// and back to that recovery pose, where the search resumes. A peg left is
/// fixed once refined for two_peg_refine_s after it converged, or given up
/// after 2 W;
/// a hold whose contact is one this leg already has, or that fixed its peg
/// and saw the estimate move on, ends at once; a C near the tension limit
/// stops there, its mover turns back a quarter of theta_d, and the manoeuvre
/// goes on (ours); when a C before the manoeuvre's first hold stopped so,
/// that hold is skipped: the span it pressed met a peg the test had not
/// seen, and a hold on two pegs fixes their lines' crossing (ours,
/// two_peg_skip_pressed; the mirror's hold always runs). The first hold's
/// point is not fixed when it lies over T_c1 / 2 from where the pressing
/// span's lines crossed as its C turned them (by more than
/// triangulation_spread): the DLO still leans on both pegs (ours,
/// two_peg_hold_check). A hold whose contact is
/// met while one wrist's line still runs to the post an earlier hold fixed
/// (a hook's two slots: the DLO lies on a post of each) is a chained contact
/// on the other span, handed to the probe (kProbe); afterProbe() goes on.
class TwoPegBehaviour {
 public:
  enum class Result { kRunning, kResume, kProbe };

  TwoPegBehaviour(const ModelParams& model, const EstimatorParams& estimator, const PipelineParams& pipeline)
      : model_(model), estimator_(estimator), pipeline_(pipeline) {}

  /// Drops what was estimated (it leans on both pegs) and starts the first
  /// move; `leg` is the search leg's direction (+1 forwards) that met them.
  void start(const TickContext& ctx, int leg, ContactTracker& tracker, ContactBook& book, MotionPort& port);
  Result step(const TickContext& ctx, const SearchBehaviour& search, ContactTracker& tracker, ContactBook& book,
              MotionPort& port);
  /// The probe a hold handed its contact to is done: the hold ends as it
  /// would have (its contact fixed if it converged) and the next move starts.
  Result afterProbe(const TickContext& ctx, ContactTracker& tracker, ContactBook& book, MotionPort& port);
  std::string stateName() const;

 private:
  /// One step: an arm circling p_i (C) by an angle, forwards (+x_B) when
  /// positive; or, with no arm, estimating the one peg the DLO is left on.
  struct Move {
    std::optional<Arm> arm;  // nullopt: estimate
    double angle_rad = 0.0;  // signed, + forwards [rad]
    bool back_off = false;   // a C stopped near the tension limit turning back
  };
  /// Starts moves_[index_]; kResume past the last.
  Result startMove(const TickContext& ctx, ContactTracker& tracker, ContactBook& book, MotionPort& port);
  /// No hold among the moves before moves_[index_].
  bool beforeFirstHold() const;
  /// A C among the moves before moves_[index_] stopped near the tension
  /// limit (a back-off follows it).
  bool pressedSoFar() const;
  /// Indices into book.contacts of the records fixed since the manoeuvre started.
  std::vector<std::size_t> fixedByThisManoeuvre(const ContactBook& book) const;
  /// The two points this manoeuvre fixed, when they are one post seen from
  /// its two sides (oneWrap), become one at their midpoint (ours).
  void mergeOneWrap(const TickContext& ctx, ContactBook& book, MotionPort& port) const;
  /// The hold's contact is chained off the point an earlier hold fixed:
  /// exactly one wrist's line runs to that point, both spans taut (ours).
  bool chainOffFixed(const TickContext& ctx, ContactTracker& tracker, ContactBook& book) const;
  /// The first estimate, dropped as leaning on both pegs, was a peg of its
  /// own (ours): the manoeuvre fixed two points with it between them, 2 T_c1
  /// or more from every fixed contact; at the two-peg test the wrists' lines
  /// did not each pass a different one of them (their crossing), and the
  /// grippers had moved T_c1 / 2 since it converged. It is fixed again.
  void keepFirstPeg(const TickContext& ctx, ContactBook& book, MotionPort& port);
  /// The hold ends: its contact fixed if converged (unless firstHoldOnTwo),
  /// dropped if not, and the next move starts.
  Result endHold(const TickContext& ctx, ContactTracker& tracker, ContactBook& book, MotionPort& port);

  /// The pressing arm's line this tick into pressed_ (its C before the
  /// first hold, or that C's back-off).
  void addPressedLine(const TickContext& ctx);
  /// Whether the first hold's converged point lies over T_c1 / 2 from where
  /// the pressing span's lines crossed as its C turned them by more than
  /// triangulation_spread (ours, two_peg_hold_check): the DLO leans on two
  /// contacts, and eq. (5) crossed their lines. If so, pushes the event.
  bool firstHoldOnTwo(const TickContext& ctx, ContactBook& book) const;
  ModelParams model_;
  EstimatorParams estimator_;
  PipelineParams pipeline_;
  /// The pressing arm's lines over its C before the first hold: its span
  /// pivots about the contact it leans on.
  LineCrossing pressed_;
  Arm press_arm_ = Arm::kRight;  // the arm that turns theta_d before the first hold
  Eigen::Vector3d pivot_B_ = Eigen::Vector3d::Zero();  // p_i the arms circle [m]
  std::vector<Move> moves_;
  std::size_t index_ = 0;
  double move_t0_ = 0.0;
  int fixed_at_start_ = 0;     // the contacts fixed when this move started
  std::size_t first_record_ = 0;  // book.contacts' size as the manoeuvre started
  TurnBack turn_back_{false};  // this C may stop near the tension limit once it was under it
  /// What the two-peg test saw (start): the converged first estimate it
  /// dropped, with its graph point, and each wrist's line then.
  struct FirstEstimate {
    ContactRecord rec;
    FeaturePoint point;
    Eigen::Vector3d point_B;  // where it would have been fixed (ContactBook::pointOf) [m]
    Eigen::Vector3d p_R, f_R, p_L, f_L;
  };
  std::optional<FirstEstimate> first_;
};

}  // namespace capstan::engine
