// Algorithm 2's contact step: detection, eq. (5) and the chained update,
// the monitor's acceptance with its three refusals (on the contact just
// fixed, creeping, beyond the cable's reach), the hold, the new-contact and
// two-peg tests and the span test share the record, the filter and the
// lines of one tick; split, each part would take most of the others' state
// as arguments. What the tracker does against the contacts it already
// knows (the watch, the leg's-end check of the spans, the probe's queries)
// is in contact_tracker_known.cpp.
#include "engine/pipeline/contact_tracker.h"

#include "engine/model/dlo_graph.h"
#include "engine/model/frames.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace capstan::engine {
namespace {
constexpr double kPi = std::numbers::pi;

// The side test's smoothing of each wrist's line angle [s]: 0.4 deg of
// noise a tick at 2 N and 0.03 N (the noisiest sensor the benchmark draws)
// falls under 0.1 deg, a fifteenth of the angle it decides at.
constexpr double kSideSmoothing_s = 0.2;
// The span test keeps the lines of this long before a span's turn off the
// chain's end showed (configuration 1's peg 2, seed 4: the DLO met it 0.5 s
// before it was detected, and the smoothed turn passed half the new-contact
// angle about 0.5 s after that).
constexpr double kPreTurn_s = 1.0;
}  // namespace

ContactTracker::ContactTracker(const ModelParams& model, const EstimatorParams& estimator,
                               const PipelineParams& pipeline, EstimatorKind kind)
    : model_(model),
      estimator_(estimator),
      pipeline_(pipeline),
      kind_(kind == EstimatorKind::kTwoSensorLength ? EstimatorKind::kTwoSensor : kind),
      // The crossing of the near lines needs them to pivot about the new
      // contact, as the search's A makes them; routing's C wraps the DLO round
      // it and they pass beside it (configuration 1's peg 2: 7.1 16.4 mm with
      // the crossing, 2.4 3.2 with the length; docs/measurements.md).
      triangulate_(kind == EstimatorKind::kTwoSensor && pipeline.motion == PipelineParams::Motion::kSearch) {}

void ContactTracker::begin(const TickContext& ctx, ContactBook& book, int leg) {
  ContactRecord rec;
  rec.sweep_leg = leg;
  rec.detected_s = ctx.t_s;
  book.open(rec);
  window_ref_n_ = 0;
  tri_.reset();
  side_.pending = false;
  behind_seen_ = false;
  book.events.push(PipelineEvent::Kind::kContactDetected, ctx.t_s, -1,
                   std::string("contact while moving ") + (leg > 0 ? "forward" : "backward"));
}

void ContactTracker::step(const TickContext& ctx, const Mode& mode, ContactBook& book, MotionPort& port) {
  // In the board's plane (ours): the posts bend the DLO about vertical axes,
  // and the weight a wrist holds (half the span, the end hanging beyond the
  // grasp) tilts its pull down by 3 deg and more on a heavy cable with a
  // long end, which in 3D kept both wrists from ever lining up within half
  // the contact angle again: no release, so no contact after the first leg.
  const auto [a_R, a_L] = wristAngles(ctx);
  const bool taut = bothTaut(ctx.f_R_B, ctx.f_L_B, pipeline_.tension_N);
  const double on = pipeline_.contact_angle_rad;
  // Which way the contact pushes the DLO: against the net pull of the grippers.
  const Eigen::Vector3d pull = ctx.f_R_B + ctx.f_L_B;
  const int side = pull.x() > 0.0 ? +1 : -1;  // -1: pushed back (-x), met moving forward
  const bool contact = taut && (a_R > on || a_L > on);
  // Released only when both wrists line up again (within half the contact
  // angle) for a while, not on a dip of tension.
  quiet_ticks_ = taut && a_R < 0.5 * on && a_L < 0.5 * on ? quiet_ticks_ + 1 : 0;
  // Ours (stop 35): a DLO hanging slack through a search leg has left its
  // contacts as surely as one lined up again. When a leg turned back at the
  // tension limit with the DLO wrapped round a hook's post and a peg, the
  // unwrapping gave back more length than the force loop took up: the DLO
  // hung slack for 17 s, met the slot's other post meanwhile and came taut
  // bent on it. It never lined up, so the contacts were never released, and
  // the post was never detected (mixed cell 0 of generator seed 1: a missed
  // post and a hook classified U). pipeline.slack_release_s (1 s) is five
  // times the release count (release_ticks, 0.2 s); on the 112 tuning runs
  // (generator seeds 1 and 4) it fired in 3, and mixed cell 0 passes now
  // (the others kept their outcome). Not swept.
  slack_ticks_ = mode.searching && bothSlack(ctx.f_R_B, ctx.f_L_B, pipeline_.tension_N) ? slack_ticks_ + 1 : 0;
  const bool slack_release = pipeline_.slack_release_s > 0.0 && slack_ticks_ == ctx.ticksIn(pipeline_.slack_release_s) &&
                             (in_contact_ || await_release_);
  if (slack_release) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "the DLO hung slack for %.1f s: it left its contacts (released as if lined up again)",
                  pipeline_.slack_release_s);
    book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, -1, buf);
  }
  const bool released = quiet_ticks_ > pipeline_.release_ticks || slack_release;
  if (released) watch_allowed_ = false;
  if (await_release_ && released) await_release_ = false;
  if (!in_contact_ && contact && !await_release_) {
    in_contact_ = true;
    begin(ctx, book, mode.leg);
    book.contacts[book.active].estimate_B.setZero();
    book.contacts[book.active].sweep_leg = -side;  // the leg this side of a slot is met on
  } else if (in_contact_ && released) {
    in_contact_ = false;
    book.events.push(PipelineEvent::Kind::kContactLost, ctx.t_s, -1, "the DLO left the contact");
    if (book.active >= 0 && !book.contacts[book.active].converged) book.dropActive(ctx, "the DLO left it");
    book.fixActive(ctx, port, "contact released");
    book.endChain();
  }
  if (mode.searching && book.active < 0 && watch_allowed_ && (in_contact_ || await_release_) && taut &&
      kind_ != EstimatorKind::kOneSensor) {
    watchKnown(ctx, mode, book);
  } else {
    watch_.active = false;
  }
  // While both wrists line up again (the cable left the contact, or is
  // about to) their lines say nothing of it: no update then, or the filter
  // slides onto the gripper line and its jump reads as a new contact.
  // Ours (stop 45, pipeline.estimate_when_taut): nor while a span hangs
  // slack, its wrist pulling under half f_d (bothTaut; the one-sensor
  // baseline's left wrist alone): its line then says where the DLO sags,
  // not where it bends, and each such tick counts towards T_n. A probe turn
  // carried the left gripper to the end of its reach, C's radial row could
  // not pull it out, and the pull stayed under half f_d for 6.7 s (down to
  // 0.06 N): the estimate converged 90 mm off any peg, an extra point
  // (pegs cell 27 of generator seed 23).
  if (in_contact_ && book.active >= 0) {
    const bool lines_taut =
        !pipeline_.estimate_when_taut ||
        (kind_ == EstimatorKind::kOneSensor ? ctx.f_L_B.norm() > 0.5 * pipeline_.tension_N : taut);
    if (quiet_ticks_ == 0 && lines_taut) estimate(ctx, mode, book, port);
    book.publishConvergedEstimate();
  }
}

