// ContactTracker against the contacts it already knows (ours): the watch
// of known contacts while the DLO lies on them with none in hand, the check
// of each span against its chain's end as a leg ends, and the probe's
// queries (chainedPending, pendingSpan, chainedGuess, nearInformation),
// which read the tracker's state and change none of it. The contact step
// itself is in contact_tracker.cpp.
#include "engine/pipeline/contact_tracker.h"

#include "engine/pipeline/contact_geometry.h"

#include <cmath>
#include <cstdio>
#include <numbers>

namespace capstan::engine {
namespace {
constexpr double kPi = std::numbers::pi;
}  // namespace

bool ContactTracker::openBentSpan(const TickContext& ctx, ContactBook& book, int leg) {
  if (book.active >= 0 || !in_contact_ || !book.chain_end_R || !book.chain_end_L || dlo_length_m_ <= 0.0 ||
      kind_ == EstimatorKind::kOneSensor) {
    return false;
  }
  struct Off {
    LineOffset line;
    bool bent = false;
  };
  const auto off = [&](Arm arm) {
    const Eigen::Vector3d& f = arm == Arm::kRight ? ctx.f_R_B : ctx.f_L_B;
    const Eigen::Vector3d p = ctx.pose(arm).translation();
    Off o;
    if (f.head<2>().norm() < 1e-9) return o;
    o.line = lineOffset(f, *book.chainEnd(arm) - p);
    // The line tangent to a wrapped post passes its estimate by a few mm
    // and turns off it by up to 1.5 deg (the watch): the watch's twice
    // new_contact_angle (3 deg) and half T_c1 say the DLO bends somewhere
    // else (mixed cell 18 of tuning seed 4: a peg bent the right span 3.8
    // deg, 12 mm, off the hook's post, the left line 1.4 deg, 4 mm).
    o.bent = !o.line.runsTo(2.0 * pipeline_.new_contact_angle_rad, 0.5 * estimator_.T_c1_m);
    // Nor when it passes within T_c1 / 4 of another contact in the graph:
    // the DLO lies on it (pegs cell 6 of the tuning seed: a peg estimated,
    // then met again as the same contact, was opened once more here and
    // gained a second point). Until stop 38 within the contact angle (4
    // deg) or T_c1 / 2: a hook's slot seen along the span has its other
    // post within that of the line to the post the span lies on (two-slot
    // cell 42 of generator seed 18 passed it at 8.8 mm and 2.9 deg, 18 mm
    // from it, and never estimated the post).
    for (const ContactRecord& c : book.contacts) {
      if (o.bent && c.converged && c.estimate_B != *book.chainEnd(arm) &&
          lineOffset(f, c.estimate_B - p).passesWithin(0.25 * estimator_.T_c1_m)) {
        o.bent = false;
      }
    }
    return o;
  };
  const Off r = off(Arm::kRight), l = off(Arm::kLeft);
  if (r.bent == l.bent) return false;
  const Arm side = r.bent ? Arm::kRight : Arm::kLeft;
  const Off& o = r.bent ? r : l;
  const Eigen::Vector3d end = *book.chainEnd(side);
  watch_.active = false;
  await_release_ = false;
  begin(ctx, book, leg);
  book.contacts[book.active].off_known = true;
  book.chain_side = side;
  book.last_fixed = end;
  char buf[224];
  std::snprintf(buf, sizeof buf,
                "as the leg ends the %s wrist's line passes the chain's end at %s by %.1f deg (%.0f mm): a contact "
                "met on that span while another was in hand",
                side == Arm::kRight ? "right" : "left", mmText(end).c_str(), o.line.angle_rad * 180.0 / kPi,
                1e3 * o.line.across_m);
  book.events.push(PipelineEvent::Kind::kContactDetected, ctx.t_s, -1, buf);
  return true;
}

std::optional<Arm> ContactTracker::spanTurningOff(const TickContext& ctx, const ContactBook& book,
                                                  double* angle_rad) const {
  // Without the DLO's length the bent test after the extension opens
  // nothing (openBentSpan), so the leg need not go on.
  if (book.active >= 0 || !in_contact_ || !book.chain_end_R || !book.chain_end_L || dlo_length_m_ <= 0.0 ||
      kind_ == EstimatorKind::kOneSensor) {
    return std::nullopt;
  }
  // The smallest angle the wrist's line passes the known contacts ahead by
  // (-1: it runs to one of them, within new_contact_angle or T_c1 / 4, or
  // none lies ahead).
  const auto least = [&](Arm arm) {
    const Eigen::Vector3d& f = arm == Arm::kRight ? ctx.f_R_B : ctx.f_L_B;
    const Eigen::Vector3d p = ctx.pose(arm).translation();
    if (f.head<2>().norm() < 1e-9) return -1.0;
    double angle = -1.0;
    const auto pass = [&](const Eigen::Vector3d& q) {
      const LineOffset o = lineOffset(f, q - p);
      if (o.along_m <= 0.0) return true;
      if (o.runsTo(pipeline_.new_contact_angle_rad, 0.25 * estimator_.T_c1_m)) return false;
      angle = angle < 0.0 ? o.angle_rad : std::min(angle, o.angle_rad);
      return true;
    };
    if (!pass(*book.chainEnd(arm))) return -1.0;
    for (const ContactRecord& c : book.contacts) {
      if (c.converged && !pass(c.estimate_B)) return -1.0;
    }
    return angle;
  };
  const double a_R = least(Arm::kRight), a_L = least(Arm::kLeft);
  if (a_R < 0.0 && a_L < 0.0) return std::nullopt;
  if (angle_rad) *angle_rad = std::max(a_R, a_L);
  return a_R > a_L ? Arm::kRight : Arm::kLeft;
}

bool ContactTracker::chainActive(ContactBook& book, Arm near, const Eigen::Vector3d& end,
                                 const Eigen::Vector3d& hint) {
  ContactRecord* rec = book.activeRecord();
  if (!rec || rec->converged || !in_contact_ || dlo_length_m_ <= 0.0 || kind_ == EstimatorKind::kOneSensor) {
    return false;
  }
  rec->off_known = true;
  rec->near_lines_only = triangulate_;
  rec->probe_hint_B = hint;
  book.chain_end_R = end;
  book.chain_end_L = end;
  book.chain_side = near;
  book.last_fixed = end;
  window_ref_n_ = 0;
  tri_.reset();
  side_.pending = false;
  watch_.active = false;
  estimateAgain(book, false);
  return true;
}

bool ContactTracker::chainedPending(const ContactBook& book) const {
  const ContactRecord* rec = book.activeRecord();
  return in_contact_ && rec && !rec->converged && book.chain_end_R && book.chain_end_L &&
         kind_ != EstimatorKind::kOneSensor;
}

std::optional<Arm> ContactTracker::pendingSpan(const ContactBook& book) const {
  if (!chainedPending(book) || side_.pending) return std::nullopt;
  return book.chain_side;
}

std::optional<Eigen::Vector3d> ContactTracker::chainedGuess(const TickContext& ctx, const ContactBook& book,
                                                            Arm span) const {
  if (dlo_length_m_ <= 0.0 || !book.chain_end_R || !book.chain_end_L) return std::nullopt;
  const Eigen::Vector3d& f_n = span == Arm::kRight ? ctx.f_R_B : ctx.f_L_B;
  if (f_n.norm() < 1e-6) return std::nullopt;
  const Eigen::Vector3d p_n = ctx.pose(span).translation();
  const Eigen::Vector3d p_far = ctx.pose(span == Arm::kRight ? Arm::kLeft : Arm::kRight).translation();
  const Eigen::Vector3d& end_near = *book.chainEnd(span);
  const Eigen::Vector3d& end_far = *book.chainEnd(span == Arm::kRight ? Arm::kLeft : Arm::kRight);
  const ContactRecord* rec = book.activeRecord();
  if (rec && rec->probe_hint_B) {
    // The two-peg manoeuvre's p_i leaned on both posts: the contact lies on
    // the near line about where it passes p_i (on two-slot cells 3 and 38 of
    // tuning seed 1, 13 mm and 5 mm off the post; the length put it 24 mm
    // from the gripper, 14 cm off).
    const double along = f_n.normalized().dot(*rec->probe_hint_B - p_n);
    if (along <= estimator_.T_c1_m) return std::nullopt;
    return Eigen::Vector3d(p_n + along * f_n.normalized());
  }
  // The DLO from the far gripper to the chain's near end runs straight
  // between the points it knows: what is left of its length reaches the
  // new contact and the near gripper.
  const double tension = 0.5 * (ctx.f_R_B.norm() + ctx.f_L_B.norm());
  const double left_m = stretchedLength(dlo_length_m_, tension, dlo_axial_stiffness_N_) - (p_far - end_far).norm() -
                        (end_far - end_near).norm();
  // A point the length puts within T_c1 of the near gripper is the length's
  // error more than the contact (the chain's legs nearly use it up), and no
  // probe could turn about it: a two-peg hold's chained contact on two-slot
  // cell 38 of tuning seed 1 had one 16 mm from the gripper, 17 cm from the
  // slot it lay on.
  if (auto p = lengthConstrainedPoint(p_n, f_n.normalized(), end_near, end_near, left_m);
      p && (*p - p_n).norm() > estimator_.T_c1_m) {
    return p;
  }
  // The known points' straight legs already use up the length (their
  // estimates' errors, the DLO wrapped on them): halfway along the near
  // span, the gripper circling some cm off the contact. C holds the span's
  // tension radially, so its line still pivots about the contact (mixed cell
  // 24 of the tuning seed: its chain's straight legs were 11 mm longer than
  // the DLO).
  const double along = f_n.normalized().dot(end_near - p_n);
  if (along <= 0.0) return std::nullopt;
  return Eigen::Vector3d(p_n + 0.5 * along * f_n.normalized());
}

Eigen::Matrix2d ContactTracker::nearInformation(const ContactBook& book, Arm span) const {
  if (!chainedPending(book)) return Eigen::Matrix2d::Zero();
  if (side_.pending) return (span == Arm::kRight ? side_.tri_R : side_.tri_L).planarInformation();
  return span == book.chain_side ? tri_.planarInformation() : Eigen::Matrix2d::Zero();
}

void ContactTracker::watchKnown(const TickContext& ctx, const Mode& mode, ContactBook& book) {
  const Eigen::Vector3d p_R = ctx.X_R.translation(), p_L = ctx.X_L.translation();
  if (!watch_.active) {
    // The known contact each span runs to: of those its wrist's pull points
    // at, the nearest (the DLO leaving the gripper meets it first; two pegs
    // stand nearly in line from a gripper). Pointed at: within the contact
    // angle, or its line passing within T_c1 / 2 of it (a near contact the
    // DLO wraps: its line, tangent to the post, passes the estimate by up
    // to a few mm, which is more than the contact angle within 10 cm; pegs
    // cell 7 of the tuning seed watched the far peg and took the near one
    // for a new contact).
    const Eigen::Vector3d* end_R = nullptr;
    const Eigen::Vector3d* end_L = nullptr;
    double near_R = 0.0, near_L = 0.0;
    const auto pointsAt = [&](const Eigen::Vector3d& f, const Eigen::Vector3d& to) {
      return lineRunsTo(f, to, pipeline_.contact_angle_rad, 0.5 * estimator_.T_c1_m);
    };
    for (const ContactRecord& c : book.contacts) {
      if (!c.converged || c.cls != FeatureClass::kUnilateral) continue;
      const double d_R = (c.estimate_B - p_R).norm(), d_L = (c.estimate_B - p_L).norm();
      if (pointsAt(ctx.f_R_B, c.estimate_B - p_R) && (!end_R || d_R < near_R)) end_R = &c.estimate_B, near_R = d_R;
      if (pointsAt(ctx.f_L_B, c.estimate_B - p_L) && (!end_L || d_L < near_L)) end_L = &c.estimate_B, near_L = d_L;
    }
    if (!end_R || !end_L) return;
    watch_ = Watch{};
    watch_.active = true;
    watch_.end_R = *end_R;
    watch_.end_L = *end_L;
  }
  const double a_R = signedPlanarAngle(ctx.f_R_B, watch_.end_R - p_R);
  const double a_L = signedPlanarAngle(ctx.f_L_B, watch_.end_L - p_L);
  double d_R = 0.0, d_L = 0.0;
  if (!watch_.turns.step(a_R, a_L, ctx.period_s(), &d_R, &d_L)) return;
  // Twice the span test's angle: a line tangent to a wrapped post turns off
  // the post's estimate by up to 1.5 deg as the DLO is pulled round it (the
  // span test's spurious decisions on hooks, tuning seed 1).
  const double turned = std::max(d_R, d_L);
  if (turned < 2.0 * pipeline_.new_contact_angle_rad || std::min(d_R, d_L) > 0.5 * turned) return;
  const Arm side = d_R > d_L ? Arm::kRight : Arm::kLeft;
  const Watch w = watch_;
  watch_.active = false;
  watch_allowed_ = false;
  in_contact_ = true;
  await_release_ = false;
  begin(ctx, book, mode.leg);
  book.contacts[book.active].off_known = true;
  book.chain_end_R = w.end_R;
  book.chain_end_L = w.end_L;
  book.chain_side = side;
  book.last_fixed = book.chainEnd(side);
  char buf[192];
  std::snprintf(buf, sizeof buf,
                "a new contact bent the %s span off the known contact at %s: its wrist's line turned %.1f deg, the "
                "other's %.1f deg",
                side == Arm::kRight ? "right" : "left", mmText(*book.last_fixed).c_str(), turned * 180.0 / kPi,
                std::min(d_R, d_L) * 180.0 / kPi);
  book.events.push(PipelineEvent::Kind::kContactDetected, ctx.t_s, -1, buf);
}

}  // namespace capstan::engine
