#include "engine/pipeline/pipeline.h"

#include "engine/engine.h"
#include "engine/model/frames.h"
#include "engine/model/tool_compensation.h"
#include "engine/primitives/align_to_point.h"
#include "engine/primitives/circle_around.h"
#include "engine/primitives/circle_fixture.h"
#include "engine/primitives/coordinated_move.h"
#include "engine/primitives/single_arm_move.h"

#include <Eigen/Cholesky>

#include <cmath>
#include <cstdio>
#include <numbers>

namespace capstan::engine {
namespace {

constexpr double kPi = std::numbers::pi;

double angleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double n = a.norm() * b.norm();
  if (n < 1e-12) return 0.0;
  return std::acos(std::clamp(a.dot(b) / n, -1.0, 1.0));
}

// The left wrist's force turning this far from the accepted contact means a
// new contact between them (ours; 5x the angle 10 mN of noise makes at 2 N).
constexpr double kNewContactAngle_rad = 0.026;  // 1.5 deg

// The smallest angle between the two lines of eq. (5) for a chained contact.
// Along the left line the length constraint magnifies a length error by
// 1 / (1 - cos angle): 17x at 20 deg.
constexpr double kMinCrossingAngle_rad = 0.35;  // 20 deg

// kTwoSensor (ours): the near wrist's lines must have turned this
// far about a chained contact before their crossing gives the propagated
// force its direction, and then the two lines of eq. (5) must cross at this
// angle (an error across the propagated line moves the crossing by
// 1 / sin angle along the near one: 6x at 10 deg).
constexpr double kMinTriangulationSpread_rad = 0.175;  // 10 deg
constexpr double kMinCrossingAngleTriangulated_rad = 0.175;  // 10 deg

// A search leg turns back when a wrist's force reaches this fraction of the
// tension limit (ours; configuration 1 peaks at 0.72 of it).
constexpr double kTurnBackFraction = 0.85;

// How long the peg left by the two-peg manoeuvre is refined after it is
// accepted before the arms move on [s] (ours).
constexpr double kTwoPegRefine_s = 1.0;

std::string mm(const Eigen::Vector3d& p) {
  char buf[80];
  std::snprintf(buf, sizeof buf, "[%.1f %.1f %.1f] mm", roundedMm(p.x()), roundedMm(p.y()), roundedMm(p.z()));
  return buf;
}

}  // namespace

std::string_view toString(PipelineEvent::Kind k) {
  using K = PipelineEvent::Kind;
  switch (k) {
    case K::kStarted: return "started";
    case K::kContactDetected: return "contact_detected";
    case K::kContactLost: return "contact_lost";
    case K::kConverged: return "converged";
    case K::kNewContact: return "new_contact";
    case K::kTwoPegs: return "two_pegs";
    case K::kFixed: return "fixed";
    case K::kClassified: return "classified";
    case K::kFixtureDetected: return "fixture_detected";
    case K::kRecovery: return "recovery";
    case K::kDone: return "done";
    case K::kFailed: return "failed";
    case K::kHeld: return "held";
  }
  return "?";
}

double roundedMm(double v_m) {
  const double v = std::round(v_m * 1e4) / 10.0;
  return v == 0.0 ? 0.0 : v;  // no "-0.0"
}

bool marksTheEstimate(PipelineEvent::Kind k) {
  using K = PipelineEvent::Kind;
  return k == K::kContactDetected || k == K::kConverged || k == K::kHeld || k == K::kFixed || k == K::kNewContact ||
         k == K::kTwoPegs || k == K::kRecovery || k == K::kClassified;
}

std::string_view toString(EstimatorKind k) {
  switch (k) {
    case EstimatorKind::kTwoSensor: return "two-sensor";
    case EstimatorKind::kOneSensor: return "one-sensor";
    case EstimatorKind::kTwoSensorLength: return "two-sensor-length";
  }
  return "?";
}

std::optional<EstimatorKind> parseEstimatorKind(std::string_view name) {
  for (EstimatorKind k : {EstimatorKind::kTwoSensor, EstimatorKind::kOneSensor, EstimatorKind::kTwoSensorLength}) {
    if (toString(k) == name) return k;
  }
  return std::nullopt;
}

std::string_view toString(PipelineParams::Motion m) { return m == PipelineParams::Motion::kRoute ? "route" : "search"; }

std::optional<PipelineParams::Motion> parseMotion(std::string_view name) {
  if (name == "search") return PipelineParams::Motion::kSearch;
  if (name == "route") return PipelineParams::Motion::kRoute;
  return std::nullopt;
}

Pipeline::Pipeline(const Params& params, EstimatorKind estimator)
    : params_(params),
      kind_(estimator == EstimatorKind::kTwoSensorLength ? EstimatorKind::kTwoSensor : estimator),
      est_(params.estimator),
      mon_(params.estimator),
      // The crossing of the near lines needs them to pivot about the new
      // contact, as the search's A makes them; routing's C wraps the DLO round
      // it and they pass beside it (configuration 1's peg 2: 7.1 16.4 mm with
      // the crossing, 2.4 3.2 with the length; README "The pipeline").
      triangulate_(estimator == EstimatorKind::kTwoSensor && params.pipeline.motion == PipelineParams::Motion::kSearch) {}

std::string Pipeline::stateName() const {
  switch (state_) {
    case State::kIdle: return "idle";
    case State::kTension: return "tension (A)";
    case State::kFixtureCheckLeft: return "fixture check, left arm (B)";
    case State::kFixtureCheckRight: return "fixture check, right arm (B)";
    case State::kLower: return "lower to peg height (A)";
    case State::kSweep: return "search back and forth (A)";
    case State::kTwoPegs: {
      if (two_peg_step_ >= two_peg_steps_.size()) return "two pegs";
      const TwoPegStep& st = two_peg_steps_[two_peg_step_];
      if (!st.arm) return "two pegs: estimate the peg left (eq. 5)";
      return std::string("two pegs: ") + (*st.arm == Arm::kRight ? "right" : "left") + " arm " +
             (st.turns > 0 ? "forwards" : "backwards") + " (C)";
    }
    case State::kRoute:
      switch (route_phase_) {
        case RoutePhase::kAlign: return "route: align with p_i (E)";
        case RoutePhase::kApproach: return "route: towards p_i (B)";
        case RoutePhase::kCircle: return "route: around p_i (C)";
        case RoutePhase::kReturn: return "route: back to the recovery pose (C)";
      }
      return "route";
    case State::kCircleCcw: return "circle the fixture counterclockwise (D)";
    case State::kCircleCw: return "circle the fixture clockwise (D)";
    case State::kDone: return "done";
    case State::kFailed: return "failed";
  }
  return "?";
}

std::vector<PipelineEvent> Pipeline::takeNewEvents() {
  std::vector<PipelineEvent> out(events_.begin() + static_cast<long>(events_taken_), events_.end());
  events_taken_ = events_.size();
  return out;
}