std::pair<double, double> ContactTracker::wristAngles(const TickContext& ctx) {
  const Eigen::Vector3d u = (ctx.X_L.translation() - ctx.X_R.translation()).normalized();
  return {planarAngle(ctx.f_R_B, u), planarAngle(ctx.f_L_B, -u)};
}

bool ContactTracker::linedUp(const TickContext& ctx, double within_rad) const {
  const auto [a_R, a_L] = wristAngles(ctx);
  return bothTaut(ctx.f_R_B, ctx.f_L_B, pipeline_.tension_N) && a_R < within_rad && a_L < within_rad;
}

void ContactTracker::estimateAgain(ContactBook& book, bool retest_span) {
  book.est.reset();
  book.mon.reset();
  if (!retest_span) return;
  // The lines this contact gave so far carry on if its span is chosen again.
  // The span test adds its lines unmoved: they are kept, and moved by the
  // elastica's offset from a new reference once the span is chosen
  // (nearLineShift); the estimate that was dropped placed the old one.
  tri_.clearReference();
  startSideTest();
  const bool right = book.chain_side == Arm::kRight;
  (right ? side_.tri_R : side_.tri_L) = tri_;
  (right ? side_.since_R : side_.since_L) = tri_;
  (right ? side_.off_R : side_.off_L) = true;
}

void ContactTracker::restartNearLines(ContactBook& book, Arm span) {
  // Only the near lines' crossing is restarted: without it (--estimator
  // two-sensor-length, --motion route) the filter runs on the force
  // propagated from the chain's end, which the lines before did not bias.
  if (!triangulate_ || !chainedPending(book)) return;
  if (side_.pending) {
    // The span test goes on (its own lines, side_.tri_R / tri_L, are the
    // probe's plan); the lines kept for the triangulation of this span
    // start here, and are kept from now whatever the turn's onset (but for
    // those of a test restarted under kSideSmoothing_s before, which its
    // smoothing takes: a few tenths of a degree of the turn).
    (span == Arm::kRight ? side_.since_R : side_.since_L).reset();
    (span == Arm::kRight ? side_.off_R : side_.off_L) = true;
    return;
  }
  if (span != book.chain_side) return;
  tri_.reset();
  estimateAgain(book, false);
}

bool ContactTracker::beyondReach(const TickContext& ctx, const ContactBook& book, const Eigen::Vector3d& p,
                                 double* path_m, double* reach_m) const {
  if (dlo_length_m_ <= 0.0) return false;
  constexpr double kReachMargin_m = 0.01;
  const Eigen::Vector3d p_R = ctx.X_R.translation(), p_L = ctx.X_L.translation();
  double path = 0.0;
  if (!book.last_fixed) {
    path = (p_R - p).norm() + (p - p_L).norm();
  } else {
    const Eigen::Vector3d a = book.chain_end_R.value_or(*book.last_fixed);
    const Eigen::Vector3d b = book.chain_end_L.value_or(*book.last_fixed);
    const double on_left = (p_R - a).norm() + (a - b).norm() + (b - p).norm() + (p - p_L).norm();
    const double on_right = (p_R - p).norm() + (p - a).norm() + (a - b).norm() + (b - p_L).norm();
    // The one-sensor baseline makes no span test (chain_side is not its
    // choice): the shorter of the two stays a lower bound.
    path = kind_ == EstimatorKind::kOneSensor ? std::min(on_left, on_right)
                                              : book.chain_side == Arm::kLeft ? on_left : on_right;
  }
  const double limit_N =
      ctx.safety && ctx.safety->max_tension_N > 0.0 ? ctx.safety->max_tension_N : 2.0 * pipeline_.tension_N;
  const double reach = stretchedLength(dlo_length_m_, limit_N, dlo_axial_stiffness_N_) + kReachMargin_m;
  *path_m = path;
  *reach_m = reach;
  return path > reach;
}

