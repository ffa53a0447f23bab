#include "engine/pipeline/fixture_behaviour.h"

#include "engine/model/dlo_graph.h"
#include "engine/model/slack_span.h"
#include "engine/model/tool_compensation.h"
#include "engine/pipeline/contact_geometry.h"
#include "engine/primitives/circle_fixture.h"
#include "engine/primitives/single_arm_move.h"

#include <cstdio>

namespace capstan::engine {
namespace {
// B's speed while it checks for a fixture [m/s] (ours: slow enough that the
// follower keeps the span taut). The two checks take 30 s of a run's 150 s.
// At 0.04 m/s (tried at stops 29 and 30) the generated fixture cells were
// all still found and runs passed as often on seeds 1, 4 and 5 (231
// against 232 of 312) in 12 to 14 s less, but configuration 4, told the
// world exactly in the ideal world, took its fixture for one beyond the
// wrong gripper (eq. (1)'s pull at the detection pointed the other way)
// and never estimated it (docs/method.md, the fixture branch).
constexpr double kCheckSpeed_m_s = 0.02;
// The slack end's re-zeroing is solved this many times, each at the
// estimate the last one moved (the first at the estimate as it converged).
constexpr int kSlackTareIterations = 3;
// An end whose chord at the tare was longer than this share of its length
// hung nearly taut: its pull is mostly its unknown tension, not its weight,
// and the catenary's a grows without bound there. Left as re-zeroed.
constexpr double kSlackChordShare = 0.95;

// Where the lines along the forces f_k through p_k cross, least squares,
// with `delta_B` taken off each force as the leader's re-zeroing rotated
// with its TCP from the tare (R_BT(k) R_BT(tare)^T). The lines weigh alike
// (eq. (3) weighs them by |f|^4, the fixture span's pull is held at f_d).
template <class Samples>
std::optional<Eigen::Vector3d> linesCrossing(const Samples& samples, const Eigen::Matrix3d& R_TB_tare,
                                             const Eigen::Vector3d& delta_B) {
  LineCrossing lines;
  for (const auto& s : samples) {
    const Eigen::Vector3d f = s.f_B - s.R_BT * (R_TB_tare * delta_B);
    if (f.norm() > 1e-9) lines.add(f.normalized(), s.p_B);
  }
  if (lines.lines() < 3) return std::nullopt;
  return lines.crossing();
}
}  // namespace

void FixtureBehaviour::start(const TickContext& ctx, MotionPort& port) { enter(Phase::kCheckLeft, ctx, port); }

std::string FixtureBehaviour::stateName() const {
  switch (phase_) {
    case Phase::kCheckLeft: return "fixture check, left arm (B)";
    case Phase::kCheckRight: return "fixture check, right arm (B)";
    case Phase::kCircleCcw: return "circle the fixture counterclockwise (D)";
    case Phase::kCircleCw: return "circle the fixture clockwise (D)";
  }
  return "?";
}

void FixtureBehaviour::enter(Phase phase, const TickContext& ctx, MotionPort& port) {
  phase_ = phase;
  phase_t0_ = ctx.t_s;
  const PipelineParams& pp = pipeline_;
  switch (phase) {
    case Phase::kCheckLeft:
    case Phase::kCheckRight: {
      SingleArmMoveParams b;
      b.mover = phase == Phase::kCheckLeft ? Arm::kLeft : Arm::kRight;
      // The mover moves away from the holder, which follows it (B keeps the
      // span between them): both move away from whatever lies beyond the
      // holder, so a fixture there pulls; back, and no drift is left.
      const Eigen::Vector3d away = ctx.pose(b.mover).translation() -
                                   ctx.pose(b.mover == Arm::kLeft ? Arm::kRight : Arm::kLeft).translation();
      b.direction_B = away.normalized();
      b.distance_m = pp.fixture_check_m;
      b.speed_m_s = kCheckSpeed_m_s;
      b.back_and_forth = 1;
      b.tension_N = pp.tension_N;
      b.extra_force_threshold_N = pp.extra_force_N;
      port.run(std::make_unique<SingleArmMove>(b));
      break;
    }
    case Phase::kCircleCcw:
    case Phase::kCircleCw: {
      CircleFixtureParams d;
      d.leader = leader_;
      d.center_B = center_;
      d.angular_speed_rad_s = pp.circle_speed_rad_s;
      d.tension_leader_N = d.tension_follower_N = pp.tension_N;
      d.angle_rad = phase == Phase::kCircleCcw ? pp.theta_max_rad : -2.0 * pp.theta_max_rad;
      port.run(std::make_unique<CircleFixture>(d));
      break;
    }
  }
}

FixtureBehaviour::Result FixtureBehaviour::step(const TickContext& ctx, ContactBook& book, MotionPort& port) {
  if (phase_ == Phase::kCircleCcw || phase_ == Phase::kCircleCw) return stepCircle(ctx, book, port);
  const auto* b = dynamic_cast<const SingleArmMove*>(port.active());
  if (b && b->extraForceDetected()) {
    const Eigen::Vector3d f_fix = ctx.force(Arm::kLeft) + ctx.force(Arm::kRight);  // eq. (1)
    // The fixture lies beyond the gripper its pull points past.
    leader_ = f_fix.dot(ctx.X_L.translation() - ctx.X_R.translation()) > 0.0 ? Arm::kLeft : Arm::kRight;
    center_ = ctx.pose(leader_).translation() + f_fix.normalized() * pipeline_.fixture_guess_m;
    FeaturePoint f;
    f.cls = FeatureClass::kFullyConstrained;
    f.p_B = center_;
    f.surface_B = center_;
    fixture_id_ = leader_ == Arm::kLeft ? port.graph().append(f) : port.graph().prepend(f);
    ContactRecord rec;
    rec.point_id = fixture_id_;
    rec.cls = FeatureClass::kFullyConstrained;
    rec.detected_s = ctx.t_s;
    book.open(rec);
    f_prev_ = ctx.force(leader_ == Arm::kLeft ? Arm::kRight : Arm::kLeft);
    book.events.push(PipelineEvent::Kind::kFixtureDetected, ctx.t_s, fixture_id_,
                     std::string("extra force beyond the ") + (leader_ == Arm::kLeft ? "left" : "right") + " gripper");
    book.events.push(PipelineEvent::Kind::kClassified, ctx.t_s, fixture_id_, "F (fully constrained)");
    port.abort("fixture found");
    samples_.clear();
    enter(Phase::kCircleCcw, ctx, port);
  } else if (primitiveEnded(port)) {
    if (phase_ == Phase::kCheckRight) return Result::kNoFixture;
    enter(Phase::kCheckRight, ctx, port);
  }
  return Result::kRunning;
}

FixtureBehaviour::Result FixtureBehaviour::stepCircle(const TickContext& ctx, ContactBook& book, MotionPort& port) {
  // Done already (the record is closed): a caller stepping on gets kDone,
  // not a read past the book (the slack test ticked on after both circles
  // ended and read contacts[-1]).
  if (book.active < 0) return Result::kDone;
  const Arm follower = leader_ == Arm::kLeft ? Arm::kRight : Arm::kLeft;
  ContactRecord& rec = book.contacts[book.active];
  // eq. (1) with both sensors, span by span: what the gripper-gripper span
  // and the follower's hanging part pull on the grippers is their weight plus
  // the follower's force, so the fixture span's pull on the leader is
  // f_leader + f_follower - W_hanging - W_between. The estimator wants the
  // line through the leader along the fixture span's chord, which takes half
  // of that span's weight back out: the tension at its ends tilts down by it.
  const double rho_g = model_.weightPerLength_N_per_m();
  const double hang = hangingBeyond(follower);
  const double d_fix = rec.converged ? (rec.estimate_B - ctx.pose(leader_).translation()).norm()
                                     : pipeline_.fixture_guess_m;
  const Eigen::Vector3d f_fix = ctx.force(leader_) + ctx.force(follower) +
                                Eigen::Vector3d(0.0, 0.0, rho_g * (hang + dlo_length_m_ + 0.5 * d_fix));
  // The line from where the DLO's straight part passes the leader's TCP:
  // the fingers hold it along their axis, the gripper line at the
  // re-zeroing turned with the TCP since, pointing out towards the fixture.
  // The bend in the vertical plane through the pull only
  // (verticalFingerBendShift): the whole 3D bend moved y the wrong way
  // (configurations 4 and 5: y 1.8 and 3.0 mm to 2.1 and 3.8), as the
  // board-plane bend did on eq. (5)'s lines (docs/method.md "The
  // fixture's line leaves the fingers' bend").
  Eigen::Vector3d p_lead = ctx.pose(leader_).translation();
  if (pipeline_.fixture_finger_bend && tare_) {
    p_lead += verticalFingerBendShift(model_.bending_stiffness_Nm2, f_fix,
                                      tare_->fingersAxisOut(leader_, ctx.pose(leader_).linear()));
  }
  if (book.est.updateOneForce(f_fix, p_lead)) {  // eq. (3)
    if (!rec.converged && pipeline_.fixture_slack_tare && tare_ && samples_.size() < kMaxSamples) {
      samples_.push_back({f_fix, p_lead, ctx.pose(leader_).linear()});  // within the capacity reserved
    }
    rec.estimate_B = book.est.estimate();
    rec.covariance_m2 = book.est.covariance();
    const EstimateEvent ev = book.mon.step(ctx.t_s, book.est.estimate(), book.est.covariance(),
                                           ctx.X_L.translation(), ctx.X_R.translation());
    if (ev == EstimateEvent::kConverged && !rec.converged) {
      rec.converged = true;
      rec.converged_s = ctx.t_s;
      book.events.push(PipelineEvent::Kind::kConverged, ctx.t_s, rec.point_id,
                       "fixture converged at " + mmText(rec.estimate_B));
      correctSlackTare(ctx, book, port, rec);
    }
    if (rec.converged && book.mon.converged()) {
      if (FeaturePoint* fp = port.graph().find(fixture_id_)) {
        fp->p_B = rec.estimate_B;
        fp->surface_B = rec.estimate_B;
        fp->covariance_m2 = rec.covariance_m2;
        fp->converged = true;
      }
    }
  }
  book.publishConvergedEstimate();
  // Algorithm 1, line 8: the follower span's force turning by alpha_max
  // between ticks means it went slack. We compare the force low-passed over
  // fixture_filter_s (so 10 mN of sensor noise does not turn it by a
  // degree), and also call a span slack whose tension falls below a third of
  // f_d; both only after fixture_settle_s of D.
  const Eigen::Vector3d f_follow = ctx.force(follower);
  const Eigen::Vector3d f_lp = f_prev_ + (ctx.dt_s / pipeline_.fixture_filter_s) * (f_follow - f_prev_);
  const bool settled = ctx.t_s - phase_t0_ > pipeline_.fixture_settle_s;
  const bool slack = settled && (angleBetween(f_prev_, f_lp) >= pipeline_.alpha_max_rad ||
                                 f_lp.norm() < pipeline_.tension_N / 3.0);
  f_prev_ = f_lp;
  if (slack && port.active() && port.active()->running()) {
    port.abort("follower span slack");
    book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, fixture_id_,
                     "follower span slack (alpha_max): next direction");
  }
  if (!primitiveEnded(port)) return Result::kRunning;
  if (phase_ == Phase::kCircleCcw) {
    // Circle the estimate from now on; converged or not it is nearer than
    // fixture_guess_m, and circling the guess back clockwise stretches the
    // fixture span to the tension limit when the fixture is nearer (ours;
    // configuration 4, seeds 4 and 5).
    if (rec.converged || book.est.steps() > 0) center_ = rec.estimate_B;
    enter(Phase::kCircleCw, ctx, port);
    return Result::kRunning;
  }
  // Done: fix the fixture where the estimate is.
  if (rec.converged) {
    rec.fixed = true;
    rec.fixed_s = ctx.t_s;
    if (FeaturePoint* fp = port.graph().find(fixture_id_)) {
      fp->p_B = rec.estimate_B;
      fp->surface_B = rec.estimate_B;
      fp->fixed = true;
    }
    book.events.push(PipelineEvent::Kind::kFixed, ctx.t_s, fixture_id_, "fixture fixed at " + mmText(rec.estimate_B));
  } else {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "the fixture's estimate did not converge in both directions (largest eigenvalue %.1f mm^2): left "
                  "unestimated",
                  1e6 * book.est.eigenvalues().maxCoeff());
    book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, fixture_id_, buf);
  }
  book.active = -1;
  return Result::kDone;
}