void Pipeline::event(PipelineEvent::Kind k, double t, int id, std::string text) {
  events_.push_back({k, t, id, std::move(text)});
}

void Pipeline::fail(const TickContext& ctx, const std::string& why) {
  state_ = State::kFailed;
  event(PipelineEvent::Kind::kFailed, ctx.t_s, -1, why);
}

bool Pipeline::nearTensionLimit(const TickContext& ctx, Engine& engine) const {
  const double limit_N = ctx.safety ? ctx.safety->max_tension_N : 0.0;
  const Primitive* p = engine.active();
  return limit_N > 0.0 && p && p->running() &&
         std::max(ctx.f_R_B.norm(), ctx.f_L_B.norm()) > kTurnBackFraction * limit_N;
}

bool Pipeline::primitiveEnded(Engine& engine) const {
  Primitive* p = engine.active();
  return p == nullptr || !p->running();
}

void Pipeline::enter(State s, const TickContext& ctx, Engine& engine) {
  state_ = s;
  state_t0_ = ctx.t_s;
  const PipelineParams& pp = params_.pipeline;
  switch (s) {
    case State::kTension: {
      // Take up the slack: a slow 1 cm descent while the relative loop pulls.
      CoordinatedMoveParams a;
      a.distance_m = 0.01;
      a.speed_m_s = 0.002;
      a.tension_N = pp.tension_N;
      engine.run(std::make_unique<CoordinatedMove>(a));
      break;
    }
    case State::kFixtureCheckLeft:
    case State::kFixtureCheckRight: {
      SingleArmMoveParams b;
      b.mover = s == State::kFixtureCheckLeft ? Arm::kLeft : Arm::kRight;
      // The mover moves away from the holder, which follows it (B keeps the
      // span between them): both move away from whatever lies beyond the
      // holder, so a fixture there pulls; back, and no drift is left.
      const Eigen::Vector3d away = ctx.pose(b.mover).translation() -
                                   ctx.pose(b.mover == Arm::kLeft ? Arm::kRight : Arm::kLeft).translation();
      b.direction_B = away.normalized();
      b.distance_m = pp.fixture_check_m;
      b.speed_m_s = 0.02;
      b.back_and_forth = 1;
      b.tension_N = pp.tension_N;
      b.extra_force_threshold_N = pp.extra_force_N;
      engine.run(std::make_unique<SingleArmMove>(b));
      break;
    }
    case State::kLower: {
      const double z = 0.5 * (ctx.X_R.translation().z() + ctx.X_L.translation().z());
      CoordinatedMoveParams a;
      a.distance_m = std::max(0.0, z - pp.search_height_m);
      a.speed_m_s = 0.02;
      a.tension_N = pp.tension_N;
      engine.run(std::make_unique<CoordinatedMove>(a));
      break;
    }
    case State::kSweep:
      startSweepLeg(ctx, engine);
      break;
    case State::kTwoPegs:
      two_peg_step_ = 0;
      startTwoPegStep(ctx, engine);
      break;
    case State::kCircleCcw:
    case State::kCircleCw: {
      CircleFixtureParams d;
      d.leader = leader_;
      d.center_B = center_;
      d.angular_speed_rad_s = pp.circle_speed_rad_s;
      d.tension_leader_N = d.tension_follower_N = pp.tension_N;
      d.angle_rad = s == State::kCircleCcw ? pp.theta_max_rad : -2.0 * pp.theta_max_rad;
      engine.run(std::make_unique<CircleFixture>(d));
      break;
    }
    case State::kDone:
      event(PipelineEvent::Kind::kDone, ctx.t_s, -1, "pipeline done");
      break;
    default:
      break;
  }
}

void Pipeline::step(const TickContext& ctx, const GroundTruth* truth, Engine& engine) {
  if (state_ == State::kIdle) {
    event(PipelineEvent::Kind::kStarted, ctx.t_s, -1, "pipeline started");
    enter(State::kTension, ctx, engine);
    return;
  }
  if (done()) return;
  Primitive* p = engine.active();
  // D and the route's motions end on a failure of their own (stepFixture, stepRoute).
  if (p && p->status().state == PrimitiveState::kFailed && state_ != State::kCircleCcw && state_ != State::kCircleCw &&
      state_ != State::kRoute) {
    fail(ctx, "primitive " + p->name() + " failed: " + p->status().reason);
    return;
  }
  switch (state_) {
    case State::kTension:
      if (primitiveEnded(engine)) enter(State::kFixtureCheckLeft, ctx, engine);
      break;
    case State::kFixtureCheckLeft:
    case State::kFixtureCheckRight: {
      auto* b = dynamic_cast<SingleArmMove*>(engine.active());
      if (b && b->extraForceDetected()) {
        const Eigen::Vector3d f_fix = ctx.force(Arm::kLeft) + ctx.force(Arm::kRight);  // eq. (1)
        // The fixture lies beyond the gripper its pull points past.
        leader_ = f_fix.dot(ctx.X_L.translation() - ctx.X_R.translation()) > 0.0 ? Arm::kLeft : Arm::kRight;
        center_ = ctx.pose(leader_).translation() + f_fix.normalized() * params_.pipeline.fixture_guess_m;
        FeaturePoint f;
        f.cls = FeatureClass::kFullyConstrained;
        f.p_B = center_;
        fixture_id_ = leader_ == Arm::kLeft ? engine.graph().append(f) : engine.graph().prepend(f);
        ContactRecord rec;
        rec.point_id = fixture_id_;
        rec.cls = FeatureClass::kFullyConstrained;
        rec.detected_s = ctx.t_s;
        contacts_.push_back(rec);
        active_ = static_cast<int>(contacts_.size()) - 1;
        est_.reset();
        mon_.reset();
        f_prev_ = ctx.force(leader_ == Arm::kLeft ? Arm::kRight : Arm::kLeft);
        event(PipelineEvent::Kind::kFixtureDetected, ctx.t_s, fixture_id_,
              std::string("extra force beyond the ") + (leader_ == Arm::kLeft ? "left" : "right") + " gripper");
        event(PipelineEvent::Kind::kClassified, ctx.t_s, fixture_id_, "F (fully constrained)");
        engine.abortPrimitive("fixture found");
        enter(State::kCircleCcw, ctx, engine);
      } else if (primitiveEnded(engine)) {
        enter(state_ == State::kFixtureCheckLeft ? State::kFixtureCheckRight : State::kLower, ctx, engine);
      }
      break;
    }
    case State::kLower:
      if (primitiveEnded(engine)) {
        sweep_index_ = 0;
        sweep_origin_x_m_ = 0.5 * (ctx.X_R.translation().x() + ctx.X_L.translation().x());
        enter(State::kSweep, ctx, engine);
      }
      break;
    case State::kSweep:
      stepSweep(ctx, truth, engine);
      break;
    case State::kTwoPegs:
      stepTwoPegs(ctx, truth, engine);
      break;
    case State::kRoute:
      stepRoute(ctx, truth, engine);
      break;
    case State::kCircleCcw:
    case State::kCircleCw:
      stepFixture(ctx, truth, engine);
      break;
    default:
      break;
  }
}