Eigen::Vector3d ContactTracker::nearLineShift(const Eigen::Vector3d& f_near, const Eigen::Vector3d& p_n,
                                              const Eigen::Vector3d& p_prev) {
  // Ours (stop 36): the near line passes the new contact by the elastica's
  // offset, as the wrists' lines pass an unchained one, and the offset grows
  // with the bend there as the motion turns the span about it: the lines'
  // crossing moved along them towards the gripper by the offset's growth per
  // radian (on the tuning cells, generator seeds 1 and 4, the chained
  // estimates lay 6 to 9 mm towards the near gripper against the running
  // mean of the contact point, 95 to 100 % of them on that side). The bend
  // needs the contact's place along the line: the near lines' crossing once
  // they have turned by kReferenceSpread, then held, so the shift does not
  // feed back into the crossing it moves; the lines from before are moved
  // then. The side the shift takes does not depend on
  // that place (p_{i-1} lies on one side of the line), and the offset grows
  // nearly linearly with the bend, so an error in the place moves the lines
  // alike and the crossing little along them.
  constexpr double kReferenceSpread_rad = 3.0 * kPi / 180.0;
  const double EI = model_.bending_stiffness_Nm2;
  const double pull = f_near.norm();
  if (!(EI > 0.0) || pull < 1e-6) return Eigen::Vector3d::Zero();
  if (!tri_.reference()) {
    if (tri_.spread_rad() < kReferenceSpread_rad) return Eigen::Vector3d::Zero();
    const auto crossing = tri_.crossing();
    if (!crossing) return Eigen::Vector3d::Zero();
    tri_.setReference(*crossing, [&](const Eigen::Vector3d& u, const Eigen::Vector3d& p) {
      return chainedLineShift(EI, u, pull, p, p_prev, *crossing, estimator_.T_c1_m);
    });
  }
  return chainedLineShift(EI, f_near / pull, pull, p_n, p_prev, *tri_.reference(), estimator_.T_c1_m);
}

