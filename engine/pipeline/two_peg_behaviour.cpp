#include "engine/pipeline/two_peg_behaviour.h"

#include "engine/model/dlo_graph.h"
#include "engine/pipeline/contact_geometry.h"
#include "engine/primitives/circle_around.h"

#include <algorithm>
#include <cstdio>
#include <numbers>

namespace capstan::engine {
namespace {
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
// How far (a fraction of theta_d) a C stopped near the tension limit turns back.
constexpr double kBackOffFraction = 0.25;

std::string degText(double rad) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.0f deg", rad * kRadToDeg);
  return buf;
}

int fixedCount(const ContactBook& book) {
  int n = 0;
  for (const ContactRecord& rec : book.contacts) n += rec.fixed ? 1 : 0;
  return n;
}
}  // namespace

std::string TwoPegBehaviour::stateName() const {
  if (index_ >= moves_.size()) return "two pegs";
  const Move& st = moves_[index_];
  if (!st.arm) return "two pegs: estimate the peg left (eq. 5)";
  return std::string("two pegs: ") + (*st.arm == Arm::kRight ? "right" : "left") + " arm " +
         (st.angle_rad > 0 ? "forwards" : "backwards") + (st.back_off ? " (C, off the tension limit)" : " (C)");
}

void TwoPegBehaviour::start(const TickContext& ctx, int leg, ContactTracker& tracker, ContactBook& book, MotionPort& port) {
  // p_i as the monitor accepted it (the peg met first): the arms circle it.
  pivot_B_ = book.mon.accepted().value_or(book.active >= 0 ? book.contacts[book.active].estimate_B
                                                           : Eigen::Vector3d(0.5 * (ctx.X_R.translation() +
                                                                                    ctx.X_L.translation())));
  // What was estimated leans on both pegs: not a feature point. Unless it
  // was a peg of its own that the others joined (keepFirstPeg): what the
  // test saw is kept for that.
  first_.reset();
  if (const ContactRecord* rec = book.activeRecord(); rec && rec->converged && book.mon.accepted()) {
    if (const FeaturePoint* fp = port.graph().find(rec->point_id)) {
      first_ = FirstEstimate{*rec, *fp, book.pointOf(*rec), ctx.X_R.translation(), ctx.f_R_B, ctx.X_L.translation(),
                             ctx.f_L_B};
    }
  }
  book.discardActive(port);
  tracker.leaveContact();
  first_record_ = book.contacts.size();
  pressed_.reset();
  using M = Move;
  // The paper turns both arms by theta_d. Ours: the arm whose span turns
  // off the pegs (backwards where a forward leg met them: L first, then R
  // in the mirror; forwards where a backward leg did) circles only
  // two_peg_leave. On a hook's two slots met at once (each slot's near
  // post) theta_d swung that span onto the slot's far post, 16 to 26 mm
  // behind: two_peg_leave_deg / method.md "Two pegs at once". A peg is
  // left as soon as its span turns off it at all.
  const double press = pipeline_.theta_d_rad, leave = pipeline_.two_peg_leave_rad;
  const double a_R = leg > 0 ? press : leave, a_L = leg > 0 ? leave : press;  // the first hold: R forwards, L backwards
  press_arm_ = leg > 0 ? Arm::kRight : Arm::kLeft;
  moves_ = {M{Arm::kRight, +a_R}, M{Arm::kLeft, -a_L}, M{std::nullopt, 0.0},
            M{Arm::kRight, -(press + leave)}, M{Arm::kLeft, +(press + leave)}, M{std::nullopt, 0.0},
            M{Arm::kRight, +a_L}, M{Arm::kLeft, -a_R}};
  // Each C may be followed by one back-off off the tension limit (step):
  // the room for them is taken here, so that step never allocates.
  moves_.reserve(2 * moves_.size());
  book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, -1,
                   "two pegs: R forwards and L backwards by " + degText(a_R) + " and " + degText(a_L) + " about " + mmText(pivot_B_) +
                       ", estimate, then the mirror");
  port.abort("two pegs at once");
  index_ = 0;
  startMove(ctx, tracker, book, port);
}

