#pragma once

#include "engine/model/model_params.h"
#include "engine/pipeline/contact_book.h"
#include "engine/pipeline/contact_geometry.h"

#include <array>
#include <utility>

namespace capstan::engine {

/// Algorithm 2's contact step, made every tick while the search, the two-peg
/// manoeuvre or the route runs: a contact is detected when a wrist's force
/// leaves the gripper-gripper line (PipelineParams::contact_angle_rad) and
/// released when both line up again for PipelineParams::release_ticks; the
/// active contact is estimated with eq. (5) from both wrists' lines
/// (SpanLines), a chained one from the near wrist's line and the force
/// propagated from the contact just fixed; on convergence it becomes a U
/// point in the graph; it holds as the DLO wraps it; a jump beyond T_c1 or
/// the left span turning off it is a new contact (fix, i <- i + 1), and
/// within W of the first estimate of a leg a second contact or a drift is
/// the paper's two pegs at once (Algorithm 3, lines 6-7), left to the
/// caller through twoPegsPending().
class ContactTracker {
 public:
  /// What the caller is doing this tick (the tracker's tests differ by it).
  struct Mode {
    int leg = 1;                     ///< the search leg's direction: +1 forward, -1 backward.
    bool searching = false;          ///< a search leg (A) runs: two pegs may be reported.
    bool routing = false;            ///< Algorithm 3's route about p_i runs.
    bool two_pegs_allowed = false;   ///< the two-peg manoeuvre was not yet made on this leg.
  };

  ContactTracker(const ModelParams& model, const EstimatorParams& estimator, const PipelineParams& pipeline,
                 EstimatorKind kind);

  /// The DLO's length between the grippers [m] (0: unknown) and its EA [N]
  /// (0: inextensible): where a chained contact lies on the near line.
  void setDloLength(double length_m, double axial_stiffness_N) {
    dlo_length_m_ = length_m;
    dlo_axial_stiffness_N_ = axial_stiffness_N;
  }
  /// The DLO's diameter [m] (0: unknown): the contacted surface lies a
  /// radius from the centre line the lines meet at.
  void setDloDiameter(double diameter_m) { dlo_diameter_m_ = diameter_m; }

  /// One tick. Never throws.
  void step(const TickContext& ctx, const Mode& mode, ContactBook& book, MotionPort& port);
  /// A new contact record, active, met on `leg` (the "contact_detected" event).
  void begin(const TickContext& ctx, ContactBook& book, int leg);

  bool inContact() const { return in_contact_; }
  /// Both spans taut and both wrists' pulls within `within_rad` of the
  /// gripper line, in the board's plane: the DLO lies straight. Within
  /// contact_angle it is bent on nothing the contact test would see;
  /// within half of it the tracker counts it quiet (released), and
  /// WristDrift follows the drift.
  bool linedUp(const TickContext& ctx, double within_rad) const;
  bool linedUp(const TickContext& ctx) const { return linedUp(ctx, pipeline_.contact_angle_rad); }
  /// The DLO is taken as off every contact (a sweep reversed, the two-peg
  /// manoeuvre moved it).
  void leaveContact() {
    in_contact_ = false;
    watch_allowed_ = false;
  }
  /// The DLO lies on the contacts just fixed (the two-peg manoeuvre's
  /// recovery pose): the next search leg watches them for a new contact
  /// (watchKnown) until the DLO leaves them.
  void watchKnownContacts() { watch_allowed_ = true; }
  /// While on, no new contact before the DLO has left the ones it lies on
  /// (Algorithm 3, line 11; after a sweep reverses).
  void awaitRelease(bool on) { await_release_ = on; }
  /// Restarts the release count (the two-peg manoeuvre's hold still).
  void resetQuiet() { quiet_ticks_ = 0; }
  /// Two pegs at once were seen this leg: the caller makes the manoeuvre.
  bool twoPegsPending() const { return two_pegs_pending_; }
  void clearTwoPegs() { two_pegs_pending_ = false; }
  /// While routing a new contact was met: p_i is fixed, the next contact is
  /// estimated once back at the recovery pose.
  bool newContactWhileRouting() const { return new_contact_routing_; }
  /// The active record's estimate converged behind a gripper (the gate)
  /// since it was opened: in a two-peg hold, the DLO lies on two contacts.
  bool behindGripperSeen() const { return behind_seen_; }
  void clearNewContactWhileRouting() { new_contact_routing_ = false; }