void ContactTracker::estimate(const TickContext& ctx, const Mode& mode, ContactBook& book, MotionPort& port) {
  const Eigen::Vector3d p_R = ctx.X_R.translation(), p_L = ctx.X_L.translation();
  ContactRecord& rec = book.contacts[book.active];
  const std::optional<Eigen::Vector3d>& last_fixed = book.last_fixed;
  // Weight-compensated forces (Algorithm 2, line 3) on eq. (5)'s lines
  // through the point the wrist's torque puts them at (the DLO's bending
  // moment in the fingers, ours), moved by the elastica's offset of the
  // DLO's bending stiffness (ours): SpanLines. A chained contact's near
  // lines are moved in its triangulation (nearLineShift), where the bend at
  // the contact needs the place the crossing gives; here they are left
  // unshifted, and the line propagated from the point just fixed is too.
  // The one-sensor baseline gets the same line (origin and shift), hold and
  // convergence rule: the comparison is of the estimators alone.
  // estimator.torque_line_origin false puts the lines through the TCPs.
  const double rho_g = model_.weightPerLength_N_per_m();
  const Eigen::Vector3d p_mid = rec.converged ? rec.estimate_B : Eigen::Vector3d(0.5 * (p_R + p_L));
  const double EI = last_fixed ? 0.0 : model_.bending_stiffness_Nm2;
  const SpanLines lines = spanLines(ctx, p_mid, rho_g, EI, estimator_);
  // A new contact after p_i: not estimated before the motion has said which
  // span it bent.
  if (last_fixed && side_.pending && !sideDecided(ctx, lines, book)) return;
  const Eigen::Vector3d& fR = lines.f_R;
  const Eigen::Vector3d& fL = lines.f_L;
  // The DLO's bend at the contact: between its two lines (straight, they are
  // opposite), for a chained contact between the near line and p_{i-1}.
  const Eigen::Vector3d& f_near = book.chain_side == Arm::kLeft ? fL : fR;
  // The one-sensor baseline has no right wrist's force: its bend is between
  // the left line and the right span's chord (the estimate to the right
  // gripper, from the kinematics).
  const bool one_sensor = kind_ == EstimatorKind::kOneSensor;
  const double bend = last_fixed   ? kPi - angleBetween(f_near, rec.estimate_B - *last_fixed)
                      : one_sensor ? kPi - angleBetween(p_R - rec.estimate_B, fL)
                                   : kPi - angleBetween(fR, fL);
  bool ok = false;
  if (one_sensor) {
    // [7]: the left wrist's net force alone, eq. (3), with the paper's sigma.
    ok = book.est.updateOneForce(fL, lines.o_L, estimator_.sigma_N2m);
  } else if (last_fixed) {
    // The near gripper is the one whose span the new contact bent (the
    // left one in the paper).
    const bool near_left = book.chain_side == Arm::kLeft;
    const Eigen::Vector3d& p_n = near_left ? lines.o_L : lines.o_R;
    const Eigen::Vector3d& f_n = f_near;
    if (triangulate_) {
      // Once the near lines have turned by triangulation_spread about the
      // new contact, their least-squares crossing says where along this
      // tick's near line it lies: eq. (5)'s second line passes through the
      // crossing, across the near line in the board's plane, instead of
      // along the force propagated from p_{i-1} (ours). The propagated line
      // crosses the near one at the DLO's bend there, under 10 deg when the
      // new contact and p_{i-1} stand nearly in line from the gripper (a
      // slot's far post: 8 deg), where an error across it moves the
      // crossing by 1 / sin angle along the near line; the triangulation's
      // error along it falls with the turn the motion gives instead.
      // Ours (stop 35): until then the contact waits; the length's point
      // below is not used. It moves a length error by 1 / (1 - cos bend)
      // along the near line: 17 times at chain_min_crossing (20 deg), and
      // the length it uses carries the chain's estimates' errors and the
      // DLO's wrap on them besides the operator's 2 mm. On the tuning cells
      // (generator seeds 1 and 4) 8 chained contacts converged on it, 2 of
      // them 17 and 33 mm off their post's surface, each an extra point and
      // a missed post (two-slot cell 8 of seed 1: the probe's turn found the
      // post 24 mm on, and it was taken for the fixed point round its
      // wrap). Without it the near span is turned about the contact (the
      // probe) and its lines' crossing places it: 88 -> 91 of 112 runs, none
      // lost, the mean run 0.1 s longer; the paper's configurations
      // unchanged (configuration 1's peg 2 converges on the crossing).
      if (f_n.norm() > 1e-6) {
        const Eigen::Vector3d o_n = p_n + nearLineShift(f_n, p_n, *last_fixed);
        tri_.add(f_n.normalized(), o_n);
        const auto p_tri = tri_.spread_rad() > pipeline_.triangulation_spread_rad ? tri_.crossing() : std::nullopt;
        const Eigen::Vector3d across = Eigen::Vector3d::UnitZ().cross(f_n);
        if (p_tri && (*p_tri - *last_fixed).norm() > 1e-4 && across.norm() > 1e-9) {
          ok = book.est.updateTwoForces(f_n, o_n, across.normalized() * f_n.norm(), *p_tri);
        }
      }
    } else {
      // No crossing (--motion route, --estimator two-sensor-length): the
      // force propagated along the DLO from the contact just fixed
      // (Algorithm 2, line 14). The paper's [-f_x, -f_y, f_z] of the near
      // wrist's force is parallel to its span in the horizontal plane, so
      // its line meets the near one only by chance; when the DLO length
      // between the grippers is known we take the span's direction from it
      // instead (lengthConstrainedPoint).
      Eigen::Vector3d f_prop = paperPropagatedForce(f_n);
      const Eigen::Vector3d& p_far = near_left ? p_R : p_L;
      if (dlo_length_m_ > 0.0 && f_n.norm() > 1e-6) {
        // The DLO stretches under tension: 0.25 % at 2 N for a rope of EA = 800 N,
        // which the crossing geometry would magnify many times along the line.
        const double tension = 0.5 * (ctx.f_R_B.norm() + ctx.f_L_B.norm());
        const double length = stretchedLength(dlo_length_m_, tension, dlo_axial_stiffness_N_);
        if (const auto p_guess = lengthConstrainedPoint(p_n, f_n.normalized(), p_far, *last_fixed, length)) {
          if ((*p_guess - *last_fixed).norm() > 1e-4) f_prop = (*p_guess - *last_fixed).normalized() * f_n.norm();
        }
      }
      // Only when the two lines cross at a useful angle: while the DLO
      // barely bends at the new contact its position along the near line is
      // unknown.
      const double min_crossing = pipeline_.chain_min_crossing_rad;
      if (angleBetween(f_prop, -f_n) > min_crossing && angleBetween(f_prop, f_n) > min_crossing) {
        ok = book.est.updateTwoForces(f_n, p_n, f_prop, *last_fixed);  // eq. (5)
      }
    }
  } else {
    ok = book.est.updateTwoForces(fL, lines.o_L, fR, lines.o_R);
  }
  // Ours: a converged p_i holds once the DLO bends at it by hold_bend more
  // than at convergence (for T_n updates in a row with both spans taut, so
  // a tick of noise or a dip of tension does not hold it for good); its
  // lines then pass beside the contact it wraps (docs/method.md "A point
  // holds as the DLO wraps it"). The estimator runs on for the new-contact
  // and two-peg tests. The baseline holds the same way (a fair comparison).
  const bool past_bend = ok && rec.converged && (one_sensor || fR.norm() > model_.taut_tension_N) &&
                         fL.norm() > model_.taut_tension_N &&
                         bend > rec.bend_at_convergence_rad + estimator_.hold_bend_rad;
  rec.hold_ticks = past_bend ? rec.hold_ticks + 1 : 0;
  if (!rec.held && rec.hold_ticks > estimator_.T_n) {
    rec.held = true;
    // At the mean of its estimates since convergence: the paper's filter
    // (q = 1e-4 mm^2 a step against sigma = 0.05) follows the lines'
    // crossing within a few ticks, so one tick's estimate carries the
    // sensors' noise (0.3 to 1 mm along the DLO).
    if (rec.converged_samples > 0) rec.estimate_B = rec.converged_sum_B / static_cast<double>(rec.converged_samples);
    if (FeaturePoint* fp = port.graph().find(rec.point_id)) fp->held = true;  // p_B: below, as every tick
    char buf[96];
    std::snprintf(buf, sizeof buf, "p_i holds at %s: the DLO bends %.0f deg at it, %.0f more than at convergence",
                  mmText(rec.estimate_B).c_str(), bend * 180.0 / kPi, (bend - rec.bend_at_convergence_rad) * 180.0 / kPi);
    book.events.push(PipelineEvent::Kind::kHeld, ctx.t_s, rec.point_id, buf);
  }
  // The contacted surface: a cable radius towards the obstacle, along the
  // pull of the DLO's two spans at the contact (to the near gripper and
  // the far one, or the point just fixed).
  if (!rec.fixed) {
    const Eigen::Vector3d& end_a = last_fixed ? (book.chain_side == Arm::kLeft ? p_L : p_R) : p_R;
    const Eigen::Vector3d& end_b = last_fixed ? *last_fixed : p_L;
    rec.surface_offset_B = contactSurfacePoint(rec.estimate_B, end_a, end_b, 0.5 * dlo_diameter_m_) - rec.estimate_B;
  }
  if (ok && !rec.held) {
    rec.estimate_B = book.est.estimate();
    rec.covariance_m2 = book.est.covariance();
    if (rec.converged) {
      rec.converged_sum_B += book.est.estimate();
      ++rec.converged_samples;
    }
  }
  if (!ok) return;
  EstimateEvent ev = book.mon.step(ctx.t_s, book.est.estimate(), book.est.covariance(), p_L, p_R);
  // A chained estimate is accepted only standing still: over the monitor's
  // T_n good steps it must have moved slower than chain_max_drift (ours).
  // Its lines cross at 20 deg or less, and while the DLO goes on bending at
  // the new contact their crossing creeps along the near line
  // (configuration 1, seed 3: 17 mm/s) with a covariance already below T_v.
  if (book.mon.count() == 1) {
    run_start_B_ = book.est.estimate();
    run_start_s_ = ctx.t_s;
  }
  const double run_s = std::max(ctx.t_s - run_start_s_, ctx.dt_s);
  if (ev == EstimateEvent::kConverged && last_fixed &&
      (book.est.estimate() - run_start_B_).norm() / run_s > pipeline_.chain_max_drift_m_s) {
    book.mon.reset();
    ev = EstimateEvent::kNone;
  }
  // The same contact met again (the same side, within T_c1 of one already
  // estimated): not a new feature point; drop it until the contact ends.
  // A chained one met off known contacts (the watch) likewise, against
  // every contact in the graph: one already there is never estimated twice.
  // A chained one too, against the contacts of its leg but its chain's end
  // (that is on_fixed below): pegs cell 6 of the tuning seed fixed a peg in
  // the two-peg manoeuvre and again, 19.6 mm from it, as a chained contact.
  // Not a contact whose post lies on the other side of the DLO (their
  // surface offsets, each a cable radius towards its obstacle, more than
  // 120 deg apart): a slot's two posts, 12 to 25 mm apart on the cells the
  // generator draws, nearer than T_c1 (two-slot cell 38 of tuning seed 1:
  // a slot's second post, probed in the two-peg manoeuvre, was dropped as
  // its first).
  bool again = false;
  if (ev == EstimateEvent::kConverged) {
    for (const auto& other : book.contacts) {
      const bool chain_end = last_fixed && !rec.off_known && other.estimate_B == *last_fixed;
      if (&other != &rec && other.converged && !chain_end && (other.sweep_leg == rec.sweep_leg || rec.off_known) &&
          (other.estimate_B - book.est.estimate()).norm() < estimator_.T_c1_m &&
          !oppositeSides(other.surface_offset_B, rec.surface_offset_B)) {
        again = true;
      }
    }
  }
  // A chained estimate converging within T_c1 of the contact just fixed is
  // that contact seen again through the near line (its lines cross beside
  // it before the DLO has bent at the new one; the issue's "two points on
  // one peg"): the filter starts over and the contact stays unestimated.
  // One met off known contacts (the watch, a leg's end) converges at its
  // chain's end within 2 T_c1 when it is that contact round its wrap: it is
  // dropped below.
  // Ours: any chained estimate within 2 T_c1 of the chain's end on the same
  // side of the DLO is that end round its wrap too. A hook's post wrapping
  // reads as a new contact, and the lines of the span pulled round it cross
  // 20 to 26 mm from it (hook cells 26 of generator seed 1, 21 and 26 of
  // seed 4, fixed there as extra points once the lines from before the
  // span turned no longer drew the crossing onto the end). A slot's partner
  // post, 12 to 25 mm off, lies on the other side (oppositeSides), and the
  // generator keeps pegs over 45 mm apart.
  bool on_fixed = false;
  if (ev == EstimateEvent::kConverged && last_fixed) {
    // The chain end's record (the latest one there).
    const auto end_rec = std::find_if(book.contacts.rbegin(), book.contacts.rend(), [&](const ContactRecord& other) {
      return &other != &rec && other.estimate_B == *last_fixed;
    });
    const bool same_side =
        end_rec == book.contacts.rend() || !oppositeSides(end_rec->surface_offset_B, rec.surface_offset_B);
    const double on_fixed_m = (rec.off_known || same_side ? 2.0 : 1.0) * estimator_.T_c1_m;
    on_fixed = (book.est.estimate() - *last_fixed).norm() < on_fixed_m;
  }
  // Ours: the reach gate. Any path of the DLO from the right gripper to the
  // left one through the contacts of the chain and p is at least as long as
  // the straight legs between them; longer than the DLO can stretch to
  // (its length between the grasps at the safety tension limit, plus 1 cm
  // for the length the operator measured, within 2 mm, and the estimate's
  // own spread of a few mm), p cannot be where the DLO touches anything.
  // Seen on generated two-slot cells: chained estimates converging 0.3 to
  // 1 m away, beyond the board, scored as extra points.
  double path_m = 0.0, reach_m = 0.0;
  const bool out_of_reach = ev == EstimateEvent::kConverged && !again && !on_fixed &&
                            beyondReach(ctx, book, book.est.estimate(), &path_m, &reach_m);
  // Ours: the gripper gate. The DLO leaves the fingers along the wrist's
  // pull, so a contact on a wrist's span lies ahead of it on its line, and
  // farther than T_c1 / 2 (the fingers' length). Two lines leaning on two
  // contacts cross anywhere, behind a gripper too: two-peg holds on two-slot
  // cells of tuning seed 1 fixed points 1 to 3 cm behind the left gripper.
  // Each wrist whose span the contact bends: both, or a chained one's near.
  const char* behind = nullptr;
  if (ev == EstimateEvent::kConverged && !again && !on_fixed && !out_of_reach) {
    const auto ahead = [&](const Eigen::Vector3d& f, const Eigen::Vector3d& o) {
      return f.head<2>().norm() < 1e-9 || lineOffset(f, book.est.estimate() - o).along_m > 0.5 * estimator_.T_c1_m;
    };
    const bool check_R = !one_sensor && (!last_fixed || book.chain_side == Arm::kRight);
    const bool check_L = !last_fixed || book.chain_side == Arm::kLeft;
    if (check_R && !ahead(fR, lines.o_R)) behind = "right";
    if (check_L && !ahead(fL, lines.o_L)) behind = "left";
  }
  // Met off the known contacts (the watch, a leg's end): converging within
  // 2 T_c1 of the chain's end, it is that contact round its wrap. Estimated
  // again, it converged there again and again while the DLO was pulled
  // round a hook's post (hook cell 0 of tuning seed 4: four times and two
  // probe turns, then out of time). Dropped as the same contact; the watch
  // goes on.
  const bool wrapped = on_fixed && rec.off_known;
  if (again || wrapped) {
    char buf[160] = "the same contact again: not a new point";
    if (!again) {
      std::snprintf(buf, sizeof buf,
                    "the contact met off the known ones converged %.0f mm from the chain's end, within 2 T_c1: that "
                    "contact round its wrap, not a new point",
                    1e3 * (book.est.estimate() - *last_fixed).norm());
    }
    book.events.push(PipelineEvent::Kind::kContactDetected, ctx.t_s, -1, buf);
    book.eraseActive();
    watch_allowed_ = true;
  } else if (out_of_reach) {
    if (rec.key != reach_said_key_) {
      char buf[192];
      std::snprintf(buf, sizeof buf,
                    "the estimate converged at %s, beyond the DLO's reach (a path through it is %.0f mm, the DLO "
                    "reaches %.0f mm): estimated again",
                    mmText(book.est.estimate()).c_str(), 1e3 * path_m, 1e3 * reach_m);
      book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, -1, buf);
      reach_said_key_ = rec.key;
    }
    estimateAgain(book, last_fixed.has_value() && !one_sensor);
  } else if (behind) {
    if (!behind_seen_) {
      char buf[160];
      std::snprintf(buf, sizeof buf,
                    "the estimate converged at %s, behind the %s gripper on its line or at its fingers: estimated "
                    "again",
                    mmText(book.est.estimate()).c_str(), behind);
      book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, -1, buf);
    }
    behind_seen_ = true;
    estimateAgain(book, last_fixed.has_value() && !one_sensor);
  } else if (on_fixed) {
    char buf[128];
    std::snprintf(buf, sizeof buf, "the chained estimate converged %.0f mm from the contact just fixed: estimated again",
                  1e3 * (book.est.estimate() - *last_fixed).norm());
    book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, -1, buf);
    // Its lines pass beside the chain's end: the span may be the other one.
    estimateAgain(book, !one_sensor);
  } else if (ev == EstimateEvent::kConverged) {
    rec.converged = true;
    rec.converged_s = ctx.t_s;
    rec.bend_at_convergence_rad = bend;
    rec.p_R_at_convergence_B = ctx.X_R.translation();
    rec.p_L_at_convergence_B = ctx.X_L.translation();
    insertContactPoint(ctx, book, port, rec);
    std::string how;
    if (last_fixed && !one_sensor) {
      char buf[128];
      std::snprintf(buf, sizeof buf, " (chained on the %s span: %s, its lines turned %.1f deg)",
                    book.chain_side == Arm::kLeft ? "left" : "right",
                    triangulate_ ? "the near lines' crossing" : "the DLO's length", tri_.spread_rad() * 180.0 / kPi);
      how = buf;
    }
    book.events.push(PipelineEvent::Kind::kConverged, ctx.t_s, rec.point_id,
                     "p_i converged at " + mmText(rec.estimate_B) + how);
  } else if (ev == EstimateEvent::kTwoPegs) {
    // Algorithm 3, lines 6-7: only while the first point of a leg is
    // estimated, once per leg; the manoeuvre follows this tick (and only
    // then is it said: a jump of a chained estimate is not two pegs).
    if (!last_fixed && kind_ == EstimatorKind::kTwoSensor && mode.searching && mode.two_pegs_allowed) {
      book.events.push(PipelineEvent::Kind::kTwoPegs, ctx.t_s, rec.point_id, "estimate jumped within W: two pegs at once");
      two_pegs_pending_ = true;
    }
  } else {
    // A new contact: the estimate jumped beyond T_c1 (Algorithm 2), or
    // sooner (ours): the left wrist's force no longer points at the
    // accepted contact, so the DLO now bends somewhere between them; the
    // span whose force turned most from p_i is the one it bent. Within W of
    // the first estimate that is the paper's two-peg case (Algorithm 3,
    // lines 6-7: the jump beyond T_c2 our test sees first).
    // The turn is measured as eq. (5) uses the line: in the board's plane,
    // from the line's own point (o_L, where the wrist's torque puts it), not
    // from the TCP. From the TCP and in 3D, the DLO's bending moment in the
    // fingers and the span's height alone read more than new_contact_angle
    // (1.5 deg) on a line that passes p_i by 1 mm. On the tuning cells
    // (generator seeds 1 and 4) this test started 39 two-peg manoeuvres;
    // in 26 the left line passed p_i within 2 mm, 15 fired within 0.1 s of
    // convergence. Measured so, it started 9.
    const bool first = !last_fixed && book.mon.accepted() && rec.converged;
    const double off_L = first ? planarAngle(fL, *book.mon.accepted() - lines.o_L) : 0.0;
    const double off_R = first ? planarAngle(fR, *book.mon.accepted() - lines.o_R) : 0.0;
    // Only the left span's (ours, where the paper's chain goes on): the
    // right span's line drifts by more while the DLO wraps on p_i, and a
    // contact there is left to the paper's T_c1 jump. Not while routing,
    // nor for the contact routed once the search resumes: C wraps the DLO
    // round p_i, the point it leaves the peg moves round with the leader,
    // and the left line passes beside p_i with no new contact; there the
    // paper's T_c1 jump alone decides (Algorithm 3, line 18).
    const bool bent = !mode.routing && !rec.routed && off_L > pipeline_.new_contact_angle_rad;
    // The baseline's one force line sweeps with the DLO and its estimate
    // jumps by construction: the two-peg test is eq. (5)'s.
    const bool in_window = first && kind_ == EstimatorKind::kTwoSensor && ctx.t_s - rec.converged_s < estimator_.W_s;
    if (in_window && window_ref_n_ < estimator_.T_n) {
      window_ref_B_ += (book.est.estimate() - window_ref_B_) / static_cast<double>(++window_ref_n_);
    }
    // Within W: the estimate of two pegs at once (the crossing of lines
    // that each pass one peg) drifts as the DLO moves, a peg's does not.
    // Seen from either wrist (ours, stop 37; the left's alone before): a
    // leg that meets a hook's two slots at once meets two posts that stand
    // in one line along the DLO, and the crossing slides along the left
    // line, where the left wrist does not see it move. Four tuning runs
    // fixed that crossing, between the posts, as a point (two-slot cells
    // 15, 16 and 18 of generator seed 1, 12 of seed 4; on a backward leg in
    // the first two, a forward one in the others).
    const auto driftSeen = [&](const Eigen::Vector3d& f, const Eigen::Vector3d& o) {
      return in_window && window_ref_n_ >= estimator_.T_n &&
             planarAngle(f, window_ref_B_ - o) > pipeline_.new_contact_angle_rad;
    };
    const bool drifted_L = driftSeen(fL, lines.o_L);
    const bool drifted = drifted_L || driftSeen(fR, lines.o_R);
    if (ev == EstimateEvent::kNewContact || bent || (drifted && mode.two_pegs_allowed)) {
      if (in_window && mode.searching && mode.two_pegs_allowed) {
        const char* why = ev == EstimateEvent::kNewContact ? "the estimate jumped beyond T_c1"
                          : bent                           ? "the left wrist's line turned off p_i"
                          : drifted_L ? "the estimate drifted from its first T_n values, seen from the left wrist"
                                      : "the estimate drifted from its first T_n values, seen from the right wrist";
        // What the operator sees of the decision: how far each wrist's line
        // passes the accepted p_i and how far the estimate went from it.
        const Eigen::Vector3d& acc = *book.mon.accepted();
        char seen[160];
        std::snprintf(seen, sizeof seen,
                      "; the right line passes p_i at %.0f mm, the left at %.0f mm, the estimate %.0f mm off it, "
                      "%.1f s after convergence",
                      1e3 * lineOffset(fR, acc - lines.o_R).across_m, 1e3 * lineOffset(fL, acc - lines.o_L).across_m,
                      1e3 * (book.est.estimate() - acc).norm(), ctx.t_s - rec.converged_s);
        book.events.push(PipelineEvent::Kind::kTwoPegs, ctx.t_s, rec.point_id,
                         std::string("a second contact within W (") + why + "): two pegs at once" + seen);
        two_pegs_pending_ = true;
      } else {
        const int leg = rec.sweep_leg;
        if (mode.routing) {
          // Algorithm 3, lines 18-21: back to the recovery pose first;
          // the next contact is estimated when the search meets it again.
          // The paper's chain goes on towards the left gripper; the right
          // span turned more off p_i means the contact lies between p_i and R.
          book.events.push(PipelineEvent::Kind::kNewContact, ctx.t_s, rec.point_id,
                           std::string("new contact on the ") + (off_R > off_L ? "right" : "left") + " span");
          if (first) book.chain_side = off_R > off_L ? Arm::kRight : Arm::kLeft;
          book.fixActive(ctx, port, "new contact");
          new_contact_routing_ = true;
        } else {
          book.events.push(PipelineEvent::Kind::kNewContact, ctx.t_s, rec.point_id, "new contact");
          book.fixActive(ctx, port, "new contact");
          begin(ctx, book, mode.leg);
          book.contacts[book.active].sweep_leg = leg;
          // The one-sensor baseline estimates every contact from its one
          // line (no chain): no span to choose, and no right wrist to choose it by.
          if (kind_ != EstimatorKind::kOneSensor) startSideTest();
        }
      }
    }
  }
  if (ContactRecord* r = book.activeRecord()) {
    if (FeaturePoint* f = port.graph().find(r->point_id); f && !f->fixed) {
      f->p_B = r->estimate_B;
      f->surface_B = r->surfaceB();
      f->covariance_m2 = r->covariance_m2;
    }
  }
}

