#include "engine/pipeline/probe_behaviour.h"

#include "engine/pipeline/contact_geometry.h"
#include "engine/primitives/circle_around.h"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <numbers>

namespace capstan::engine {
namespace {
constexpr double kRadToDeg = 180.0 / std::numbers::pi;
// The turn's path is checked and its lines predicted at this many points.
constexpr int kPlanSamples = 8;
// The gripper stays this far inside the workspace box on the turn [m]: C
// commands the circle, the force row moves it radially by a few mm.
constexpr double kWorkspaceMargin_m = 0.01;
// A gripper nearer the guess than this turns its line by little per mm of
// error in the guess: no turn there [m].
constexpr double kMinRadius_m = 0.02;
// The gripper's speed on the turn, in sweep speeds: the search's pace, which
// the relative force loop follows, twice over (the turn is short).
constexpr double kSpeedInSweeps = 2.0;
// Two spans: a turn on each at most.
constexpr std::size_t kMaxTurns = 2;
// A turn that has not gone on by this much round its circle within
// pipeline.probe_stall_s has stalled [rad] (0.5 deg: 0.04 s of the turn's
// motion at its 0.2 rad/s, 0.2 s with the gripper at 12 mm/s 250 mm from
// the contact, the farthest of the stalled turns on generator seed 25).
constexpr double kStallStep_rad = 0.5 / kRadToDeg;

const char* armName(Arm a) { return a == Arm::kRight ? "right" : "left"; }
}  // namespace

double ProbeBehaviour::Turn::angleMade(const TickContext& ctx) const {
  return angleAboutZ(center_B, start_B, ctx.pose(arm).translation());
}

std::optional<ProbePlan> planProbe(const std::vector<ProbeCandidate>& candidates, double turn_rad,
                                   double gripper_speed_m_s, double max_rate_rad_s, double dt_s,
                                   const SafetyLimits& limits) {
  std::optional<ProbePlan> best;
  if (turn_rad <= 0.0 || gripper_speed_m_s <= 0.0 || dt_s <= 0.0) return best;
  for (const ProbeCandidate& c : candidates) {
    const Eigen::Vector2d g = c.guess_B.head<2>();
    const Eigen::Vector2d b = c.gripper_B.head<2>() - g;  // the contact to the gripper
    const Eigen::Vector2d a = c.chain_end_B.head<2>() - g;  // the contact to the chain's end
    const double r = b.norm();
    if (r < kMinRadius_m) continue;
    // Turning b towards a bends the DLO more at the contact: it stays on it.
    const double sign = b.x() * a.y() - b.y() * a.x() >= 0.0 ? 1.0 : -1.0;
    const double omega = std::min(max_rate_rad_s, gripper_speed_m_s / r);
    const double ticks = turn_rad / (omega * dt_s);
    Eigen::Matrix2d info = c.information;
    bool inside = true;
    for (int k = 1; k <= kPlanSamples && inside; ++k) {
      const Eigen::Vector2d q = g + Eigen::Rotation2Dd(sign * turn_rad * k / kPlanSamples) * b;
      for (int i = 0; i < 2; ++i) {
        inside = inside && q[i] > limits.workspace_min_B_m[i] + kWorkspaceMargin_m &&
                 q[i] < limits.workspace_max_B_m[i] - kWorkspaceMargin_m;
      }
      const Eigen::Vector2d u = (g - q).normalized();
      info += (ticks / kPlanSamples) * (Eigen::Matrix2d::Identity() - u * u.transpose());
    }
    if (!inside) continue;
    const double lambda_min = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(info).eigenvalues()(0);
    if (!best || lambda_min > best->min_eigenvalue) {
      best = ProbePlan{c.arm, c.guess_B, sign * turn_rad, omega, lambda_min};
    }
  }
  return best;
}

std::string ProbeBehaviour::stateName() const {
  // A probe a two-peg hold asked for returns to that hold's pose.
  if (phase_ == Phase::kReturn) {
    return from_hold_ ? "probe: back to the two-peg hold (C)" : "probe: back to where the leg ended (C)";
  }
  if (turns_.empty()) return "probe";
  return std::string("probe: ") + armName(turns_.back().arm) + " span turns about the contact (C)";
}

void ProbeBehaviour::start(const TickContext& ctx, ContactTracker& tracker, ContactBook& book, MotionPort& port,
                           bool from_hold) {
  from_hold_ = from_hold;
  const ContactRecord* rec = book.activeRecord();
  key_ = rec ? rec->key : -1;
  detected_s_ = rec ? rec->detected_s : ctx.t_s;
  start_s_ = ctx.t_s;
  turns_.clear();
  phase_ = Phase::kTurn;
  if (!startTurn(ctx, tracker, book, port)) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  "probe: no turn fits the contact met at %.2f s (no point on a span the DLO's length reaches, or "
                  "outside the workspace)",
                  detected_s_);
    book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, -1, buf);
    phase_ = Phase::kReturn;
    // A leg that turned back on the tension left its A aborted (failed):
    // it must not stay the active primitive.
    port.run(nullptr);
  }
}