void Pipeline::startContact(const TickContext& ctx, Engine& engine, int leg) {
  (void)engine;
  ContactRecord rec;
  rec.sweep_leg = leg;
  rec.detected_s = ctx.t_s;
  contacts_.push_back(rec);
  active_ = static_cast<int>(contacts_.size()) - 1;
  est_.reset();
  mon_.reset();
  window_ref_n_ = 0;
  tri_A_.setZero();
  tri_b_.setZero();
  tri_u0_.setZero();
  tri_n_ = 0;
  tri_spread_rad_ = 0.0;
  event(PipelineEvent::Kind::kContactDetected, ctx.t_s, -1,
        std::string("contact while moving ") + (leg > 0 ? "forward" : "backward"));
}

Eigen::Vector3d Pipeline::pointOf(const ContactRecord& rec) const {
  // The monitor's accepted estimate, unless the point holds (the estimator
  // ran on under it as the DLO wrapped the contact).
  return rec.held ? rec.estimate_B : mon_.accepted().value_or(rec.estimate_B);
}

void Pipeline::fixActive(const TickContext& ctx, Engine& engine, const char* why) {
  if (active_ < 0) return;
  ContactRecord& rec = contacts_[active_];
  if (rec.converged && !rec.fixed) {
    rec.fixed = true;
    rec.fixed_s = ctx.t_s;
    rec.estimate_B = pointOf(rec);
    if (FeaturePoint* fp = engine.graph().find(rec.point_id)) {
      fp->p_B = rec.estimate_B;
      fp->fixed = true;
    }
    last_fixed_ = rec.estimate_B;
    event(PipelineEvent::Kind::kFixed, ctx.t_s, rec.point_id, std::string("p_i fixed at ") + mm(rec.estimate_B) + " (" + why + ")");
  }
  active_ = -1;
}

void Pipeline::trackError(const TickContext& ctx, const GroundTruth* truth) {
  (void)ctx;
  if (active_ < 0 || truth == nullptr || !truth->valid) return;
  ContactRecord& rec = contacts_[active_];
  if (!rec.converged || rec.fixed) return;
  if (rec.truth_index < 0) {
    // The element the estimate is nearest to at convergence.
    double best = 1e9;
    for (size_t i = 0; i < truth->contacts.size(); ++i) {
      const auto& c = truth->contacts[i];
      if (c.contact_ticks == 0 && c.cls != FeatureClass::kFullyConstrained) continue;
      const double d = (c.contact_mean_B - rec.estimate_B).norm();
      if (d < best) {
        best = d;
        rec.truth_index = static_cast<int>(i);
      }
    }
  }
  if (rec.truth_index >= 0 && rec.truth_index < static_cast<int>(truth->contacts.size())) {
    const ContactTruth& tc = truth->contacts[rec.truth_index];
    rec.error_sum_m += (rec.estimate_B - tc.contact_mean_B).cwiseAbs();
    ++rec.error_samples;
    rec.scored_estimates_B.push_back(rec.estimate_B);
    if (tc.in_contact || tc.cls == FeatureClass::kFullyConstrained) {
      rec.window_truth_sum_m += tc.contact_now_B;
      ++rec.window_truth_samples;
    }
  }
}

Eigen::Vector3d ContactRecord::windowMeanAbsErrorM() const {
  if (scored_estimates_B.empty() || window_truth_samples == 0) return Eigen::Vector3d::Constant(-1.0);
  const Eigen::Vector3d truth = window_truth_sum_m / static_cast<double>(window_truth_samples);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& p : scored_estimates_B) sum += (p - truth).cwiseAbs();
  return sum / static_cast<double>(scored_estimates_B.size());
}

Eigen::Vector3d ContactRecord::runningMeanAbsErrorM() const {
  if (error_samples == 0) return Eigen::Vector3d::Constant(-1.0);
  return error_sum_m / static_cast<double>(error_samples);
}

void Pipeline::startSweepLeg(const TickContext& ctx, Engine& engine) {
  // Leg k of the search goes from where the DLO is to x0 + d, x0 - d, x0:
  // forward, back past the start, and return (both sides of a slot).
  const PipelineParams& pp = params_.pipeline;
  const double targets[3] = {pp.sweep_distance_m, -pp.sweep_distance_m, 0.0};
  const double x = 0.5 * (ctx.X_R.translation().x() + ctx.X_L.translation().x());
  const double togo = sweep_origin_x_m_ + targets[std::clamp(sweep_index_, 0, 2)] - x;
  leg_ = sweep_index_ == 1 ? -1 : +1;
  CoordinatedMoveParams a;
  a.direction_B = Eigen::Vector3d::UnitX() * (togo >= 0.0 ? 1.0 : -1.0);
  a.distance_m = std::max(std::abs(togo), 1e-4);
  a.speed_m_s = pp.sweep_speed_m_s;
  a.tension_N = pp.tension_N;
  engine.run(std::make_unique<CoordinatedMove>(a));
}

void Pipeline::stepSweep(const TickContext& ctx, const GroundTruth* truth, Engine& engine) {
  stepContact(ctx, truth, engine);
  if (two_pegs_pending_) {
    startTwoPegs(ctx, engine);
    return;
  }
  // motion: route. Algorithm 3 once a contact converged: for the first of a
  // leg once W has passed (the two-peg test above ran its course while A went
  // on), for a chained one at once.
  if (params_.pipeline.motion == PipelineParams::Motion::kRoute && active_ >= 0 && in_contact_) {
    const ContactRecord& rec = contacts_[active_];
    if (rec.converged && !rec.routed && (last_fixed_ || ctx.t_s - rec.converged_s >= params_.estimator.W_s)) {
      startRoute(ctx, engine);
      return;
    }
  }
  // Ours: a leg turns back before the tension limit would stop A. With the
  // DLO wrapped on two posts of a two-peg hook the spans shorten faster than
  // the relative force loop follows and the tension climbs.
  if (nearTensionLimit(ctx, engine)) {
    engine.abortPrimitive("tension near the limit");
    event(PipelineEvent::Kind::kRecovery, ctx.t_s, -1, "tension near the limit: the search leg turns back");
  }
  if (!primitiveEnded(engine)) return;
  if (sweep_index_ < 2) {
    ++sweep_index_;
    const int previous_leg = leg_;
    startSweepLeg(ctx, engine);
    if (leg_ != previous_leg && in_contact_) {
      // The sweep reversed: what this leg found is done (its contacts now
      // unwrap and their lines lose the angle that located them).
      fixActive(ctx, engine, "sweep reversed");
      last_fixed_.reset();
      in_contact_ = false;
      await_release_ = true;  // no new contact before the DLO has left these
    }
    return;
  }
  fixActive(ctx, engine, "search done");
  classify(ctx, engine);
  enter(State::kDone, ctx, engine);
}