TwoPegBehaviour::Result TwoPegBehaviour::startMove(const TickContext& ctx, ContactTracker& tracker,
                                                   ContactBook& book, MotionPort& port) {
  move_t0_ = ctx.t_s;
  turn_back_.disarm();
  fixed_at_start_ = fixedCount(book);
  if (index_ >= moves_.size()) {
    mergeOneWrap(ctx, book, port);
    keepFirstPeg(ctx, book, port);
    // Algorithm 3, line 11: the search goes on from the recovery pose; the
    // DLO still lies on the two pegs just estimated.
    tracker.leaveContact();
    tracker.awaitRelease(true);
    tracker.resetQuiet();
    tracker.watchKnownContacts();
    return Result::kResume;
  }
  const Move& st = moves_[index_];
  if (!st.arm && beforeFirstHold() && pressedSoFar() && pipeline_.two_peg_skip_pressed) {
    // Ours (stop 40): the first hold after a C that stopped near the
    // tension limit is skipped. C keeps the mover's span at its tension
    // about p_i; the tension rose to the limit because the pressed span met
    // a contact the test had not seen (the simulated truth: one contact
    // touched at the test, two or three in the hold), and the hold, leaning
    // on two, fixed their lines' crossing: 28 to 33 mm off every peg on
    // pegs cells 14, 24 and 37 of generator seed 19 and 12 of seed 20.
    // The mirror goes on; the contact pressed on is the search's to meet.
    book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, -1,
                     "two pegs: a C stopped near the tension limit, its span pressed on a contact the test had not "
                     "seen: the hold would lean on two, skipped; the mirror goes on");
    return endHold(ctx, tracker, book, port);  // nothing estimated yet: it only moves on
  }
  if (!st.arm) {
    // Estimate again from here, holding still (Algorithm 3, line 11).
    book.est.reset();
    book.mon.reset();
    tracker.leaveContact();
    tracker.awaitRelease(false);
    tracker.resetQuiet();
    return Result::kRunning;
  }
  // Primitive C about p_i, the other arm holding its pose, the mover its
  // span's tension.
  CircleAroundParams c;
  c.mover = *st.arm;
  c.center_B = pivot_B_;
  const Eigen::Vector3d r = ctx.pose(c.mover).translation() - pivot_B_;
  const double ccw_x = -r.y();  // x of z_B x r: where the counterclockwise tangent points
  c.angle_rad = (ccw_x >= 0.0 ? 1.0 : -1.0) * st.angle_rad;
  c.angular_speed_rad_s = pipeline_.circle_speed_rad_s;
  c.tension_N = pipeline_.tension_N;
  port.run(std::make_unique<CircleAround>(c));
  return Result::kRunning;
}

bool TwoPegBehaviour::beforeFirstHold() const {
  const auto done = moves_.begin() + static_cast<std::ptrdiff_t>(index_);
  return std::none_of(moves_.begin(), done, [](const Move& m) { return !m.arm; });
}

bool TwoPegBehaviour::pressedSoFar() const {
  // A C that stops near the tension limit is followed by its back-off (a
  // back-off that stops there too adds none): the moves made so far say it.
  const auto done = moves_.begin() + static_cast<std::ptrdiff_t>(index_);
  return std::any_of(moves_.begin(), done, [](const Move& m) { return m.back_off; });
}

std::vector<std::size_t> TwoPegBehaviour::fixedByThisManoeuvre(const ContactBook& book) const {
  std::vector<std::size_t> fixed;
  for (std::size_t i = first_record_; i < book.contacts.size(); ++i) {
    if (book.contacts[i].fixed) fixed.push_back(i);
  }
  return fixed;
}