bool ProbeBehaviour::startTurn(const TickContext& ctx, ContactTracker& tracker, ContactBook& book, MotionPort& port) {
  if (turns_.size() >= kMaxTurns || !tracker.chainedPending(book)) return false;
  const std::optional<Arm> span = tracker.pendingSpan(book);
  std::vector<ProbeCandidate> candidates;
  for (Arm arm : {Arm::kRight, Arm::kLeft}) {
    if (span && *span != arm) continue;
    if (std::any_of(turns_.begin(), turns_.end(), [&](const Turn& t) { return t.arm == arm; })) continue;
    const auto guess = tracker.chainedGuess(ctx, book, arm);
    if (!guess) continue;
    candidates.push_back({arm, ctx.pose(arm).translation(), *guess, *book.chainEnd(arm),
                          tracker.nearInformation(book, arm)});
  }
  const SafetyLimits limits = ctx.safety ? *ctx.safety : SafetyLimits{};
  const auto plan = planProbe(candidates, pipeline_.probe_turn_rad, kSpeedInSweeps * pipeline_.sweep_speed_m_s,
                              pipeline_.circle_speed_rad_s, ctx.dt_s, limits);
  if (!plan) return false;
  CircleAroundParams c;
  c.mover = plan->arm;
  c.center_B = plan->center_B;
  c.angle_rad = plan->angle_rad;
  c.angular_speed_rad_s = plan->angular_speed_rad_s;
  c.tension_N = pipeline_.tension_N;
  // What the plan weighed: the span's lines since the contact was met (the
  // restart below drops them from the estimate, not from the plan).
  const double before = Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(tracker.nearInformation(book, plan->arm))
                            .eigenvalues()(0);
  port.run(std::make_unique<CircleAround>(c));
  // Ours: the turn's lines alone place the contact. Those from before it
  // pivoted about the chain's end as much as about the new contact (the
  // DLO met it near the leg's end, or the leg turned back on it), and
  // their crossing lay between the two: the filter, fed by it, crept from
  // there towards the contact at more than chain_max_drift and the turn
  // ended unconverged (mixed cell 33 of generator seed 21: the estimate 65
  // mm off the peg's contact as the turn began, 20 mm as it ended; the
  // turn's lines alone, recomputed from the log, crossed within 9 mm of it).
  if (pipeline_.probe_fresh_lines) tracker.restartNearLines(book, plan->arm);
  turns_.push_back(
      {plan->arm, plan->center_B, ctx.pose(plan->arm).translation(), plan->angular_speed_rad_s, 0.0, 0.0, ctx.t_s});
  turn_back_ = TurnBack(false);
  char buf[224];
  std::snprintf(buf, sizeof buf,
                "probe: the contact met at %.2f s is chained and not yet estimated; the %s span turns %.0f deg about "
                "%s (%s), the near lines' least information %.0f -> %.0f",
                detected_s_, armName(plan->arm), plan->angle_rad * kRadToDeg, mmText(plan->center_B).c_str(),
                span ? "the span the test chose" : "the span that adds the most", before, plan->min_eigenvalue);
  book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, -1, buf);
  return true;
}

bool ProbeBehaviour::stalled(const TickContext& ctx) {
  if (pipeline_.probe_stall_s <= 0.0 || turns_.empty()) return false;
  Turn& t = turns_.back();
  const double made = std::abs(t.angleMade(ctx));
  if (made >= t.gained_rad + kStallStep_rad) {
    t.gained_rad = made;
    t.gained_s = ctx.t_s;
  }
  return ctx.t_s - t.gained_s > pipeline_.probe_stall_s;
}

void ProbeBehaviour::stopTurn(const TickContext& ctx, MotionPort& port) {
  if (turns_.empty()) return;
  Turn& t = turns_.back();
  t.spanned_rad = t.angleMade(ctx);
  if (!primitiveEnded(port)) port.abort("probe: the turn ends");
  port.run(nullptr);  // an aborted C reports failed: it must not stay the active primitive
}