void FixtureBehaviour::correctSlackTare(const TickContext& ctx, ContactBook& book, MotionPort& port,
                                        ContactRecord& rec) const {
  const std::optional<SlackTare> st = slackTare(rec.estimate_B);  // empty without a tare
  if (!st) return;
  // The scale of the slack end's error is its weight: the tare took all of
  // it, the fixture carries part (and, above the grasp, pulls the end up and
  // sideways, by about as much again at most while the end is slack). A
  // line at the fixture's distance D tilts by that over the tension, and its
  // crossing moves by about D W_end / T (configurations 4 and 5: moves of 3
  // to 6 mm against about 11). A larger move is the lines' crossing ill
  // conditioned, not the slack end: left as re-zeroed, said. (Stops 44 to 48
  // bounded it at a fixed 10 mm, which withheld a 13 mm move of a fixture 9
  // cm above the grippers whose bound is 15; generator seed 29, cell 14.)
  const double hang = hangingBeyond(leader_);
  const double reach_m = (rec.estimate_B - tare_->pose(leader_).translation()).norm();
  const double move_max_m = reach_m * model_.weightPerLength_N_per_m() * hang / pipeline_.tension_N;
  if ((st->estimate_B - rec.estimate_B).norm() > move_max_m) {
    char buf[224];
    std::snprintf(buf, sizeof buf,
                  "the slack end's re-zeroing would move the fixture's estimate %.0f mm (over the %.0f its whole "
                  "weight could): left as it is",
                  1e3 * (st->estimate_B - rec.estimate_B).norm(), 1e3 * move_max_m);
    book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, fixture_id_, buf);
    return;
  }
  // From the next tick the leader's wrist reads the fixture span's pull
  // without the slack end's error; what eq. (3) integrated with it moves
  // as the lines' crossing moves.
  const Eigen::Matrix3d& R_tare = tare_->pose(leader_).linear();
  port.tare(leader_, ctx.pose(leader_).linear() * R_tare.transpose() * st->rezero_tare_B, Eigen::Vector3d::Zero());
  const Eigen::Vector3d moved = st->estimate_B - rec.estimate_B;
  book.est.translate(moved);
  book.mon.translate(moved);
  rec.estimate_B = book.est.estimate();
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "the end beyond the %s gripper hung slack to the fixture as the wrists were re-zeroed: that wrist "
                "re-zeroed again by [%.3f %.3f %.3f] N, the estimate moved [%.1f %.1f %.1f] mm",
                leader_ == Arm::kLeft ? "left" : "right", st->rezero_tare_B.x(), st->rezero_tare_B.y(),
                st->rezero_tare_B.z(), 1e3 * moved.x(), 1e3 * moved.y(), 1e3 * moved.z());
  book.events.push(PipelineEvent::Kind::kTared, ctx.t_s, fixture_id_, buf);
}