void Pipeline::startTwoPegs(const TickContext& ctx, Engine& engine) {
  two_pegs_pending_ = false;
  two_pegs_done_leg_ = sweep_index_ + 1;
  // p_i as the monitor accepted it (the peg met first): the arms circle it.
  pivot_B_ = mon_.accepted().value_or(active_ >= 0 ? contacts_[active_].estimate_B : Eigen::Vector3d(
                                                         0.5 * (ctx.X_R.translation() + ctx.X_L.translation())));
  // What was estimated leans on both pegs: not a feature point.
  if (active_ >= 0) {
    if (contacts_[active_].point_id >= 0) engine.graph().remove(contacts_[active_].point_id);
    contacts_.erase(contacts_.begin() + active_);
    active_ = -1;
  }
  in_contact_ = false;
  // Algorithm 3, lines 8-11: R forwards and L backwards by theta_d about p_i
  // turns the DLO off one peg; estimate the other. Ours, to estimate each
  // peg with both wrists' forces rather than one through the propagated
  // force: then the mirror (R backwards, L forwards by theta_d from where
  // the pegs were met) for the other peg, and back to that recovery pose.
  using S = TwoPegStep;
  two_peg_steps_ = {S{Arm::kRight, +1.0}, S{Arm::kLeft, -1.0}, S{std::nullopt, 0.0},
                    S{Arm::kRight, -2.0}, S{Arm::kLeft, +2.0}, S{std::nullopt, 0.0},
                    S{Arm::kRight, +1.0}, S{Arm::kLeft, -1.0}};
  event(PipelineEvent::Kind::kRecovery, ctx.t_s, -1,
        "two pegs: R forwards and L backwards by theta_d about " + mm(pivot_B_) + ", estimate, then the mirror");
  engine.abortPrimitive("two pegs at once");
  enter(State::kTwoPegs, ctx, engine);
}

void Pipeline::startTwoPegStep(const TickContext& ctx, Engine& engine) {
  state_t0_ = ctx.t_s;
  if (two_peg_step_ >= two_peg_steps_.size()) {
    // Algorithm 3, line 11: the search goes on from the recovery pose; the
    // DLO still lies on the two pegs just estimated.
    in_contact_ = false;
    await_release_ = true;
    quiet_ticks_ = 0;
    state_ = State::kSweep;
    startSweepLeg(ctx, engine);
    return;
  }
  const TwoPegStep& st = two_peg_steps_[two_peg_step_];
  if (!st.arm) {
    // Estimate again from here, holding still (Algorithm 3, line 11).
    est_.reset();
    mon_.reset();
    in_contact_ = false;
    await_release_ = false;
    quiet_ticks_ = 0;
    return;
  }
  // Primitive C about p_i, the other arm holding its pose, the mover its
  // span's tension.
  const PipelineParams& pp = params_.pipeline;
  CircleAroundParams c;
  c.mover = *st.arm;
  c.center_B = pivot_B_;
  const Eigen::Vector3d r = ctx.pose(c.mover).translation() - pivot_B_;
  const double ccw_x = -r.y();  // x of z_B x r: where the counterclockwise tangent points
  c.angle_rad = (ccw_x >= 0.0 ? 1.0 : -1.0) * st.turns * pp.theta_d_rad;
  c.angular_speed_rad_s = pp.circle_speed_rad_s;
  c.tension_N = pp.tension_N;
  engine.run(std::make_unique<CircleAround>(c));
}

void Pipeline::stepTwoPegs(const TickContext& ctx, const GroundTruth* truth, Engine& engine) {
  if (two_peg_step_ >= two_peg_steps_.size()) return;
  const TwoPegStep& st = two_peg_steps_[two_peg_step_];
  if (st.arm) {
    if (primitiveEnded(engine)) {
      ++two_peg_step_;
      startTwoPegStep(ctx, engine);
    }
    return;
  }
  stepContact(ctx, truth, engine);
  // The peg left, accepted and refined for a while (or given up after 2 W),
  // is fixed before the arms move on.
  const bool accepted = active_ >= 0 && contacts_[active_].converged;
  const bool refined = accepted && ctx.t_s - contacts_[active_].converged_s > kTwoPegRefine_s;
  if (refined || ctx.t_s - state_t0_ > 2.0 * params_.estimator.W_s) {
    if (active_ >= 0 && !contacts_[active_].converged) {
      contacts_.erase(contacts_.begin() + active_);
      active_ = -1;
    }
    fixActive(ctx, engine, "two pegs: the next move");
    last_fixed_.reset();
    in_contact_ = false;
    ++two_peg_step_;
    startTwoPegStep(ctx, engine);
  }
}

void Pipeline::startRoute(const TickContext& ctx, Engine& engine) {
  ContactRecord& rec = contacts_[active_];
  rec.routed = true;
  route_pivot_B_ = pointOf(rec);
  // Algorithm 3's L, the gripper beyond p_i along the chain: the left one for
  // the first contact, the one whose span a chained contact bent after it.
  route_leader_ = last_fixed_ ? chain_side_ : Arm::kLeft;
  route_start_B_ = ctx.pose(route_leader_).translation();
  route_new_contact_ = false;
  route_leg_ = rec.sweep_leg;
  engine.abortPrimitive("route about p_i");
  state_ = State::kRoute;
  state_t0_ = ctx.t_s;
  startRoutePhase(RoutePhase::kAlign, ctx, engine);
}

void Pipeline::startRoutePhase(RoutePhase phase, const TickContext& ctx, Engine& engine) {
  route_phase_ = phase;
  const PipelineParams& pp = params_.pipeline;
  const Eigen::Vector3d p = ctx.pose(route_leader_).translation();
  switch (phase) {
    case RoutePhase::kAlign: {  // line 2: E towards p_i
      AlignToPointParams e;
      e.arm = route_leader_;
      e.target_B = route_pivot_B_;
      e.tolerance_rad = 0.01;
      e.timeout_s = 5.0;
      engine.run(std::make_unique<AlignToPoint>(e));
      break;
    }
    case RoutePhase::kApproach: {  // line 2: B towards p_i, the other arm holding the DLO taut
      // Never closer than 6 cm to p_i (ours: C needs a radius to circle on).
      const double room = (p - route_pivot_B_).head<2>().norm() - 0.06;
      const double d = std::min(pp.route_approach_m, room);
      if (d < 0.005) {
        startRoutePhase(RoutePhase::kCircle, ctx, engine);
        return;
      }
      SingleArmMoveParams b;
      b.mover = route_leader_;
      b.target_B = route_pivot_B_;
      b.distance_m = d;
      b.speed_m_s = 0.01;
      b.tension_N = pp.tension_N;
      b.stop_on_extra_force = false;
      engine.run(std::make_unique<SingleArmMove>(b));
      break;
    }
    case RoutePhase::kCircle: {  // lines 3-4: C around p_i up to theta_max, the way A pushed the DLO
      route_start_B_ = p;        // starting-pose(L): where we come back to
      CircleAroundParams c;
      c.mover = route_leader_;
      c.center_B = route_pivot_B_;
      const Eigen::Vector3d r = p - route_pivot_B_;
      const double ccw_x = -r.y();  // x of z_B x r: where the counterclockwise tangent points
      c.angle_rad = (ccw_x >= 0.0 ? 1.0 : -1.0) * (leg_ > 0 ? 1.0 : -1.0) * pp.theta_max_rad;
      c.angular_speed_rad_s = pp.circle_speed_rad_s;
      c.tension_N = pp.tension_N;
      engine.run(std::make_unique<CircleAround>(c));
      break;
    }
    case RoutePhase::kReturn: {  // line 19: C back to the recovery pose
      const double back = angleAboutZ(route_pivot_B_, p, route_start_B_);
      if (std::abs(back) < 0.01) {
        endRoute(ctx, engine);
        return;
      }
      CircleAroundParams c;
      c.mover = route_leader_;
      c.center_B = route_pivot_B_;
      c.angle_rad = back;
      c.angular_speed_rad_s = pp.circle_speed_rad_s;
      c.tension_N = pp.tension_N;
      engine.run(std::make_unique<CircleAround>(c));
      break;
    }
  }
}

