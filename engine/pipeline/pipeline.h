#pragma once

#include "engine/estimation/contact_estimator.h"
#include "engine/estimation/convergence_monitor.h"
#include "engine/io/params.h"
#include "engine/model/dlo_graph.h"
#include "engine/primitives/primitive.h"

#include <Eigen/Core>

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace capstan::engine {

class Engine;

/// Something the pipeline noticed, time-stamped.
struct PipelineEvent {
  enum class Kind { kStarted, kContactDetected, kContactLost, kConverged, kNewContact, kTwoPegs, kFixed,
                    kClassified, kFixtureDetected, kRecovery, kDone, kFailed,
                    kHeld };  ///< kHeld: p_i holds as the DLO wraps it (EstimatorParams::hold_bend_rad)
  Kind kind = Kind::kStarted;
  double t_s = 0.0;
  int point_id = -1;       ///< the graph point it concerns, -1 none.
  std::string text;        ///< for a person.
};
std::string_view toString(PipelineEvent::Kind k);
/// The events that mark an estimate's course on a time plot (the console's
/// plots and the run PNGs): detected, converged, held, fixed, new contact,
/// two pegs, recovery, classified.
bool marksTheEstimate(PipelineEvent::Kind k);
/// A length in {B} [m] as mm rounded to 0.1, never -0.0: how positions are
/// shown (event texts, the console's table).
double roundedMm(double v_m);

/// Which estimator the pipeline runs for unilateral and bilateral contacts.
enum class EstimatorKind {
  /// eq. (5): both wrists' forces (the paper). A chained contact's
  /// propagated force points where the DLO's length puts the contact on the
  /// near wrist's line, and, once the near lines since it was detected have
  /// turned by 10 deg, at their crossing (ours, README "The pipeline").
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

/// One contact the pipeline estimated, with what the evaluation needs.
struct ContactRecord {
  int point_id = -1;                       ///< in the graph.
  FeatureClass cls = FeatureClass::kUnilateral;
  int bilateral_index = 0;                 ///< j for B points.
  int sweep_leg = 1;                       ///< +1: the side met moving forward (pushed back), -1: the other.
  Eigen::Vector3d estimate_B = Eigen::Vector3d::Zero();  ///< the latest p_hat [m].
  Eigen::Matrix3d covariance_m2 = Eigen::Matrix3d::Zero();
  bool converged = false;
  bool fixed = false;
  bool routed = false;                     ///< Algorithm 3's E, B, C made about it (motion: route).
  /// The DLO's bend at the contact at convergence, and whether p_i now holds
  /// because it bends more (EstimatorParams::hold_bend_rad) [rad].
  double bend_at_convergence_rad = 0.0;
  bool held = false;
  int hold_ticks = 0;                      ///< consecutive ticks past the hold bend.
  /// The sum and count of the estimates from convergence until p_i holds
  /// (it holds at their mean).
  Eigen::Vector3d converged_sum_B = Eigen::Vector3d::Zero();
  long converged_samples = 0;
  double detected_s = -1.0, converged_s = -1.0, fixed_s = -1.0;
  // Ground-truth association (sim only): the element nearest at convergence.
  int truth_index = -1;
  /// Sum of |p_hat - p_true| per axis, converged..fixed, p_true the running
  /// mean of the contacted point over every tick it was touched so far.
  Eigen::Vector3d error_sum_m = Eigen::Vector3d::Zero();
  long error_samples = 0;
  /// Converged..fixed: p_hat at every tick, and the sum of the contacted
  /// point over the ticks it was touched (the scored window's own truth).
  std::vector<Eigen::Vector3d> scored_estimates_B;
  Eigen::Vector3d window_truth_sum_m = Eigen::Vector3d::Zero();
  long window_truth_samples = 0;
  /// Mean |p_hat - p_true| per axis over the scored window, p_true the mean
  /// of the contacted point over that same window (the evaluation's metric,
  /// README "The pipeline"); -1 without samples.
  Eigen::Vector3d windowMeanAbsErrorM() const;
  /// The same with p_true the running mean at each tick; -1 without samples.
  Eigen::Vector3d runningMeanAbsErrorM() const;
};

/// The Section VI pipeline (Algorithms 1 to 3) on the engine tick: start with
/// A; check for a fixture with B; for a fixture run Algorithm 1 (D
/// counterclockwise then clockwise up to theta_max, the alpha_max check on the
/// follower span) with estimator (3); otherwise lower to peg height and search
/// back and forth with A, estimating each contact with estimator (5),
/// accepting it on convergence, fixing it on a new contact (T_c1) with the
/// force propagated along the DLO, and classifying by the legs it was met on
/// (forward and backward: bilateral; one: unilateral). Two pegs met at once
/// (a jump beyond T_c2, or a second contact, within W of the first estimate
/// of a leg) stop the search for Algorithm 3's manoeuvre: R circles p_i
/// forwards and L backwards by theta_d (C), the peg left is estimated, then
/// the mirror for the other, and back to the recovery pose where the search
/// goes on. With pipeline.motion: route, a converged contact is routed as
/// Algorithm 3 does (E and B towards p_i, C around it up to theta_max, back
/// to the recovery pose, on a new contact with p_i fixed). README "The
/// pipeline" says where we read the paper and what we leave out.
class Pipeline {
 public:
  Pipeline(const Params& params, EstimatorKind estimator = EstimatorKind::kTwoSensor);

  /// The DLO's length between the grippers [m] (0: unknown): lets the force
  /// be propagated along it past a fixed contact (see the .cpp).
  void setDloLength(double length_m, double axial_stiffness_N = 0.0) {
    dlo_length_m_ = length_m;
    dlo_axial_stiffness_N_ = axial_stiffness_N;
  }
  /// Free DLO hanging beyond each grasp [m] (its weight in eq. (1)).
  void setHanging(double right_m, double left_m) {
    hanging_right_m_ = right_m;
    hanging_left_m_ = left_m;
  }
  /// One tick: may start a primitive on the engine. Never throws.
  void step(const TickContext& ctx, const GroundTruth* truth, Engine& engine);

  bool done() const { return state_ == State::kDone || state_ == State::kFailed; }
  bool failed() const { return state_ == State::kFailed; }
  std::string stateName() const;
  const std::vector<PipelineEvent>& events() const { return events_; }
  const std::vector<ContactRecord>& contacts() const { return contacts_; }
  /// The contact being estimated, or nullptr.
  const ContactRecord* active() const { return active_ >= 0 ? &contacts_[active_] : nullptr; }
  const ContactEstimator& estimator() const { return est_; }
  const ConvergenceMonitor& monitor() const { return mon_; }
  /// Events since the last call (for logs and the console).
  std::vector<PipelineEvent> takeNewEvents();

 private:
  enum class State { kIdle, kTension, kFixtureCheckLeft, kFixtureCheckRight, kLower, kSweep, kTwoPegs, kRoute,
                     kCircleCcw, kCircleCw, kDone, kFailed };
  /// Algorithm 3 about a converged p_i (motion: route): the leader aligns
  /// with it (E), moves towards it (B), circles it up to theta_max (C), and
  /// circles back to the recovery pose.
  enum class RoutePhase { kAlign, kApproach, kCircle, kReturn };
  /// One step of the two-peg manoeuvre: an arm circling p_i (C) by a
  /// multiple of theta_d, forwards (+x_B) when positive; or, with no arm,
  /// estimating the one peg the DLO is left on.
  struct TwoPegStep {
    std::optional<Arm> arm;  // nullopt: estimate
    double turns = 0.0;      // signed multiple of theta_d, + forwards
  };

  void enter(State s, const TickContext& ctx, Engine& engine);
  void event(PipelineEvent::Kind k, double t, int id, std::string text);
  void fail(const TickContext& ctx, const std::string& why);
  void stepSweep(const TickContext& ctx, const GroundTruth* truth, Engine& engine);
  void stepContact(const TickContext& ctx, const GroundTruth* truth, Engine& engine);
  void stepTwoPegs(const TickContext& ctx, const GroundTruth* truth, Engine& engine);
  void startTwoPegs(const TickContext& ctx, Engine& engine);
  void startTwoPegStep(const TickContext& ctx, Engine& engine);
  void startRoute(const TickContext& ctx, Engine& engine);
  void startRoutePhase(RoutePhase phase, const TickContext& ctx, Engine& engine);
  void stepRoute(const TickContext& ctx, const GroundTruth* truth, Engine& engine);
  /// Back at the recovery pose: the search goes on (with the next contact
  /// when C met one).
  void endRoute(const TickContext& ctx, Engine& engine);
  void insertContactPoint(const TickContext& ctx, Engine& engine, ContactRecord& rec);
  void startSweepLeg(const TickContext& ctx, Engine& engine);
  void stepFixture(const TickContext& ctx, const GroundTruth* truth, Engine& engine);
  void startContact(const TickContext& ctx, Engine& engine, int leg);
  void fixActive(const TickContext& ctx, Engine& engine, const char* why);
  void classify(const TickContext& ctx, Engine& engine);
  void trackError(const TickContext& ctx, const GroundTruth* truth);
  bool primitiveEnded(Engine& engine) const;
  /// p_i of the active contact as the pipeline fixes it and routes about
  /// it: the monitor's accepted estimate, or the held one
  /// (EstimatorParams::hold_bend_rad). The new-contact and two-peg tests keep
  /// the monitor's: they ask whether the lines still pass where they did.
  Eigen::Vector3d pointOf(const ContactRecord& rec) const;
  /// A wrist's force past kTurnBackFraction of the tension limit while a
  /// primitive runs: a search leg turns back, C circles back (ours).
  bool nearTensionLimit(const TickContext& ctx, Engine& engine) const;

  Params params_;
  EstimatorKind kind_;
  State state_ = State::kIdle;
  double state_t0_ = 0.0;
  ContactEstimator est_;
  ConvergenceMonitor mon_;
  std::vector<ContactRecord> contacts_;
  int active_ = -1;                 // index into contacts_
  std::optional<Eigen::Vector3d> last_fixed_;  // p_{i-1} once a contact is fixed
  std::vector<PipelineEvent> events_;
  size_t events_taken_ = 0;
  double dlo_length_m_ = 0.0;
  double dlo_axial_stiffness_N_ = 0.0;  // EA; 0: inextensible
  double hanging_right_m_ = 0.0, hanging_left_m_ = 0.0;
  bool in_contact_ = false;
  bool await_release_ = false;
  int quiet_ticks_ = 0;
  int leg_ = 1;
  // The search of Algorithm 2 as three legs of A along x_B about its start:
  // forward to +d, back to -d, forward to the start (so it can be resumed
  // after the two-peg manoeuvre).
  int sweep_index_ = 0;                   // 0, 1, 2
  double sweep_origin_x_m_ = 0.0;         // x of the absolute TCP pose at the start [m]
  bool two_pegs_pending_ = false;         // the monitor reported a jump > T_c2 within W
  // The two-peg manoeuvre (Algorithm 3, lines 6-11).
  Eigen::Vector3d pivot_B_ = Eigen::Vector3d::Zero();  // p_i the arms circle [m]
  std::vector<TwoPegStep> two_peg_steps_;
  size_t two_peg_step_ = 0;
  int two_pegs_done_leg_ = 0;
  Arm chain_side_ = Arm::kLeft;           // the span a new contact after p_i bent
  // Algorithm 3's motion about p_i (motion: route).
  RoutePhase route_phase_ = RoutePhase::kAlign;
  Arm route_leader_ = Arm::kLeft;
  Eigen::Vector3d route_pivot_B_ = Eigen::Vector3d::Zero();   // p_i circled [m]
  Eigen::Vector3d route_start_B_ = Eigen::Vector3d::Zero();   // the leader where C began: the recovery pose [m]
  bool route_new_contact_ = false;        // C met the next contact: p_i fixed, the next one estimated after
  int route_leg_ = 1;                     // the sweep_leg of the contact routed
  // The mean of the first T_n accepted estimates of the contact: the two-peg
  // test within W measures the estimate's drift from it (not from the running
  // p_i, which follows half of a drift).
  Eigen::Vector3d window_ref_B_ = Eigen::Vector3d::Zero();
  int window_ref_n_ = 0;             // the leg the manoeuvre was last made on (one per leg)
  // kTwoSensor: a chained contact's near lines of eq. (4) since
  // it was detected, as least-squares normal equations (sum of G(f)/|f|^2 and
  // of G(f)/|f|^2 p_n); their crossing is where the propagated force points.
  bool triangulate_ = false;
  Eigen::Matrix3d tri_A_ = Eigen::Matrix3d::Zero();
  Eigen::Vector3d tri_b_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d tri_u0_ = Eigen::Vector3d::Zero();
  int tri_n_ = 0;
  double tri_spread_rad_ = 0.0;  // the widest angle of a near line from the first
  // Fixture branch.
  Arm leader_ = Arm::kLeft;
  Eigen::Vector3d center_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d f_prev_ = Eigen::Vector3d::Zero();
  int fixture_id_ = -1;
};

}  // namespace capstan::engine
