#include "engine/pipeline/route_behaviour.h"

#include "engine/primitives/align_to_point.h"
#include "engine/primitives/circle_around.h"
#include "engine/primitives/single_arm_move.h"

#include <cmath>

namespace capstan::engine {
namespace {
// E's alignment tolerance [rad] and time limit [s] (ours).
constexpr double kAlignTolerance_rad = 0.01;
constexpr double kAlignTimeout_s = 5.0;
// B's speed towards p_i [m/s], and the shortest approach worth making [m] (ours).
constexpr double kApproachSpeed_m_s = 0.01;
constexpr double kMinApproach_m = 0.005;
// The return is skipped when the leader is this close to the recovery pose
// about p_i [rad] (ours).
constexpr double kReturnTolerance_rad = 0.01;
}  // namespace

std::string RouteBehaviour::stateName() const {
  switch (phase_) {
    case Phase::kAlign: return "route: align with p_i (E)";
    case Phase::kApproach: return "route: towards p_i (B)";
    case Phase::kCircle: return "route: around p_i (C)";
    case Phase::kReturn: return "route: back to the recovery pose (C)";
  }
  return "route";
}

void RouteBehaviour::start(const TickContext& ctx, const SearchBehaviour& search, ContactTracker& tracker,
                           ContactBook& book, MotionPort& port) {
  ContactRecord& rec = book.contacts[book.active];
  rec.routed = true;
  pivot_B_ = book.pointOf(rec);
  // Algorithm 3's L, the gripper beyond p_i along the chain: the left one for
  // the first contact, the one whose span a chained contact bent after it.
  leader_ = book.last_fixed ? book.chain_side : Arm::kLeft;
  start_B_ = ctx.pose(leader_).translation();
  tracker.clearNewContactWhileRouting();
  leg_ = rec.sweep_leg;
  failure_.clear();
  port.abort("route about p_i");
  startPhase(Phase::kAlign, ctx, search, port);
}

RouteBehaviour::Result RouteBehaviour::startPhase(Phase phase, const TickContext& ctx, const SearchBehaviour& search,
                                                  MotionPort& port) {
  phase_ = phase;
  const PipelineParams& pp = pipeline_;
  const Eigen::Vector3d p = ctx.pose(leader_).translation();
  switch (phase) {
    case Phase::kAlign: {  // line 2: E towards p_i
      AlignToPointParams e;
      e.arm = leader_;
      e.target_B = pivot_B_;
      e.tolerance_rad = kAlignTolerance_rad;
      e.timeout_s = kAlignTimeout_s;
      port.run(std::make_unique<AlignToPoint>(e));
      break;
    }
    case Phase::kApproach: {  // line 2: B towards p_i, the other arm holding the DLO taut
      // Never closer than route_min_radius_m to p_i (ours: C needs a radius to circle on).
      const double room = (p - pivot_B_).head<2>().norm() - pp.route_min_radius_m;
      const double d = std::min(pp.route_approach_m, room);
      if (d < kMinApproach_m) return startPhase(Phase::kCircle, ctx, search, port);
      SingleArmMoveParams b;
      b.mover = leader_;
      b.target_B = pivot_B_;
      b.distance_m = d;
      b.speed_m_s = kApproachSpeed_m_s;
      b.tension_N = pp.tension_N;
      b.stop_on_extra_force = false;
      port.run(std::make_unique<SingleArmMove>(b));
      break;
    }
    case Phase::kCircle: {  // lines 3-4: C around p_i up to theta_max, the way A pushed the DLO
      start_B_ = p;         // starting-pose(L): where we come back to
      CircleAroundParams c;
      c.mover = leader_;
      c.center_B = pivot_B_;
      const Eigen::Vector3d r = p - pivot_B_;
      const double ccw_x = -r.y();  // x of z_B x r: where the counterclockwise tangent points
      c.angle_rad = (ccw_x >= 0.0 ? 1.0 : -1.0) * (search.leg() > 0 ? 1.0 : -1.0) * pp.theta_max_rad;
      c.angular_speed_rad_s = pp.circle_speed_rad_s;
      c.tension_N = pp.tension_N;
      port.run(std::make_unique<CircleAround>(c));
      break;
    }
    case Phase::kReturn: {  // line 19: C back to the recovery pose
      const double back = angleAboutZ(pivot_B_, p, start_B_);
      if (std::abs(back) < kReturnTolerance_rad) return Result::kResume;
      CircleAroundParams c;
      c.mover = leader_;
      c.center_B = pivot_B_;
      c.angle_rad = back;
      c.angular_speed_rad_s = pp.circle_speed_rad_s;
      c.tension_N = pp.tension_N;
      port.run(std::make_unique<CircleAround>(c));
      break;
    }
  }
  return Result::kRunning;
}

void RouteBehaviour::resume(const TickContext& ctx, const SearchBehaviour& search, ContactTracker& tracker,
                            ContactBook& book) {
  // Algorithm 2, line 14: i <- i + 1, the next contact from the propagated
  // force, once the search meets it again (the DLO still lies on p_i).
  if (tracker.newContactWhileRouting() && tracker.inContact() && book.last_fixed && book.active < 0) {
    tracker.begin(ctx, book, search.leg());
    book.contacts[book.active].sweep_leg = leg_;
  }
  tracker.clearNewContactWhileRouting();
}

RouteBehaviour::Result RouteBehaviour::step(const TickContext& ctx, const SearchBehaviour& search,
                                            ContactTracker& tracker, ContactBook& book, MotionPort& port) {
  tracker.step(ctx, search.trackerMode(false, true), book, port);
  const Primitive* p = port.active();
  if (tracker.newContactWhileRouting() && phase_ != Phase::kReturn) {
    port.abort("new contact");
    book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, -1, "new contact while routing: back to the recovery pose");
    return startPhase(Phase::kReturn, ctx, search, port);
  }
  if (p && p->status().state == PrimitiveState::kFailed) {
    if (phase_ == Phase::kReturn) {
      failure_ = "the return to the recovery pose failed: " + p->status().reason;
      return Result::kFailed;
    }
    book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, -1,
                     p->name() + " stopped (" + p->status().reason + "): back to the recovery pose");
    return startPhase(Phase::kReturn, ctx, search, port);
  }
  // As a search leg does (ours): C stops before the tension limit would.
  if (phase_ == Phase::kCircle && nearTensionLimit(ctx, port, pipeline_.turn_back_fraction)) {
    port.abort("tension near the limit");
    book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, -1,
                     "tension near the limit while circling: back to the recovery pose");
    return startPhase(Phase::kReturn, ctx, search, port);
  }
  if (!primitiveEnded(port)) return Result::kRunning;
  switch (phase_) {
    case Phase::kAlign: return startPhase(Phase::kApproach, ctx, search, port);
    case Phase::kApproach: return startPhase(Phase::kCircle, ctx, search, port);
    case Phase::kCircle:
      book.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, -1, "theta_max circled: back to the recovery pose");
      return startPhase(Phase::kReturn, ctx, search, port);
    case Phase::kReturn: return Result::kResume;
  }
  return Result::kRunning;
}

}  // namespace capstan::engine