void TwoPegBehaviour::mergeOneWrap(const TickContext& ctx, ContactBook& book, MotionPort& port) const {
  if (book.active >= 0) return;
  const std::vector<std::size_t> fixed = fixedByThisManoeuvre(book);
  if (fixed.size() != 2) return;
  ContactRecord& keep = book.contacts[fixed[0]];
  const ContactRecord& other = book.contacts[fixed[1]];
  // A post thicker than the DLO's bend at first contact wraps it over an
  // arc: each hold of the manoeuvre then leaves the DLO on the same post,
  // and eq. (5)'s lines, tangent to it on either side, cross at two points
  // up to about two radii (the post's and the DLO's) apart, as the probe's
  // do round a wrapped post: within 2 T_c1. Two posts that close, met at
  // once, are a hook's slot, and the DLO bends through it in an S (its
  // turns opposite, each beyond the contact angle). On the tuning cells
  // (generator seed 1) pegs of 11 to 15 mm met as two pegs gave two points
  // 21 to 23 mm apart.
  const TwoBends t = twoBends(ctx.X_R.translation(), keep.estimate_B, other.estimate_B, ctx.X_L.translation());
  const bool one = oneWrap(t, 2.0 * estimator_.T_c1_m, pipeline_.contact_angle_rad);
  char buf[256];
  std::snprintf(buf, sizeof buf, "two pegs: %s and %s, %.0f mm apart, the DLO turning %.1f and %.1f deg%s",
                mmText(keep.estimate_B).c_str(), mmText(other.estimate_B).c_str(), 1e3 * t.chord_m,
                t.at_right * kRadToDeg, t.at_left * kRadToDeg,
                one ? " (no S): one post seen from its two sides, one point at their midpoint" : ": two posts");
  if (!one) {
    book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, -1, buf);
    return;
  }
  const Eigen::Vector3d surface = 0.5 * (keep.surfaceB() + other.surfaceB());
  keep.estimate_B = 0.5 * (keep.estimate_B + other.estimate_B);
  keep.surface_offset_B = surface - keep.estimate_B;
  if (FeaturePoint* fp = port.graph().find(keep.point_id)) {
    fp->p_B = keep.estimate_B;
    fp->surface_B = surface;
  }
  port.graph().remove(other.point_id);
  book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, keep.point_id, buf);
  book.contacts.erase(book.contacts.begin() + static_cast<std::ptrdiff_t>(fixed[1]));
}

void TwoPegBehaviour::keepFirstPeg(const TickContext& ctx, ContactBook& book, MotionPort& port) {
  if (!first_ || book.active >= 0) return;
  const std::vector<std::size_t> fixed = fixedByThisManoeuvre(book);
  if (fixed.size() != 2) return;
  // Copies: the record kept is inserted into book.contacts below.
  const Eigen::Vector3d a = book.contacts[fixed[0]].estimate_B, b = book.contacts[fixed[1]].estimate_B;
  const int id_a = book.contacts[fixed[0]].point_id, id_b = book.contacts[fixed[1]].point_id;
  // Three pegs in a row, the middle one met first: the estimate converged
  // on it alone, then an outer peg joined within W and the test dropped it
  // as two pegs' crossing; the manoeuvre found the two outer ones, and the
  // middle one, which neither wrist's line passes while the DLO lies on all
  // three, was never estimated again (pegs cells 29 and 48 of generator
  // seed 19, 34 of seed 18: the first estimate 1 to 5 mm off the peg).
  // Two pegs' crossing is where the lines through them meet: at the test
  // each wrist's line passed one of the points the manoeuvre fixed, a
  // different one. At a peg of its own, between them along the DLO, the
  // line of the span the outer peg did not join passes neither.
  const FirstEstimate& f = *first_;
  const Eigen::Vector3d& p = f.point_B;
  const double near_m = 0.25 * estimator_.T_c1_m;
  const auto passes = [&](const Eigen::Vector3d& o, const Eigen::Vector3d& force, const Eigen::Vector3d& c) {
    return lineOffset(force, c - o).passesWithin(near_m);
  };
  const bool crossing = (passes(f.p_R, f.f_R, a) && passes(f.p_L, f.f_L, b)) ||
                        (passes(f.p_R, f.f_R, b) && passes(f.p_L, f.f_L, a));
  if (crossing) return;
  // And it stayed while the grippers moved on (the drift test fires at the
  // first drift): a crossing of lines through pegs 2 T_c1 or more away
  // moves with them. On the logged runs of generator seeds 4 and 17 to 19
  // the eight first estimates 29 mm or more from every contact drifted
  // past the test within 1 to 8 mm of travel; the three middle pegs stayed
  // through 13 to 15 mm. T_c1 / 2 (10 mm). Without it the rule kept an
  // estimate 45 mm off the one peg it lay on, 3 mm after convergence (pegs
  // cell 3 of tuning seed 4).
  const double travel_m = std::max((f.p_R - f.rec.p_R_at_convergence_B).norm(),
                                   (f.p_L - f.rec.p_L_at_convergence_B).norm());
  if (travel_m < 0.5 * estimator_.T_c1_m) return;
  const Eigen::Vector3d u = (f.p_L - f.p_R).normalized();
  const double s = (p - f.p_R).dot(u), s_a = (a - f.p_R).dot(u), s_b = (b - f.p_R).dot(u);
  if (s <= std::min(s_a, s_b) || s >= std::max(s_a, s_b)) return;
  // Not a known contact again (round its wrap: 2 T_c1, as the tracker's).
  for (const ContactRecord& c : book.contacts) {
    if (c.fixed && (c.estimate_B - p).norm() < 2.0 * estimator_.T_c1_m) return;
  }
  ContactRecord rec = f.rec;
  rec.estimate_B = p;
  rec.fixed = true;
  rec.fixed_s = ctx.t_s;
  FeaturePoint fp = f.point;
  fp.p_B = p;
  fp.surface_B = rec.surfaceB();
  fp.fixed = true;
  // In its place along the DLO: between the two points just fixed where
  // they are neighbours in the graph, else by its projection on the
  // grippers' line among the points between the grippers.
  DloGraph& g = port.graph();
  std::optional<int> id = g.insertBetween(id_a, id_b, fp);
  if (!id) id = g.insertBetween(id_b, id_a, fp);
  if (!id) id = g.insertAlong(f.p_R, u, fp);
  if (!id) return;
  rec.point_id = *id;
  // Where it was in the book (the order the contacts were met, which the
  // classification's slot pairing reads).
  book.contacts.insert(book.contacts.begin() + static_cast<std::ptrdiff_t>(first_record_), rec);
  char moved[32];
  std::snprintf(moved, sizeof moved, "%.0f mm", 1e3 * travel_m);
  book.events.push(PipelineEvent::Kind::kFixed, ctx.t_s, rec.point_id,
                   "two pegs: the first estimate " + mmText(p) + " kept, fixed: it stayed while the grippers moved " +
                       moved + ", and at the test the wrists' lines did not each pass one of " + mmText(a) + " and " +
                       mmText(b) + ", so it was a peg of its own between them, not their crossing");
  first_.reset();
}