  /// At a leg's end with no contact in hand but a chain (ours): a span whose
  /// wrist's line passes its chain's end by more than twice
  /// new_contact_angle (the watch's angle) and by more than T_c1 / 2 is bent by a contact the leg met while it held
  /// another (the tracker holds one record at a time). It is opened as a
  /// chained contact on that span, met off the known ones, for the probe;
  /// true when one was. Not when both spans are bent (no span to tell).
  bool openBentSpan(const TickContext& ctx, ContactBook& book, int leg);
  /// At a leg's end with no contact in hand but a chain, no span bent as
  /// far as openBentSpan's test (ours): a span whose wrist's line passes
  /// every known contact it could run to (its chain's end, each converged
  /// contact ahead of the gripper) by more than new_contact_angle and by
  /// more than T_c1 / 4 is turning off them, a contact met in the leg's last
  /// mm. The span whose line turned most, with that angle in *angle_rad;
  /// nullopt when neither (or for the one-sensor baseline). Changes nothing.
  std::optional<Arm> spanTurningOff(const TickContext& ctx, const ContactBook& book, double* angle_rad) const;
  /// The contact in hand, not converged, is a chained one on `near`'s span
  /// past the known point `end` the other span runs to (ours: a two-peg
  /// hold whose other span still lies on the post an earlier hold fixed);
  /// the probe looks for it on the near line nearest `hint`.
  /// Its filter starts over, estimated from the near lines (what the probe
  /// turns); false, with nothing changed, for the one-sensor baseline, an
  /// unknown DLO length, or no record in hand.
  bool chainActive(ContactBook& book, Arm near, const Eigen::Vector3d& end, const Eigen::Vector3d& hint);
  /// A chained contact is in hand and its estimate has not converged: the
  /// DLO lies on it and on the chain (what the probe acts on).
  bool chainedPending(const ContactBook& book) const;
  /// The span the pending chained contact bent, once the span test decided
  /// it (nullopt before).
  std::optional<Arm> pendingSpan(const ContactBook& book) const;
  /// Where the pending chained contact would lie were it on `span`: on that
  /// wrist's line this tick, nearest the record's probe hint if it has one,
  /// else where the DLO's length puts it past the chain's end on that span
  /// (lengthConstrainedPoint) or halfway to it; nullopt without a length or
  /// a point ahead of the gripper.
  std::optional<Eigen::Vector3d> chainedGuess(const TickContext& ctx, const ContactBook& book, Arm span) const;
  /// The probe's turn of `span` starts (ours, pipeline.probe_fresh_lines):
  /// the pending chained contact's lines on that span start over from this
  /// tick, and once the span test has chosen it so do the filter and its
  /// monitor. The lines from before pivoted about the chain's end as much as
  /// about the new contact; the turn's lines pivot about the contact alone.
  /// Nothing changes when no chained contact is pending, or without the
  /// near lines' crossing (the length's estimators).
  void restartNearLines(ContactBook& book, Arm span);
  /// The information the near lines on `span` hold so far on the pending
  /// contact (NearLineTriangulation::planarInformation; zero for a span the
  /// test ruled out).
  Eigen::Matrix2d nearInformation(const ContactBook& book, Arm span) const;

 private:
  /// Each wrist's pull off the gripper line in the board's plane (the
  /// right one's off R -> L, the left one's off L -> R) [rad].
  static std::pair<double, double> wristAngles(const TickContext& ctx);
  void estimate(const TickContext& ctx, const Mode& mode, ContactBook& book, MotionPort& port);
  void insertContactPoint(const TickContext& ctx, ContactBook& book, MotionPort& port, ContactRecord& rec);
  /// Which span a new contact bent, from the evidence of the motion (ours):
  /// true once decided (book.chain_side and book.last_fixed then name the
  /// span and the chain's end it is estimated from).
  bool sideDecided(const TickContext& ctx, const SpanLines& lines, ContactBook& book);
  void startSideTest();
  /// While the DLO lies on known contacts with no record in hand (after
  /// "the same contact again", or as the search resumes on the contacts
  /// the two-peg manoeuvre fixed): each wrist's line against the known
  /// contact it runs to; one turning off it is a new contact on that span,
  /// chained from the known ones (ours).
  void watchKnown(const TickContext& ctx, const Mode& mode, ContactBook& book);
  /// The filter and monitor start over on the active contact; a chained one
  /// also repeats the span test (`retest_span`).
  void estimateAgain(ContactBook& book, bool retest_span);
  /// The reach gate (ours): the shortest path of the DLO between the
  /// grippers through the chain and `p` is longer than the DLO can stretch
  /// to (false while its length is unknown).
  bool beyondReach(const TickContext& ctx, const ContactBook& book, const Eigen::Vector3d& p, double* path_m,
                   double* reach_m) const;
  /// The elastica's offset of this tick's near line of the chained contact
  /// (chainedLineShift, from tri_'s reference, which it sets once the lines
  /// have turned enough, moving the lines kept until then).
  Eigen::Vector3d nearLineShift(const Eigen::Vector3d& f_near, const Eigen::Vector3d& p_n, const Eigen::Vector3d& p_prev);