void Pipeline::endRoute(const TickContext& ctx, Engine& engine) {
  state_ = State::kSweep;
  state_t0_ = ctx.t_s;
  // Algorithm 2, line 14: i <- i + 1, the next contact from the propagated
  // force, once the search meets it again (the DLO still lies on p_i).
  if (route_new_contact_ && in_contact_ && last_fixed_ && active_ < 0) {
    startContact(ctx, engine, leg_);
    contacts_[active_].sweep_leg = route_leg_;
  }
  route_new_contact_ = false;
  startSweepLeg(ctx, engine);
}

void Pipeline::stepRoute(const TickContext& ctx, const GroundTruth* truth, Engine& engine) {
  stepContact(ctx, truth, engine);
  if (done()) return;
  Primitive* p = engine.active();
  if (route_new_contact_ && route_phase_ != RoutePhase::kReturn) {
    engine.abortPrimitive("new contact");
    event(PipelineEvent::Kind::kRecovery, ctx.t_s, -1, "new contact while routing: back to the recovery pose");
    startRoutePhase(RoutePhase::kReturn, ctx, engine);
    return;
  }
  if (p && p->status().state == PrimitiveState::kFailed) {
    if (route_phase_ == RoutePhase::kReturn) {
      fail(ctx, "the return to the recovery pose failed: " + p->status().reason);
      return;
    }
    event(PipelineEvent::Kind::kRecovery, ctx.t_s, -1,
          p->name() + " stopped (" + p->status().reason + "): back to the recovery pose");
    startRoutePhase(RoutePhase::kReturn, ctx, engine);
    return;
  }
  // As a search leg does (ours): C stops before the tension limit would.
  if (route_phase_ == RoutePhase::kCircle && nearTensionLimit(ctx, engine)) {
    engine.abortPrimitive("tension near the limit");
    event(PipelineEvent::Kind::kRecovery, ctx.t_s, -1, "tension near the limit while circling: back to the recovery pose");
    startRoutePhase(RoutePhase::kReturn, ctx, engine);
    return;
  }
  if (!primitiveEnded(engine)) return;
  switch (route_phase_) {
    case RoutePhase::kAlign: startRoutePhase(RoutePhase::kApproach, ctx, engine); break;
    case RoutePhase::kApproach: startRoutePhase(RoutePhase::kCircle, ctx, engine); break;
    case RoutePhase::kCircle:
      event(PipelineEvent::Kind::kRecovery, ctx.t_s, -1, "theta_max circled: back to the recovery pose");
      startRoutePhase(RoutePhase::kReturn, ctx, engine);
      break;
    case RoutePhase::kReturn: endRoute(ctx, engine); break;
  }
}