TwoPegBehaviour::Result TwoPegBehaviour::step(const TickContext& ctx, const SearchBehaviour& search,
                                              ContactTracker& tracker, ContactBook& book, MotionPort& port) {
  if (index_ >= moves_.size()) return Result::kRunning;
  const Move& st = moves_[index_];
  if (st.arm) {
    if (*st.arm == press_arm_ && beforeFirstHold()) addPressedLine(ctx);
    // As a search leg does (ours): C stops before the tension limit would
    // stop it and end the run, and the manoeuvre goes on from there. Two of
    // 64 tuning runs failed on the limit in the mirror's C. The stopped C
    // is dropped with it: left as the active primitive, failed, through a
    // hold (which runs none) the pipeline would end the run on it.
    if (turn_back_.due(ctx, port, pipeline_.turn_back_fraction)) {
      port.abort("tension near the limit");
      port.run(nullptr);
      // Ours: the mover first turns back by a quarter of theta_d, so that
      // neither the hold nor the next C starts at the limit. Stopped there,
      // the arms held still (position control) while the DLO pulled 5.6 to
      // 5.9 N against a 6 N limit for the whole 2 W hold, and the next C
      // failed on its first tick (pegs cell 11 of generator seed 6). A
      // back-off that itself reaches the limit just stops (it turns the
      // same span the other way).
      const bool back_off = !st.back_off;
      book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, -1,
                       back_off ? "two pegs: tension near the limit, C stops there and turns back a quarter of "
                                  "theta_d; the manoeuvre goes on"
                                : "two pegs: tension near the limit, the back-off stops there");
      if (back_off) {
        const double back_rad = kBackOffFraction * pipeline_.theta_d_rad;
        const Move back{st.arm, st.angle_rad > 0.0 ? -back_rad : back_rad, true};
        moves_.insert(moves_.begin() + static_cast<std::ptrdiff_t>(index_) + 1, back);
      }
      ++index_;
      return startMove(ctx, tracker, book, port);
    }
    if (primitiveEnded(port)) {
      ++index_;
      return startMove(ctx, tracker, book, port);
    }
    return Result::kRunning;
  }
  tracker.step(ctx, search.trackerMode(false, false), book, port);
  // The peg left, accepted and refined for a while (or given up after 2 W),
  // is fixed before the arms move on.
  const bool accepted = book.active >= 0 && book.contacts[book.active].converged;
  const bool refined = accepted && ctx.t_s - book.contacts[book.active].converged_s > pipeline_.two_peg_refine_s;
  // Ours: the peg left converged where a contact of this leg already is (the
  // tracker said "the same contact again" and dropped it; in contact with
  // no record is only that, as a contact is met with its record): the DLO lies on a
  // known contact, and holding still for the rest of 2 W adds nothing. On a
  // hook's post met as two pegs the mirror leaves the DLO on the same post;
  // each such hold cost 5 to 6 s of a run's budget (4 of 64 tuning runs
  // timed out with two of them).
  // Likewise once the hold fixed its peg and the tracker, seeing the
  // estimate move on, opened another record (a "new contact" while the arms
  // hold still): the peg is in the graph, and the new record never
  // converged in the tuning runs before 2 W.
  // Ours: its estimate converged behind a gripper (the tracker's gate): the
  // hold leans on two contacts, neither the post an earlier hold fixed, and
  // holding on for 2 W only converges there again.
  const bool two_contacts = book.active >= 0 && tracker.behindGripperSeen();
  const bool seen_again = book.active < 0 && tracker.inContact();
  const bool fixed_one = fixedCount(book) > fixed_at_start_;
  if (refined || seen_again || fixed_one || two_contacts || ctx.t_s - move_t0_ > 2.0 * estimator_.W_s) {
    return endHold(ctx, tracker, book, port);
  }
  if (chainOffFixed(ctx, tracker, book)) return Result::kProbe;
  return Result::kRunning;
}