bool ContactTracker::LineTurns::step(double a_R, double a_L, double dt_s, double* d_R, double* d_L) {
  const double alpha = std::min(1.0, dt_s / kSideSmoothing_s);
  if (ticks == 0) {
    smooth_R = a_R;
    smooth_L = a_L;
  } else {
    smooth_R += alpha * (a_R - smooth_R);
    smooth_L += alpha * (a_L - smooth_L);
  }
  ++ticks;
  if (ticks <= std::lround(kSideSmoothing_s / dt_s)) {
    base_R = smooth_R;
    base_L = smooth_L;
    return false;
  }
  *d_R = std::abs(smooth_R - base_R);
  *d_L = std::abs(smooth_L - base_L);
  return true;
}

void ContactTracker::startSideTest() {
  side_ = SideTest{};
  side_.pending = true;
  recent_R_.clear();
  recent_L_.clear();
}

void ContactTracker::RecentLines::add(const Eigen::Vector3d& u, const Eigen::Vector3d& p) {
  u_[static_cast<std::size_t>(next_)] = u;
  p_[static_cast<std::size_t>(next_)] = p;
  next_ = (next_ + 1) % kCapacity;
  count_ = std::min(count_ + 1, kCapacity);
}

void ContactTracker::RecentLines::addLast(int n, NearLineTriangulation& tri) const {
  const int k = std::clamp(n, 0, count_);
  for (int i = k; i > 0; --i) {
    const auto j = static_cast<std::size_t>((next_ - i + kCapacity) % kCapacity);
    tri.add(u_[j], p_[j]);
  }
}