  ModelParams model_;
  EstimatorParams estimator_;
  PipelineParams pipeline_;
  EstimatorKind kind_;
  bool triangulate_;
  double dlo_length_m_ = 0.0;
  double dlo_axial_stiffness_N_ = 0.0;
  double dlo_diameter_m_ = 0.0;
  bool in_contact_ = false;
  bool await_release_ = false;
  int quiet_ticks_ = 0;
  long slack_ticks_ = 0;  // both wrists under half f_d in a row (a search leg)
  bool two_pegs_pending_ = false;
  bool new_contact_routing_ = false;
  // The mean of the first T_n accepted estimates of the contact: the two-peg
  // test within W measures the estimate's drift from it (not from the running
  // p_i, which follows half of a drift).
  Eigen::Vector3d window_ref_B_ = Eigen::Vector3d::Zero();
  int window_ref_n_ = 0;
  NearLineTriangulation tri_;
  // The side test: each wrist's line against the chain's end on its span,
  // smoothed, and its value once the smoothing settled (the baseline).
  // Each wrist's line angle to a point, smoothed over kSideSmoothing_s, and
  // its value once the smoothing settled (the baseline): the span test's
  // and the watch's measure of a line turning off a contact.
  struct LineTurns {
    int ticks = 0;
    double smooth_R = 0.0, smooth_L = 0.0;
    double base_R = 0.0, base_L = 0.0;
    /// This tick's angles [rad]: false while the smoothing settles, then
    /// true with each line's turn since the baseline in d_R, d_L [rad];
    /// dt_s: the control period (TickContext::period_s, never 0).
    bool step(double a_R, double a_L, double dt_s, double* d_R, double* d_L);
  };
  struct SideTest {
    bool pending = false;
    LineTurns turns;
    NearLineTriangulation tri_R, tri_L;  // each wrist's lines meanwhile (the probe's information)
    // Each wrist's lines since kPreTurn_s before its turn off the chain's
    // end first passed half the new-contact angle: the chosen span's carry
    // on in tri_.
    NearLineTriangulation since_R, since_L;
    bool off_R = false, off_L = false;
  };
  SideTest side_;
  /// The last lines of one wrist, kept for the span test (fixed capacity:
  /// the control tick never allocates).
  class RecentLines {
   public:
    static constexpr int kCapacity = 512;
    void clear() { count_ = next_ = 0; }
    void add(const Eigen::Vector3d& u, const Eigen::Vector3d& p);  // as NearLineTriangulation::add
    /// Adds the last `n` lines (at most those kept), oldest first.
    void addLast(int n, NearLineTriangulation& tri) const;

   private:
    std::array<Eigen::Vector3d, kCapacity> u_{}, p_{};
    int next_ = 0, count_ = 0;
  };
  RecentLines recent_R_, recent_L_;
  struct Watch {
    bool active = false;
    Eigen::Vector3d end_R = Eigen::Vector3d::Zero(), end_L = Eigen::Vector3d::Zero();
    LineTurns turns;
  };
  Watch watch_;
  bool watch_allowed_ = false;  // the DLO lies on known contacts with none in hand
  Eigen::Vector3d run_start_B_ = Eigen::Vector3d::Zero();  // the estimate at the monitor's first good step
  double run_start_s_ = 0.0;
  int reach_said_key_ = -1;  // the record the reach gate last spoke of (once per record)
  bool behind_seen_ = false;  // the gripper gate fired on the active record
};

}  // namespace capstan::engine