void Pipeline::stepContact(const TickContext& ctx, const GroundTruth* truth, Engine& engine) {
  const Eigen::Vector3d p_R = ctx.X_R.translation(), p_L = ctx.X_L.translation();
  const Eigen::Vector3d u = (p_L - p_R).normalized();
  const double a_R = angleBetween(ctx.f_R_B, u), a_L = angleBetween(ctx.f_L_B, -u);
  const double f_min = 0.5 * params_.pipeline.tension_N;
  const bool taut = ctx.f_R_B.norm() > f_min && ctx.f_L_B.norm() > f_min;
  const double on = params_.pipeline.contact_angle_rad;
  // Which way the contact pushes the DLO: against the net pull of the grippers.
  const Eigen::Vector3d pull = ctx.f_R_B + ctx.f_L_B;
  const int side = pull.x() > 0.0 ? +1 : -1;  // -1: pushed back (-x), met moving forward
  const bool contact = taut && (a_R > on || a_L > on);
  // Released only when both wrists line up again for a while (not on a dip of tension).
  quiet_ticks_ = taut && a_R < 0.5 * on && a_L < 0.5 * on ? quiet_ticks_ + 1 : 0;
  const bool released = quiet_ticks_ > 50;
  if (await_release_ && released) await_release_ = false;
  if (!in_contact_ && contact && !await_release_) {
    in_contact_ = true;
    startContact(ctx, engine, leg_);
    contacts_[active_].estimate_B.setZero();
    contacts_[active_].sweep_leg = -side;  // the leg this side of a slot is met on
  } else if (in_contact_ && released) {
    in_contact_ = false;
    event(PipelineEvent::Kind::kContactLost, ctx.t_s, -1, "the DLO left the contact");
    if (active_ >= 0 && !contacts_[active_].converged) {
      contacts_.erase(contacts_.begin() + active_);  // never converged: nothing to keep
      active_ = -1;
    }
    fixActive(ctx, engine, "contact released");
    last_fixed_.reset();
  }
  if (in_contact_ && active_ >= 0) {
    ContactRecord& rec = contacts_[active_];
    // Weight-compensated forces (Algorithm 2, line 3): the line through a
    // gripper along its span's chord; the tension at the gripper tilts down
    // from it by half the span's weight.
    const double rho_g = params_.model.mass_per_length_kg_per_m * params_.model.gravity_m_per_s2;
    const Eigen::Vector3d p_mid = rec.converged ? rec.estimate_B : Eigen::Vector3d(0.5 * (p_R + p_L));
    const Eigen::Vector3d fR = chordForce(ctx.f_R_B, p_R, p_mid, rho_g);
    const Eigen::Vector3d fL = chordForce(ctx.f_L_B, p_L, p_mid, rho_g);
    // eq. (5)'s lines through the point the wrist's torque puts them at (the
    // DLO's bending moment in the fingers, ours), not through the TCP itself;
    // the one-sensor baseline keeps [7]'s line through the TCP.
    // And where the DLO's bending stiffness puts them (ours): its spans leave
    // the contact in a rounded corner, each straight part M / T beside it.
    // Between the two wrists' lines only: a chained contact's lines (the
    // near one and the one propagated from the point just fixed) are left
    // as the paper has them.
    const double EI = last_fixed_ ? 0.0 : params_.model.bending_stiffness_Nm2;
    const Eigen::Vector3d o_R = chordLineOrigin(p_R, fR, ctx.tau_R_B) + elasticaLineShift(EI, fR, fL);
    const Eigen::Vector3d o_L = chordLineOrigin(p_L, fL, ctx.tau_L_B) + elasticaLineShift(EI, fL, fR);
    // The DLO's bend at the contact: between its two lines (straight, they are
    // opposite), for a chained contact between the near line and p_{i-1}.
    const Eigen::Vector3d& f_near = chain_side_ == Arm::kLeft ? fL : fR;
    const double bend = last_fixed_ ? kPi - angleBetween(f_near, rec.estimate_B - *last_fixed_) : kPi - angleBetween(fR, fL);
    bool ok = false;
    if (kind_ == EstimatorKind::kOneSensor) {
      ok = est_.updateOneForce(fL, p_L);  // [7]'s line, through the TCP
    } else if (last_fixed_) {
      // The force propagated along the DLO from the contact just fixed
      // (Algorithm 2, line 14). The paper's [-f_x, -f_y, f_z] of the near
      // wrist's force is parallel to its span in the horizontal plane, so its
      // line meets the near one only by chance; when the DLO length between
      // the grippers is known we take the span's direction from it instead:
      // the new contact p lies on the near wrist's line, p = p_n + s u, with
      // |p_far - p_{i-1}| + |p_{i-1} - p| + s = length. The near gripper is
      // the one whose span the new contact bent (the left one in the paper).
      const bool near_left = chain_side_ == Arm::kLeft;
      const Eigen::Vector3d& p_n = near_left ? o_L : o_R;
      const Eigen::Vector3d& p_far = near_left ? p_R : p_L;
      const Eigen::Vector3d& f_n = f_near;
      Eigen::Vector3d f_prop(-f_n.x(), -f_n.y(), f_n.z());
      if (dlo_length_m_ > 0.0 && f_n.norm() > 1e-6) {
        const Eigen::Vector3d u_dir = f_n.normalized();
        const Eigen::Vector3d d = *last_fixed_ - p_n;
        // The DLO stretches under tension: 0.25 % at 2 N for a rope of EA = 800 N,
        // which the crossing geometry would magnify many times along the line.
        const double tension = 0.5 * (ctx.f_R_B.norm() + ctx.f_L_B.norm());
        const double length = dlo_length_m_ * (1.0 + (dlo_axial_stiffness_N_ > 0.0 ? tension / dlo_axial_stiffness_N_ : 0.0));
        const double c = length - (p_far - *last_fixed_).norm();
        const double den = 2.0 * (c - d.dot(u_dir));
        const double sl = den > 1e-9 ? (c * c - d.squaredNorm()) / den : -1.0;
        if (sl > 0.0 && sl < c) {
          const Eigen::Vector3d p_guess = p_n + sl * u_dir;
          if ((p_guess - *last_fixed_).norm() > 1e-4) f_prop = (p_guess - *last_fixed_).normalized() * f_n.norm();
        }
      }
      double min_crossing = kMinCrossingAngle_rad;
      if (triangulate_ && f_n.norm() > 1e-6) {
        // The span from p_{i-1} to the new contact lies between two fixed
        // contacts, so its direction does not change, while the near span
        // pivots about the new contact as the arms move: every near line of
        // eq. (4) since the contact was detected passes through it. Once they
        // have turned enough, f_{i-1} points at their least-squares crossing
        // instead of at the point the DLO's length puts on the near line
        // (whose error is the length's times 1 / (1 - cos angle)).
        const Eigen::Vector3d u_n = f_n.normalized();
        const Eigen::Matrix3d M = Eigen::Matrix3d::Identity() - u_n * u_n.transpose();  // G(f) / |f|^2
        if (tri_n_ == 0) tri_u0_ = u_n;
        tri_A_ += M;
        tri_b_ += M * p_n;
        ++tri_n_;
        tri_spread_rad_ = std::max(tri_spread_rad_, angleBetween(u_n, tri_u0_));
        if (tri_spread_rad_ > kMinTriangulationSpread_rad) {
          const Eigen::Vector3d p_tri = tri_A_.ldlt().solve(tri_b_);
          if (p_tri.allFinite() && (p_tri - *last_fixed_).norm() > 1e-4) {
            f_prop = (p_tri - *last_fixed_).normalized() * f_n.norm();
            min_crossing = kMinCrossingAngleTriangulated_rad;
          }
        }
      }
      // Only when the two lines cross at a useful angle: while the DLO barely
      // bends at the new contact its position along the near line is unknown.
      if (angleBetween(f_prop, -f_n) > min_crossing && angleBetween(f_prop, f_n) > min_crossing) {
        ok = est_.updateTwoForces(f_n, p_n, f_prop, *last_fixed_);  // eq. (5)
      }
    } else {
      ok = est_.updateTwoForces(fL, o_L, fR, o_R);
    }
    // Ours: a converged p_i holds once the DLO bends at it by hold_bend more
    // than at convergence (for T_n updates in a row with both spans taut, so
    // a tick of noise or a dip of tension does not hold it for good); its
    // lines then pass beside the contact it wraps (README "A point holds as
    // the DLO wraps it"). The estimator runs on for the new-contact and
    // two-peg tests. Not the baseline: [7] as it is.
    const bool past_bend = ok && rec.converged && fR.norm() > params_.model.taut_tension_N &&
                           fL.norm() > params_.model.taut_tension_N &&
                           bend > rec.bend_at_convergence_rad + params_.estimator.hold_bend_rad;
    rec.hold_ticks = past_bend ? rec.hold_ticks + 1 : 0;
    if (!rec.held && kind_ != EstimatorKind::kOneSensor && rec.hold_ticks > params_.estimator.T_n) {
      rec.held = true;
      // At the mean of its estimates since convergence: the paper's filter
      // (q = 1e-4 mm^2 a step against sigma = 0.05) follows the lines'
      // crossing within a few ticks, so one tick's estimate carries the
      // sensors' noise (0.3 to 1 mm along the DLO).
      if (rec.converged_samples > 0) rec.estimate_B = rec.converged_sum_B / static_cast<double>(rec.converged_samples);
      if (FeaturePoint* fp = engine.graph().find(rec.point_id)) fp->held = true;  // p_B: below, as every tick
      char buf[96];
      std::snprintf(buf, sizeof buf, "p_i holds at %s: the DLO bends %.0f deg at it, %.0f more than at convergence",
                    mm(rec.estimate_B).c_str(), bend * 180.0 / kPi, (bend - rec.bend_at_convergence_rad) * 180.0 / kPi);
      event(PipelineEvent::Kind::kHeld, ctx.t_s, rec.point_id, buf);
    }
    if (ok && !rec.held) {
      rec.estimate_B = est_.estimate();
      rec.covariance_m2 = est_.covariance();
      if (rec.converged) {
        rec.converged_sum_B += est_.estimate();
        ++rec.converged_samples;
      }
    }
    if (ok) {
      const EstimateEvent ev = mon_.step(ctx.t_s, est_.estimate(), est_.covariance(), p_L, p_R);
      // The same contact met again (the same side, within T_c1 of one already
      // estimated): not a new feature point; drop it until the contact ends.
      bool again = false;
      if (ev == EstimateEvent::kConverged && !last_fixed_) {
        for (const auto& other : contacts_) {
          if (&other != &rec && other.converged && other.sweep_leg == rec.sweep_leg &&
              (other.estimate_B - est_.estimate()).norm() < params_.estimator.T_c1_m) {
            again = true;
          }
        }
      }
      if (again) {
        event(PipelineEvent::Kind::kContactDetected, ctx.t_s, -1, "the same contact again: not a new point");
        contacts_.erase(contacts_.begin() + active_);
        active_ = -1;
      } else if (ev == EstimateEvent::kConverged) {
        rec.converged = true;
        rec.converged_s = ctx.t_s;
        rec.bend_at_convergence_rad = bend;
        insertContactPoint(ctx, engine, rec);
        event(PipelineEvent::Kind::kConverged, ctx.t_s, rec.point_id, "p_i converged at " + mm(rec.estimate_B));
      } else if (ev == EstimateEvent::kTwoPegs) {
        event(PipelineEvent::Kind::kTwoPegs, ctx.t_s, rec.point_id, "estimate jumped within W: two pegs at once");
        // Algorithm 3, lines 6-7: only while the first point of a leg is
        // estimated, once per leg; the manoeuvre follows this tick.
        if (!last_fixed_ && kind_ == EstimatorKind::kTwoSensor && state_ == State::kSweep &&
            two_pegs_done_leg_ != sweep_index_ + 1) {
          two_pegs_pending_ = true;
        }
      } else {
        // A new contact: the estimate jumped beyond T_c1 (Algorithm 2), or
        // sooner (ours): the left wrist's force no longer points at the
        // accepted contact, so the DLO now bends somewhere between them; the
        // span whose force turned most from p_i is the one it bent. Within W of
        // the first estimate that is the paper's two-peg case (Algorithm 3,
        // lines 6-7: the jump beyond T_c2 our test sees first).
        const bool first = !last_fixed_ && mon_.accepted() && rec.converged;
        const double off_L = first ? angleBetween(fL, *mon_.accepted() - p_L) : 0.0;
        const double off_R = first ? angleBetween(fR, *mon_.accepted() - p_R) : 0.0;
        // Only the left span's (ours, where the paper's chain goes on): the
        // right span's line drifts by more while the DLO wraps on p_i, and a
        // contact there is left to the paper's T_c1 jump. Not while routing,
        // nor for the contact routed once the search resumes: C wraps the DLO
        // round p_i, the point it leaves the peg moves round with the leader,
        // and the left line passes beside p_i with no new contact; there the
        // paper's T_c1 jump alone decides (Algorithm 3, line 18).
        const bool bent = state_ != State::kRoute && !rec.routed && off_L > kNewContactAngle_rad;
        // The baseline's one force line sweeps with the DLO and its estimate
        // jumps by construction: the two-peg test is eq. (5)'s.
        const bool in_window = first && kind_ == EstimatorKind::kTwoSensor &&
                               ctx.t_s - rec.converged_s < params_.estimator.W_s;
        if (in_window && window_ref_n_ < params_.estimator.T_n) {
          window_ref_B_ += (est_.estimate() - window_ref_B_) / static_cast<double>(++window_ref_n_);
        }
        // Within W: the estimate of two pegs at once (the crossing of lines
        // that each pass one peg) drifts as the DLO moves, a peg's does not.
        const bool drifted = in_window && window_ref_n_ >= params_.estimator.T_n &&
                             angleBetween(fL, window_ref_B_ - p_L) > kNewContactAngle_rad;
        if (ev == EstimateEvent::kNewContact || bent || (drifted && two_pegs_done_leg_ != sweep_index_ + 1)) {
          if (in_window && state_ == State::kSweep && two_pegs_done_leg_ != sweep_index_ + 1) {
            event(PipelineEvent::Kind::kTwoPegs, ctx.t_s, rec.point_id, "a second contact within W: two pegs at once");
            two_pegs_pending_ = true;
          } else {
            event(PipelineEvent::Kind::kNewContact, ctx.t_s, rec.point_id,
                  std::string("new contact on the ") + (off_R > off_L ? "right" : "left") + " span");
            // The paper's chain goes on towards the left gripper; the right
            // span bent means the new contact lies between p_i and R.
            if (first) chain_side_ = off_R > off_L ? Arm::kRight : Arm::kLeft;
            const int leg = rec.sweep_leg;
            fixActive(ctx, engine, "new contact");
            if (state_ == State::kRoute) {
              // Algorithm 3, lines 18-21: back to the recovery pose first;
              // the next contact is estimated when the search meets it again.
              route_new_contact_ = true;
            } else {
              startContact(ctx, engine, leg_);
              contacts_[active_].sweep_leg = leg;
            }
          }
        }
      }
      if (active_ >= 0) {
        ContactRecord& r = contacts_[active_];
        if (FeaturePoint* f = engine.graph().find(r.point_id); f && !f->fixed) {
          f->p_B = r.estimate_B;
          f->covariance_m2 = r.covariance_m2;
        }
      }
    }
    trackError(ctx, truth);
  }
}