bool ContactTracker::sideDecided(const TickContext& ctx, const SpanLines& lines, ContactBook& book) {
  // A new contact bends the span between one of the chain's ends and its
  // gripper: that wrist's line turns about the new contact as the grippers
  // move, while the other's goes on passing through the end of its span
  // (a wrapped post's tangent moves by r (1 - cos) of the turn). The angles
  // at detection are no guide: each carries the error of the end's estimate
  // (1 deg for 2 mm across the DLO at 12 cm), and when the new contact and
  // the end stand nearly in line from the gripper (a slot's far post) the
  // bent line turns off the end by 0.5 deg/s of a 6 mm/s sweep. So each
  // line's angle to its end is smoothed, taken as the baseline once the
  // smoothing settled, and the span is the one whose angle has since moved
  // by new_contact_angle, at least twice the other's.
  if (!book.chain_end_R || !book.chain_end_L) {
    side_.pending = false;
    return true;
  }
  // A wrist's line (its pull's direction from its origin) into a set of
  // lines; a wrist that pulls nothing gives none.
  const auto addLine = [](auto& lines_to, const Eigen::Vector3d& f, const Eigen::Vector3d& o) {
    if (f.norm() > 1e-6) lines_to.add(f.normalized(), o);
  };
  addLine(side_.tri_R, lines.f_R, lines.o_R);
  addLine(side_.tri_L, lines.f_L, lines.o_L);
  const double a_R = signedPlanarAngle(lines.f_R, *book.chain_end_R - lines.o_R);
  const double a_L = signedPlanarAngle(lines.f_L, *book.chain_end_L - lines.o_L);
  double d_R = 0.0, d_L = 0.0;
  if (!side_.turns.step(a_R, a_L, ctx.period_s(), &d_R, &d_L)) {
    addLine(recent_R_, lines.f_R, lines.o_R);
    addLine(recent_L_, lines.f_L, lines.o_L);
    return false;
  }
  // The lines the motion gives once the span turns off the chain's end pass
  // through the new contact on the span it bent: kept for its triangulation,
  // with those of the kPreTurn_s before (the turn shows in the smoothed
  // angle only some tenths of a second after the DLO met the contact). Not
  // those before that (ours): a contact is often detected seconds before the
  // DLO meets it (a hook's post wrapping reads as a new contact), and until
  // then each wrist's line still runs to the chain's end and pivots about
  // it. Mixed into the least-squares crossing, those lines drew it along the
  // near line towards the end, and the filter followed it in from 88 mm
  // beyond the new peg to 12 mm when the sweep reversed (mixed cell 5 of
  // generator seed 1: the line passed the peg within 2 mm throughout, the
  // DLO touched it 4.2 s after detection). Half the new-contact angle stands
  // above the 0.6 deg the line drifted there before the touch.
  const double onset = 0.5 * pipeline_.new_contact_angle_rad;
  const auto keep = [&](double d, bool& off, RecentLines& recent, NearLineTriangulation& since, const Eigen::Vector3d& f,
                        const Eigen::Vector3d& o) {
    if (!off && d > onset) {
      off = true;
      recent.addLast(static_cast<int>(ctx.ticksIn(kPreTurn_s)), since);
    }
    if (off) {
      addLine(since, f, o);
    } else {
      addLine(recent, f, o);
    }
  };
  keep(d_R, side_.off_R, recent_R_, side_.since_R, lines.f_R, lines.o_R);
  keep(d_L, side_.off_L, recent_L_, side_.since_L, lines.f_L, lines.o_L);
  const double turned = std::max(d_R, d_L);
  if (turned < pipeline_.new_contact_angle_rad || std::min(d_R, d_L) > 0.5 * turned) return false;
  const Arm side = d_R > d_L ? Arm::kRight : Arm::kLeft;
  book.chain_side = side;
  book.last_fixed = book.chainEnd(side);
  book.est.reset();
  book.mon.reset();
  tri_ = side == Arm::kRight ? side_.since_R : side_.since_L;
  side_.pending = false;
  char buf[192];
  std::snprintf(buf, sizeof buf,
                "the new contact bent the %s span: its wrist's line turned %.1f deg off the contact at %s, the "
                "other's %.1f deg",
                side == Arm::kRight ? "right" : "left", std::max(d_R, d_L) * 180.0 / kPi,
                mmText(*book.last_fixed).c_str(), std::min(d_R, d_L) * 180.0 / kPi);
  book.events.push(PipelineEvent::Kind::kContactDetected, ctx.t_s, -1, buf);
  return true;
}

