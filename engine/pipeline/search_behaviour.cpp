#include "engine/pipeline/search_behaviour.h"

#include "engine/pipeline/classification.h"
#include "engine/primitives/coordinated_move.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace capstan::engine {
namespace {
// A's speed while it lowers the DLO to peg height [m/s] (ours).
constexpr double kLowerSpeed_m_s = 0.02;
// The shortest leg A is given (a leg that has nowhere to go still runs and
// ends at once) [m].
constexpr double kMinLeg_m = 1e-4;
// The guarded descent: a change of a wrist's vertical pull by this fraction
// of f_d stops it (10 mN of noise is 50 times under it at 2 N), and the DLO
// is lifted this much before the search [m].
constexpr double kGuardFraction = 0.25;
constexpr double kGuardBackoff_m = 0.005;
// How much higher than its length an end hanging beyond a grasp may reach
// the table [m]: the grasp is placed within a few mm along the DLO, and a
// simulated grasp sits on the segment node nearest it (up to half a 25 mm
// segment). On 64 generated tuning cells (generator seed 1) 18 descents
// were stopped by an end landing, 7 to 13 mm above its length at most, one
// wrist's pull changing by 0.5 to 1.4 N and the other's by under 0.1 N; the
// search then ran above the posts and every one of those runs failed.
constexpr double kEndReachMargin_m = 0.02;
// How far a leg that turned back on the tension with no contact in hand
// backs off before it runs on again (ours) [m]: in hook cell 27 of
// generator seed 23 the pull began to rise 4 mm past where the DLO lay
// straight again, so 10 mm leaves it straight and off what it met.
constexpr double kRetryBackoff_m = 0.01;
}  // namespace

void SearchBehaviour::start(const TickContext& ctx, MotionPort& port) {
  lowering_ = true;
  backing_off_ = false;
  fz_R0_ = ctx.f_R_B.z();
  fz_L0_ = ctx.f_L_B.z();
  const double z = 0.5 * (ctx.X_R.translation().z() + ctx.X_L.translation().z());
  CoordinatedMoveParams a;
  a.distance_m = std::max(0.0, z - pipeline_.search_height_m);
  a.speed_m_s = kLowerSpeed_m_s;
  a.tension_N = pipeline_.tension_N;
  port.run(std::make_unique<CoordinatedMove>(a));
}

ContactTracker::Mode SearchBehaviour::trackerMode(bool searching, bool routing) const {
  ContactTracker::Mode m;
  m.leg = leg_;
  m.searching = searching;
  m.routing = routing;
  m.two_pegs_allowed = two_pegs_done_leg_ != sweep_index_ + 1;
  return m;
}

void SearchBehaviour::startLeg(const TickContext& ctx, MotionPort& port) {
  // Leg k of the search goes from where the DLO is to x0 + d, x0 - d, x0:
  // forward, back past the start, and return (both sides of a slot).
  const PipelineParams& pp = pipeline_;
  const double targets[3] = {pp.sweep_distance_m, -pp.sweep_distance_m, 0.0};
  const double x = 0.5 * (ctx.X_R.translation().x() + ctx.X_L.translation().x());
  retry_backoff_ = false;
  double togo = sweep_origin_x_m_ + targets[std::clamp(sweep_index_, 0, 2)] - x;
  leg_ = sweep_index_ == 1 ? -1 : +1;
  // A leg resumed (after the two-peg manoeuvre or a route) once it went on
  // past its end (leg_extension_m) has its target behind it: it ends where
  // it is, in its own direction, rather than turn back along it.
  const bool past_end = extended_leg_ == sweep_index_ && togo * leg_ < 0.0;
  if (past_end) togo = 0.0;
  runAlongX(past_end ? static_cast<double>(leg_) : togo >= 0.0 ? 1.0 : -1.0, std::max(std::abs(togo), kMinLeg_m), port);
}

void SearchBehaviour::runAlongX(double sign, double distance_m, MotionPort& port) {
  run_sign_ = sign;
  CoordinatedMoveParams a;
  a.direction_B = Eigen::Vector3d::UnitX() * sign;
  a.distance_m = distance_m;
  a.speed_m_s = pipeline_.sweep_speed_m_s;
  a.tension_N = pipeline_.tension_N;
  port.run(std::make_unique<CoordinatedMove>(a));
}