void Pipeline::insertContactPoint(const TickContext& ctx, Engine& engine, ContactRecord& rec) {
  FeaturePoint fp;
  fp.cls = FeatureClass::kUnilateral;
  fp.p_B = rec.estimate_B;
  fp.covariance_m2 = rec.covariance_m2;
  fp.converged = true;
  const auto chi = unilateralChiBetweenGrippers(ctx.V_R.head<3>(), ctx.V_L.head<3>());
  if (chi) fp.Q_B = frameFromConstrainedDirection(*chi).value_or(Eigen::Quaterniond::Identity());
  // In its place along the DLO: ordered by the projection on the
  // gripper-gripper line among the points between the grippers (a chained
  // contact lies between the point just fixed and its near gripper).
  DloGraph& g = engine.graph();
  const auto path = g.pathIndices();
  const Eigen::Vector3d p_R = ctx.X_R.translation();
  const Eigen::Vector3d u = (ctx.X_L.translation() - p_R).normalized();
  const double s_new = (rec.estimate_B - p_R).dot(u);
  size_t k = 1;  // insert before path[k]
  if (last_fixed_) {
    // Between the fixed point and the gripper whose span it bends.
    for (size_t j = 1; j + 1 < path.size(); ++j) {
      if ((g.points()[path[j]].p_B - *last_fixed_).norm() < 1e-9) k = chain_side_ == Arm::kRight ? j : j + 1;
    }
    if (k == 1 && chain_side_ == Arm::kLeft) k = path.size() - 1;
  } else {
    while (k + 1 < path.size() && (g.points()[path[k]].p_B - p_R).dot(u) < s_new) ++k;
  }
  const auto id = g.insertBetween(g.points()[path[k - 1]].id, g.points()[path[k]].id, fp);
  rec.point_id = id.value_or(-1);
}