void ContactTracker::insertContactPoint(const TickContext& ctx, ContactBook& book, MotionPort& port,
                                        ContactRecord& rec) {
  FeaturePoint fp;
  fp.cls = FeatureClass::kUnilateral;
  fp.p_B = rec.estimate_B;
  fp.surface_B = rec.surfaceB();
  fp.covariance_m2 = rec.covariance_m2;
  fp.converged = true;
  const auto chi = unilateralChiBetweenGrippers(ctx.V_R.head<3>(), ctx.V_L.head<3>());
  if (chi) fp.Q_B = frameFromConstrainedDirection(*chi).value_or(Eigen::Quaterniond::Identity());
  // In its place along the DLO: ordered by the projection on the
  // gripper-gripper line among the points between the grippers (a chained
  // contact lies between the point just fixed and its near gripper).
  DloGraph& g = port.graph();
  const Eigen::Vector3d p_R = ctx.X_R.translation();
  if (!book.last_fixed) {
    rec.point_id = g.insertAlong(p_R, (ctx.X_L.translation() - p_R).normalized(), fp).value_or(-1);
    return;
  }
  // Between the fixed point and the gripper whose span it bends.
  const auto path = g.pathIndices();
  size_t k = 1;  // insert before path[k]
  for (size_t j = 1; j + 1 < path.size(); ++j) {
    if ((g.points()[path[j]].p_B - *book.last_fixed).norm() < 1e-9) k = book.chain_side == Arm::kRight ? j : j + 1;
  }
  if (k == 1 && book.chain_side == Arm::kLeft) k = path.size() - 1;
  const auto id = g.insertBetween(g.points()[path[k - 1]].id, g.points()[path[k]].id, fp);
  rec.point_id = id.value_or(-1);
}

}  // namespace capstan::engine