SearchBehaviour::Result SearchBehaviour::step(const TickContext& ctx, ContactTracker& tracker, ContactBook& book,
                                              MotionPort& port) {
  if (lowering_) {
    const double guard = kGuardFraction * pipeline_.tension_N;
    const double dz_R = ctx.f_R_B.z() - fz_R0_, dz_L = ctx.f_L_B.z() - fz_L0_;
    // A wrist whose own end can reach the table no longer guards: the end
    // lands there (folding over, on a real cable at tens of mN) and its pull
    // changes by the end's weight and stiffness, not by an obstacle's.
    auto met = [&](double dz, double z_tcp, double hanging) {
      return std::abs(dz) > guard && (hanging <= 0.0 || z_tcp > hanging + kEndReachMargin_m);
    };
    if (!backing_off_ && !primitiveEnded(port) &&
        (met(dz_R, ctx.X_R.translation().z(), hanging_R_m_) || met(dz_L, ctx.X_L.translation().z(), hanging_L_m_))) {
      port.abort("the descent met something below");
      const double z = 0.5 * (ctx.X_R.translation().z() + ctx.X_L.translation().z());
      char buf[192];
      std::snprintf(buf, sizeof buf,
                    "the descent met something below at z = %.1f mm (vertical pulls changed by %.2f %.2f N): lifted "
                    "%.0f mm, the search runs there",
                    1e3 * z, dz_R, dz_L, 1e3 * kGuardBackoff_m);
      book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, -1, buf);
      backing_off_ = true;
      CoordinatedMoveParams up;
      up.direction_B = Eigen::Vector3d::UnitZ();
      up.distance_m = kGuardBackoff_m;
      up.speed_m_s = kLowerSpeed_m_s;
      up.tension_N = pipeline_.tension_N;
      port.run(std::make_unique<CoordinatedMove>(up));
      return Result::kRunning;
    }
    if (primitiveEnded(port)) {
      lowering_ = false;
      sweep_index_ = 0;
      sweep_origin_x_m_ = 0.5 * (ctx.X_R.translation().x() + ctx.X_L.translation().x());
      startLeg(ctx, port);
    }
    return Result::kRunning;
  }
  tracker.step(ctx, trackerMode(true, false), book, port);
  if (tracker.twoPegsPending()) return Result::kTwoPegs;
  // motion: route. Algorithm 3 once a contact converged: for the first of a
  // leg once W has passed (the two-peg test above ran its course while A went
  // on), for a chained one at once.
  if (pipeline_.motion == PipelineParams::Motion::kRoute && book.active >= 0 && tracker.inContact()) {
    const ContactRecord& rec = book.contacts[book.active];
    if (rec.converged && !rec.routed && (book.last_fixed || ctx.t_s - rec.converged_s >= estimator_.W_s)) {
      return Result::kRoute;
    }
  }
  // Ours: a leg turns back before the tension limit would stop A. With the
  // DLO wrapped on two posts of a two-peg hook the spans shorten faster than
  // the relative force loop follows and the tension climbs.
  // The leg that turned back starts with the tension still near the limit:
  // it is let go until the tension has fallen under it once (configuration
  // 3 lost its two remaining legs in the tick after the first turned back).
  // A leg let go (it started with the pull near the limit) whose pull still
  // rises, halfway from the turn-back level to the limit, turns back rather
  // than run on to the limit, where A would stop the run (TurnBack::letGo).
  if (turn_back_.due(ctx, port, pipeline_.turn_back_fraction)) {
    port.abort("tension near the limit");
    // Ours: a leg that turns back with no contact in hand and the DLO
    // straight stuck on a contact before it bent on it. On a hook whose
    // slot lies oblique to the DLO (or is narrow) the backward leg met the
    // slot's other post with the wrists' lines 1 to 2 deg off the gripper
    // line, under contact_angle (4 deg), and the pull rose from 2.5 N to the
    // turn-back level (5.1 N) over 1.6 mm of the leg (hook cells 6, 24, 27
    // and 40 of generator seed 23: the post never detected, the hook
    // classified U). It backs off kRetryBackoff_m, the DLO hangs slack for
    // a moment (0.3 to 0.5 N), and the leg runs on again at its speed: in
    // hook 27 the pull rose to 2.9 N over the same mm, fell as the DLO
    // slipped on, and the DLO bent on the post past contact_angle 1.1 mm
    // past where it had turned back. Once per leg: a second turn-back on
    // it turns it back. Only with the DLO straight (ContactTracker::
    // linedUp): a leg starting on the last leg's wrap with the pull near
    // the limit (after a probe) backed off into the wrap, and A stopped on
    // the force limit (hook cells 0 and 36 of seed 23).
    if (pipeline_.turn_back_retry && retried_leg_ != sweep_index_ && !tracker.inContact() && tracker.linedUp(ctx)) {
      retried_leg_ = sweep_index_;
      char buf[192];
      std::snprintf(buf, sizeof buf,
                    "tension near the limit with no contact in hand: the DLO stuck on one before it bent on it; the "
                    "leg backs off %.0f mm and runs on again",
                    1e3 * kRetryBackoff_m);
      book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, -1, buf);
      runAlongX(-run_sign_, kRetryBackoff_m, port);  // against A's motion, which may not be the leg's
      retry_backoff_ = true;
      return Result::kRunning;
    }
    turned_back_leg_ = sweep_index_;
    book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, -1, "tension near the limit: the search leg turns back");
  }
  if (!primitiveEnded(port)) return Result::kRunning;
  if (retry_backoff_) {
    retry_backoff_ = false;
    // Backed off: the rest of the leg, if the pull fell under the turn-back's
    // re-arm level meanwhile; still over it, the leg turns back (it would
    // run on into the contact with no turn-back armed).
    if (turn_back_.armed()) {
      startLeg(ctx, port);
      return Result::kRunning;
    }
    turned_back_leg_ = sweep_index_;
    book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, -1,
                     "the pull stayed near the limit as the leg backed off: the search leg turns back");
  }
  // Ours: a leg ending on a chained contact its motion did not locate (met
  // near the leg's end, or the leg turned back on the tension) probes it
  // before reversing, which would unwrap it.
  const ContactRecord* pending = book.activeRecord();
  if (pipeline_.probe_turn_rad > 0.0 && pending && tracker.chainedPending(book) && pending->key != probed_key_) {
    probed_key_ = pending->key;
    return Result::kProbe;
  }
  // Ours: a span bent off its chain's end by a contact met while another
  // was in hand (the tracker holds one at a time), once per leg: the
  // contact in hand, converged, is fixed (its span's end), and the bent
  // span is probed before the reversal unwraps it. Mixed cell 24 of the
  // tuning seed met its second peg on the left span while the right one's
  // was estimated, 2 s before the forward leg ended, and never again.
  if (pipeline_.probe_turn_rad > 0.0 && sweep_index_ < 2 && bent_checked_leg_ != sweep_index_ &&
      tracker.inContact() && (!pending || pending->converged)) {
    bent_checked_leg_ = sweep_index_;
    book.fixActive(ctx, port, "sweep reversed");
    const ContactRecord* bent = tracker.openBentSpan(ctx, book, leg_) ? book.activeRecord() : nullptr;
    if (bent) {
      probed_key_ = bent->key;
      return Result::kProbe;
    }
    // Ours: a span turning off its known contacts as the leg ends, not yet
    // as far as the bent test's angle, met a contact in the leg's last mm:
    // the leg goes on leg_extension_m, once, and its end looks again (mixed
    // cell 65 of generator seed 17 touched a peg behind the hook 0.3 s
    // before the backward leg ended, its right line 2.0 deg off the hook's
    // posts, and never again). Not a leg that turned back at the tension
    // limit: going on pulls the DLO tighter still (three tuning runs ended
    // on the force limit 0.4 s into the extension).
    // (Not also a leg that ends with the pull within the turn-back's re-arm
    // band of its level: tried in review, it lost mixed cell 0 of seed 1,
    // whose backward leg then started over the level and turned back at
    // once, never reaching the slot's other post.)
    double turned = 0.0;
    const std::optional<Arm> turning = pipeline_.leg_extension_m > 0.0 && extended_leg_ != sweep_index_ &&
                                               turned_back_leg_ != sweep_index_
                                           ? tracker.spanTurningOff(ctx, book, &turned)
                                           : std::nullopt;
    if (turning) {
      extended_leg_ = sweep_index_;
      bent_checked_leg_ = -1;
      char buf[192];
      std::snprintf(buf, sizeof buf,
                    "as the leg ends the %s wrist's line passes the known contacts by %.1f deg: a contact met in its "
                    "last mm, the leg goes on %.0f mm",
                    *turning == Arm::kRight ? "right" : "left", turned * 180.0 / std::numbers::pi,
                    1e3 * pipeline_.leg_extension_m);
      book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, -1, buf);
      runAlongX(static_cast<double>(leg_), pipeline_.leg_extension_m, port);
      return Result::kRunning;
    }
  }
  if (sweep_index_ < 2) {
    ++sweep_index_;
    // Ours: the next leg turns back on the tension only once the pull has
    // fallen under the re-arm level on it, as the leg that turned back
    // does, or once it has risen halfway from the turn-back level to the
    // limit (TurnBack::letGo). A reversed leg starts with the last leg's pull, which
    // falls as the DLO unwraps: on seed 23's hooks 0 and 36 the backward leg
    // started after the probe's turns with the pull between the re-arm and
    // the turn-back levels, and turned back in its first ticks as it rose
    // past the latter, before it reached the slot's other post (never
    // detected, the hook classified U).
    if (pipeline_.turn_back_rearm_per_leg) turn_back_.letGo();
    const int previous_leg = leg_;
    startLeg(ctx, port);
    if (leg_ != previous_leg && tracker.inContact()) {
      // The sweep reversed: what this leg found is done (its contacts now
      // unwrap and their lines lose the angle that located them).
      book.fixActive(ctx, port, "sweep reversed");
      book.endChain();
      tracker.leaveContact();
      tracker.awaitRelease(true);  // no new contact before the DLO has left these
    }
    return Result::kRunning;
  }
  book.fixActive(ctx, port, "search done");
  classifyContacts(ctx, pipeline_.slot_pairing_m, book, port);
  return Result::kDone;
}

}  // namespace capstan::engine