void TwoPegBehaviour::addPressedLine(const TickContext& ctx) {
  // The lines eq. (5) takes (ContactTracker::estimate): through the point
  // the wrist's torque puts them at, moved by the elastica's offset.
  const SpanLines lines =
      spanLines(ctx, pivot_B_, model_.weightPerLength_N_per_m(), model_.bending_stiffness_Nm2, estimator_);
  const bool right = press_arm_ == Arm::kRight;
  const Eigen::Vector3d& f = right ? lines.f_R : lines.f_L;
  if (f.norm() < model_.taut_tension_N) return;
  pressed_.add(f.normalized(), right ? lines.o_R : lines.o_L);
}

bool TwoPegBehaviour::firstHoldOnTwo(const TickContext& ctx, ContactBook& book) const {
  if (!pipeline_.two_peg_hold_check || !beforeFirstHold()) return false;
  // A point the tracker fixed itself during the hold (a new contact's jump)
  // is not checked: only the one the hold fixes as it ends.
  const ContactRecord* rec = book.activeRecord();
  if (!rec || !rec->converged || rec->fixed) return false;
  const std::optional<Eigen::Vector3d> c = pressed_.crossing();
  if (!c || pressed_.lines() < 2 || !(pressed_.spread_rad() > pipeline_.triangulation_spread_rad)) return false;
  // Ours (stop 42): the pressing arm's C turns its span about the contact
  // it leans on, so each of that wrist's lines over the C passes through
  // it, and their least-squares crossing is that contact (as the near
  // lines' triangulation of a chained one). Left on that peg alone, the
  // DLO gives eq. (5) the same point. Still on the peg the leaving span was
  // to turn off, its two lines cross off both pegs: on the first holds of
  // the tuning cells and generator seed 21 (stop 41's code, the distances
  // logged), the 161 holds whose point was a contact's lay 0.2 to 31 mm
  // from the crossing (95 % within 7.8 mm, 6 beyond 10), the 10 that fixed
  // a point matching none 8.8 to 44 mm (9 beyond 10): the two overlap, and
  // T_c1 / 2 (as keepFirstPeg's travel) drops the few right holds beyond
  // it too (docs/method.md "Two pegs at once"). The mirror's holds are not
  // checked: each arm turns 30 deg across where the pegs were met, a hook's
  // span passing from one post of its slot to the other on the way, and
  // its right holds lay 0.8 to 87 mm from the crossing. The pressing spans
  // turned 15 to 42 deg; under triangulation_spread the crossing says
  // nothing.
  const Eigen::Vector3d x = book.pointOf(*rec);
  const double off_m = (*c - x).head<2>().norm();
  if (off_m <= 0.5 * estimator_.T_c1_m) return false;
  char buf[320];
  std::snprintf(buf, sizeof buf,
                "two pegs: the hold's point %s is %.0f mm from %s, where the %s span's lines crossed as its C turned "
                "them %.0f deg: the DLO leans on two contacts, not fixed; the mirror goes on",
                mmText(x).c_str(), 1e3 * off_m, mmText(*c).c_str(), press_arm_ == Arm::kRight ? "right" : "left",
                pressed_.spread_rad() * kRadToDeg);
  book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, -1, buf);  // its point is dropped
  return true;
}