ProbeBehaviour::Result ProbeBehaviour::startReturn(MotionPort& port) {
  phase_ = Phase::kReturn;
  while (!turns_.empty()) {
    const Turn t = turns_.back();
    turns_.pop_back();
    if (std::abs(t.spanned_rad) < 1e-3) continue;
    CircleAroundParams c;
    c.mover = t.arm;
    c.center_B = t.center_B;
    c.angle_rad = -t.spanned_rad;
    c.angular_speed_rad_s = t.speed_rad_s;
    c.tension_N = pipeline_.tension_N;
    port.run(std::make_unique<CircleAround>(c));
    turn_back_ = TurnBack(false);
    return Result::kRunning;
  }
  return Result::kDone;
}

ProbeBehaviour::Result ProbeBehaviour::step(const TickContext& ctx, const SearchBehaviour& search,
                                            ContactTracker& tracker, ContactBook& book, MotionPort& port) {
  tracker.step(ctx, search.trackerMode(false, false), book, port);
  if (phase_ == Phase::kReturn) {
    if (turn_back_.due(ctx, port, pipeline_.turn_back_fraction)) {
      port.abort("probe: tension near the limit");
      port.run(nullptr);
    }
    return primitiveEnded(port) ? startReturn(port) : Result::kRunning;
  }
  const ContactRecord* rec = book.activeRecord();
  const bool same = rec && rec->key == key_;
  char buf[192];
  if (same && rec->converged && book.last_fixed) {
    // Lines tangent to a post the DLO wraps cross within about two of its
    // radii, the post's and the DLO's, of the post: up to 2 (15 + 4) mm on
    // the cells the generator draws, twice T_c1. A turn of the near span
    // made with no new contact on it (the leg's "new contact" was the wrap
    // of the chain's end: the DLO hooked on a post, pulled on) converges
    // there; seen on 3 of 64 tuning runs, 22 to 26 mm from the post's
    // estimate.
    const double from_end_m = (rec->estimate_B - *book.last_fixed).norm();
    if (from_end_m < 2.0 * estimator_.T_c1_m) {
      stopTurn(ctx, port);
      std::snprintf(buf, sizeof buf,
                    "probe: the contact met at %.2f s converged %.0f mm from the chain's end, within 2 T_c1: that "
                    "contact seen round its wrap, not a new one (dropped)",
                    detected_s_, 1e3 * from_end_m);
      book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, -1, buf);
      book.discardActive(port);  // its point was inserted as it converged
      return startReturn(port);
    }
  }
  if (same && rec->converged) {
    stopTurn(ctx, port);
    std::snprintf(buf, sizeof buf, "probe: the contact met at %.2f s converged %.1f s into the probe", detected_s_,
                  ctx.t_s - start_s_);
    book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, -1, buf);
    book.fixActive(ctx, port, "probe: converged");
    return startReturn(port);
  }
  if (!same || !tracker.inContact()) {
    stopTurn(ctx, port);
    std::snprintf(buf, sizeof buf, "probe: the contact met at %.2f s ended before it converged (%s)", detected_s_,
                  !tracker.inContact() ? "the DLO left it"
                  : book.active < 0    ? "the tracker dropped it: the same contact, or one round its wrap"
                                       : "another contact");
    book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, -1, buf);
    return startReturn(port);
  }
  const std::optional<Arm> span = tracker.pendingSpan(book);
  const bool ruled_out = span && !turns_.empty() && *span != turns_.back().arm;
  const bool near_limit = turn_back_.due(ctx, port, pipeline_.turn_back_fraction);
  const bool over = near_limit || ruled_out || primitiveEnded(port);
  // stalled() keeps the turn's progress: called on every running tick.
  const bool stall = !over && stalled(ctx);
  if (!over && !stall) return Result::kRunning;
  if (stall) {
    const Turn& t = turns_.back();
    std::snprintf(buf, sizeof buf,
                  "probe: the %s arm has not gone on round its turn for %.1f s, %.0f deg made: it no longer follows "
                  "C (its reach or its joints' limits), the turn ends there",
                  armName(t.arm), pipeline_.probe_stall_s, t.gained_rad * kRadToDeg);
    book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, -1, buf);
  }
  stopTurn(ctx, port);
  if (startTurn(ctx, tracker, book, port)) return Result::kRunning;
  std::snprintf(buf, sizeof buf, "probe: the contact met at %.2f s did not converge in %zu turn%s (%s)", detected_s_,
                turns_.size(), turns_.size() == 1 ? "" : "s",
                near_limit  ? "tension near the limit"
                : ruled_out ? "the other span, no turn left"
                : stall     ? "stalled"
                            : "turned in full");
  book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, -1, buf);
  return startReturn(port);
}

}  // namespace capstan::engine