void Pipeline::classify(const TickContext& ctx, Engine& engine) {
  // Met moving forward and backward, close together: the two sides of a slot.
  std::vector<int> forward, backward;
  for (int i = 0; i < static_cast<int>(contacts_.size()); ++i) {
    if (!contacts_[i].converged) continue;
    (contacts_[i].sweep_leg > 0 ? forward : backward).push_back(i);
  }
  std::vector<int> pair_of(contacts_.size(), -1);
  for (int b : backward) {
    int best = -1;
    double best_d = 0.05;
    for (int f : forward) {
      if (pair_of[f] >= 0) continue;
      const double d = (contacts_[f].estimate_B - contacts_[b].estimate_B).head<2>().norm();
      if (d < best_d) {
        best_d = d;
        best = f;
      }
    }
    if (best >= 0) {
      pair_of[best] = b;
      pair_of[b] = best;
    }
  }
  int hook = 0, j_next = 1;
  for (int f : forward) {
    if (pair_of[f] < 0) continue;
    const int b = pair_of[f];
    for (int k : {f, b}) {
      contacts_[k].cls = FeatureClass::kBilateral;
      contacts_[k].bilateral_index = k == f ? j_next : j_next + 1;
      if (FeaturePoint* fp = engine.graph().find(contacts_[k].point_id)) {
        fp->cls = FeatureClass::kBilateral;
        fp->bilateral_index = contacts_[k].bilateral_index;
        fp->constraint_id = hook;
      }
    }
    j_next += 2;
  }
  if (j_next > 1) {
    engine.graph().updateBilateralGeometry(hook);
    ++hook;
  }
  for (const auto& rec : contacts_) {
    if (!rec.converged) continue;
    char buf[96];
    std::snprintf(buf, sizeof buf, "%s%s", std::string(toString(rec.cls)).c_str(),
                  rec.cls == FeatureClass::kBilateral ? (" j=" + std::to_string(rec.bilateral_index)).c_str() : "");
    event(PipelineEvent::Kind::kClassified, ctx.t_s, rec.point_id, buf);
  }
}

void Pipeline::stepFixture(const TickContext& ctx, const GroundTruth* truth, Engine& engine) {
  const Arm follower = leader_ == Arm::kLeft ? Arm::kRight : Arm::kLeft;
  ContactRecord& rec = contacts_[active_];
  // eq. (1) with both sensors, span by span: what the gripper-gripper span
  // and the follower's hanging part pull on the grippers is their weight plus
  // the follower's force, so the fixture span's pull on the leader is
  // f_leader + f_follower - W_hanging - W_between. The estimator wants the
  // line through the leader along the fixture span's chord, which takes half
  // of that span's weight back out: the tension at its ends tilts down by it.
  const double rho_g = params_.model.mass_per_length_kg_per_m * params_.model.gravity_m_per_s2;
  const double hang = follower == Arm::kRight ? hanging_right_m_ : hanging_left_m_;
  const double d_fix = rec.converged ? (rec.estimate_B - ctx.pose(leader_).translation()).norm()
                                     : params_.pipeline.fixture_guess_m;
  const Eigen::Vector3d f_fix = ctx.force(leader_) + ctx.force(follower) +
                                Eigen::Vector3d(0.0, 0.0, rho_g * (hang + dlo_length_m_ + 0.5 * d_fix));
  const Eigen::Vector3d p_lead = ctx.pose(leader_).translation();
  if (est_.updateOneForce(f_fix, p_lead)) {  // eq. (3)
    rec.estimate_B = est_.estimate();
    rec.covariance_m2 = est_.covariance();
    const EstimateEvent ev = mon_.step(ctx.t_s, est_.estimate(), est_.covariance(), ctx.X_L.translation(),
                                       ctx.X_R.translation());
    if (ev == EstimateEvent::kConverged && !rec.converged) {
      rec.converged = true;
      rec.converged_s = ctx.t_s;
      event(PipelineEvent::Kind::kConverged, ctx.t_s, rec.point_id, "fixture converged at " + mm(rec.estimate_B));
    }
    if (rec.converged && mon_.converged()) {
      if (FeaturePoint* fp = engine.graph().find(fixture_id_)) {
        fp->p_B = rec.estimate_B;
        fp->covariance_m2 = rec.covariance_m2;
        fp->converged = true;
      }
    }
  }
  trackError(ctx, truth);
  // Algorithm 1, line 8: the follower span's force turning by alpha_max
  // between ticks means it went slack. We compare the force low-passed over
  // ~50 ms (so 10 mN of sensor noise does not turn it by a degree), and also
  // call a span slack whose tension falls below a third of f_d; both only
  // after the first half second of D.
  const Eigen::Vector3d f_follow = ctx.force(follower);
  const Eigen::Vector3d f_lp = f_prev_ + (ctx.dt_s / 0.05) * (f_follow - f_prev_);
  const bool settled = ctx.t_s - state_t0_ > 0.5;
  const bool slack = settled && (angleBetween(f_prev_, f_lp) >= params_.pipeline.alpha_max_rad ||
                                 f_lp.norm() < params_.pipeline.tension_N / 3.0);
  f_prev_ = f_lp;
  if (slack && engine.active() && engine.active()->running()) {
    engine.abortPrimitive("follower span slack");
    event(PipelineEvent::Kind::kRecovery, ctx.t_s, fixture_id_, "follower span slack (alpha_max): next direction");
  }
  if (!primitiveEnded(engine)) return;
  if (state_ == State::kCircleCcw) {
    if (rec.converged) center_ = rec.estimate_B;  // circle the estimate from now on
    enter(State::kCircleCw, ctx, engine);
    return;
  }
  // Done: fix the fixture where the estimate is.
  if (rec.converged) {
    rec.fixed = true;
    rec.fixed_s = ctx.t_s;
    if (FeaturePoint* fp = engine.graph().find(fixture_id_)) {
      fp->p_B = rec.estimate_B;
      fp->fixed = true;
    }
    event(PipelineEvent::Kind::kFixed, ctx.t_s, fixture_id_, "fixture fixed at " + mm(rec.estimate_B));
  }
  active_ = -1;
  enter(State::kDone, ctx, engine);
}

}  // namespace capstan::engine