TwoPegBehaviour::Result TwoPegBehaviour::endHold(const TickContext& ctx, ContactTracker& tracker, ContactBook& book,
                                                 MotionPort& port) {
  if (firstHoldOnTwo(ctx, book)) {
    book.discardActive(port);
  } else {
    book.closeActive(ctx, port, "two pegs: the next move");
  }
  book.endChain();
  tracker.leaveContact();
  ++index_;
  return startMove(ctx, tracker, book, port);
}

TwoPegBehaviour::Result TwoPegBehaviour::afterProbe(const TickContext& ctx, ContactTracker& tracker,
                                                    ContactBook& book, MotionPort& port) {
  return endHold(ctx, tracker, book, port);  // a probe is only asked for in a hold (chainOffFixed)
}

bool TwoPegBehaviour::chainOffFixed(const TickContext& ctx, ContactTracker& tracker, ContactBook& book) const {
  const ContactRecord* rec = book.activeRecord();
  if (pipeline_.probe_turn_rad <= 0.0 || !rec || rec->converged || book.last_fixed || !tracker.inContact()) {
    return false;
  }
  if (!bothTaut(ctx.f_R_B, ctx.f_L_B, pipeline_.tension_N)) return false;
  // The last point an earlier hold of this manoeuvre fixed.
  const ContactRecord* fixed = nullptr;
  for (std::size_t i = first_record_; i < book.contacts.size(); ++i) {
    if (book.contacts[i].fixed) fixed = &book.contacts[i];
  }
  if (!fixed) return false;
  // A hook's two slots met at once: the mirror turns the DLO off the first
  // hold's post on one span only, and the other span still runs straight to
  // it. The DLO then lies on two posts, and eq. (5)'s two lines cross off
  // both, 10 to 45 cm away by a gripper, where the hold fixed a point that
  // matched nothing (9 of the 19 extra points of the failed tuning runs of
  // generator seeds 1 and 4, two-slot and mixed). The contact is on the
  // other span, past the known post: a chained one, which only the near
  // lines' turn locates (the length along them is 5 times magnified there).
  // Runs to it: its line passes the post within T_c1, the span lying on it
  // or on the slot's other post beside it (12 to 25 mm apart on the cells
  // the generator draws; the tuning holds passed the fixed post by 11 to
  // 17 mm, at about 5 deg). The other line passes it farther than T_c1.
  const auto on = [&](Arm arm) {
    return lineOffset(ctx.force(arm), fixed->estimate_B - ctx.pose(arm).translation())
        .passesWithin(estimator_.T_c1_m);
  };
  const bool on_R = on(Arm::kRight), on_L = on(Arm::kLeft);
  if (on_R == on_L) return false;
  // A slot's post may stand that near the far line with the DLO on one
  // post only (the paper's configuration 3: 11 and 14 mm), and then eq. (5)
  // is right. The lines leaning on two posts cross farther from the first
  // hold's post than a hook's two slots stand apart: over 5 T_c1 (100 mm;
  // 106 to 453 mm on the tuning holds that fixed a point off every post,
  // 62 to 94 mm where the hold's point was on one; the generator draws
  // slots 40 to 80 mm wide, configuration 3's crossings were 65 and 68 mm).
  const std::optional<Eigen::Vector3d> x =
      planarCrossing(ctx.X_R.translation(), ctx.f_R_B, ctx.X_L.translation(), ctx.f_L_B);
  if (x && (*x - fixed->estimate_B).head<2>().norm() < 5.0 * estimator_.T_c1_m) return false;
  const Arm near = on_R ? Arm::kLeft : Arm::kRight;
  const Eigen::Vector3d end = fixed->estimate_B;
  if (!tracker.chainActive(book, near, end, pivot_B_)) return false;
  book.events.push(PipelineEvent::Kind::kContactDetected, ctx.t_s, -1,
                   std::string("two pegs: the ") + (on_R ? "right" : "left") + " wrist's line runs to the post fixed at " +
                       mmText(end) + ": the contact is on the " + (near == Arm::kRight ? "right" : "left") +
                       " span past it (chained), for the probe");
  return true;
}

}  // namespace capstan::engine