std::optional<FixtureBehaviour::SlackTare> FixtureBehaviour::slackTare(const Eigen::Vector3d& estimate_B) const {
  const double hang = hangingBeyond(leader_);
  if (!pipeline_.fixture_slack_tare || !tare_ || !(hang > 0.0) || samples_.size() < 3) return std::nullopt;
  const Eigen::Isometry3d& X_tare = tare_->pose(leader_);
  const Eigen::Matrix3d R_TB_tare = X_tare.linear().transpose();
  const double rho_g = model_.weightPerLength_N_per_m();
  const std::optional<Eigen::Vector3d> as_estimated = linesCrossing(samples_, R_TB_tare, Eigen::Vector3d::Zero());
  if (!as_estimated) return std::nullopt;
  // The tare took the end for a free one, all its weight straight down on
  // the gripper; it hung to the fixture (slackSpanPull). What it took off
  // across the line was that much off: the difference is taken off too.
  SlackTare st{estimate_B, Eigen::Vector3d::Zero()};
  for (int k = 0; k < kSlackTareIterations; ++k) {
    const bool nearly_taut = (st.estimate_B - X_tare.translation()).norm() > kSlackChordShare * hang;
    const std::optional<Eigen::Vector3d> pull =
        nearly_taut ? std::nullopt : slackSpanPull(X_tare.translation(), st.estimate_B, hang, rho_g);
    if (!pull) return k == 0 ? std::nullopt : std::optional<SlackTare>(st);
    const Eigen::Vector3d delta = tare_->missedOff(leader_, *pull);
    const std::optional<Eigen::Vector3d> corrected = linesCrossing(samples_, R_TB_tare, delta);
    if (!corrected) return k == 0 ? std::nullopt : std::optional<SlackTare>(st);
    st = {estimate_B + (*corrected - *as_estimated), delta};
  }
  return st;
}

}  // namespace capstan::engine
