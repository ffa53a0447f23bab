#include "engine/pipeline/pipeline.h"

#include "engine/pipeline/classification.h"
#include "engine/primitives/coordinated_move.h"

#include <cmath>
#include <cstdio>

namespace capstan::engine {
namespace {
// Taking up the slack before anything else: A lowers the grippers this far
// [m] at this speed [m/s] while its relative loop pulls to f_d (ours).
constexpr double kTensionDescent_m = 0.01;
constexpr double kTensionSpeed_m_s = 0.002;
// A cable with more slack than the descent takes up (configuration 4 holds
// 10 cm between its grippers) is not taut when it ends: A goes on holding
// f_d, the grippers moving 2 mm up and back (ours), until both wrists pull
// this fraction of f_d, for at most this long [s].
constexpr double kTautFraction = 0.8;
constexpr double kTautBudget_s = 20.0;
constexpr double kHoldAmplitude_m = 0.002;
// With this much of the time budget left the pipeline ends [s]: it is done
// before the evaluation's bound stops the run.
constexpr double kBudgetMargin_s = 1.0;
}  // namespace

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

Pipeline::Pipeline(const ModelParams& model, const EstimatorParams& estimator, const PipelineParams& pipeline,
                   EstimatorKind kind)
    : pipeline_(pipeline),
      book_(estimator),
      tracker_(model, estimator, pipeline, kind),
      tare_(model, pipeline),
      drift_(pipeline),
      fixture_(model, pipeline),
      search_(estimator, pipeline),
      two_pegs_(model, estimator, pipeline),
      route_(pipeline),
      probe_(estimator, pipeline) {}

std::string Pipeline::stateName() const {
  switch (state_) {
    case State::kIdle: return "idle";
    case State::kTension: return "tension (A)";
    case State::kTare: return tare_.stateName();
    case State::kFixture: return fixture_.stateName();
    case State::kSearch: return search_.stateName();
    case State::kTwoPegs: return two_pegs_.stateName();
    case State::kRoute: return route_.stateName();
    case State::kProbe: return probe_.stateName();
    case State::kDone: return "done";
    case State::kFailed: return "failed";
  }
  return "?";
}

const char* toString(PipelineProgress::Phase p) {
  using P = PipelineProgress::Phase;
  switch (p) {
    case P::kNone: return "idle";
    case P::kTension: return "tension";
    case P::kTare: return "re-zero the wrists";
    case P::kFixtureCheck: return "fixture check";
    case P::kFixtureCircle: return "circle the fixture";
    case P::kSearch: return "search";
    case P::kTwoPegs: return "two pegs";
    case P::kRoute: return "route around a contact";
    case P::kDone: return "done";
    case P::kFailed: return "failed";
  }
  return "?";
}

PipelineProgress Pipeline::progress() const {
  using P = PipelineProgress::Phase;
  PipelineProgress g;
  // Shares of the bar by phase: the search's legs take most of a run.
  constexpr double kAfterTension = 0.05, kAfterTare = 0.10, kAfterCheck = 0.20, kSearchEnd = 0.95;
  const double leg_share = (kSearchEnd - kAfterCheck) / SearchBehaviour::kLegs;
  const auto inSearch = [&](P phase) {
    g.phase = phase;
    g.leg = search_.legNumber();
    g.legs = SearchBehaviour::kLegs;
    g.fraction = kAfterCheck + leg_share * (g.leg - 1);
  };
  switch (state_) {
    case State::kIdle: g.phase = P::kNone; break;
    case State::kTension: g.phase = P::kTension; g.fraction = 0.0; break;
    case State::kTare: g.phase = P::kTare; g.fraction = kAfterTension; break;
    case State::kFixture:
      g.phase = fixture_.circling() ? P::kFixtureCircle : P::kFixtureCheck;
      g.fraction = fixture_.circling() ? kAfterCheck : kAfterTare;
      break;
    case State::kSearch: inSearch(P::kSearch); break;
    case State::kTwoPegs: inSearch(P::kTwoPegs); break;
    case State::kRoute: inSearch(P::kRoute); break;
    case State::kProbe: inSearch(P::kSearch); break;
    case State::kDone: g.phase = P::kDone; g.fraction = 1.0; break;
    case State::kFailed: g.phase = P::kFailed; g.fraction = 1.0; break;
  }
  return g;
}

void Pipeline::fail(const TickContext& ctx, const std::string& why) {
  state_ = State::kFailed;
  book_.events.push(PipelineEvent::Kind::kFailed, ctx.t_s, -1, why);
}

void Pipeline::finish(const TickContext& ctx) {
  drift_.close(ctx, book_);  // a search that met nothing followed the drift to its end
  state_ = State::kDone;
  book_.events.push(PipelineEvent::Kind::kDone, ctx.t_s, -1, "pipeline done");
}

void Pipeline::endOnBudget(const TickContext& ctx, MotionPort& port) {
  port.abort("time budget spent");
  port.run(nullptr);
  char buf[192];
  std::snprintf(buf, sizeof buf, "time budget: %.1f of %.0f s used in %s; the pipeline ends here with what it found",
                ctx.t_s - start_s_, pipeline_.time_budget_s, stateName().c_str());
  book_.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, -1, buf);
  book_.closeActive(ctx, port, "time budget spent");
  book_.endChain();
  classifyContacts(ctx, pipeline_.slot_pairing_m, book_, port);
  finish(ctx);
}

void Pipeline::resumeSearch(const TickContext& ctx, MotionPort& port) {
  state_ = State::kSearch;
  search_.startLeg(ctx, port);
}

void Pipeline::twoPegsResult(const TickContext& ctx, TwoPegBehaviour::Result r, MotionPort& port) {
  switch (r) {
    case TwoPegBehaviour::Result::kRunning: break;
    case TwoPegBehaviour::Result::kResume: resumeSearch(ctx, port); break;
    case TwoPegBehaviour::Result::kProbe:
      state_ = State::kProbe;
      probe_for_two_pegs_ = true;
      probe_.start(ctx, tracker_, book_, port, true);
      break;
  }
}

void Pipeline::step(const TickContext& ctx, MotionPort& port) {
  book_.converged_estimate.reset();
  if (state_ == State::kIdle) {
    book_.events.push(PipelineEvent::Kind::kStarted, ctx.t_s, -1, "pipeline started");
    start_s_ = ctx.t_s;
    state_ = State::kTension;
    tension_ticks_ = 0;
    // Take up the slack: a slow descent while the relative loop pulls.
    CoordinatedMoveParams a;
    a.distance_m = kTensionDescent_m;
    a.speed_m_s = kTensionSpeed_m_s;
    a.tension_N = pipeline_.tension_N;
    port.run(std::make_unique<CoordinatedMove>(a));
    return;
  }
  if (done()) return;
  // D and the route's motions end on a failure of their own.
  const Primitive* p = port.active();
  const bool own_failures = (state_ == State::kFixture && fixture_.handlesPrimitiveFailure()) || state_ == State::kRoute;
  if (p && p->status().state == PrimitiveState::kFailed && !own_failures) {
    fail(ctx, "primitive " + p->name() + " failed: " + p->status().reason);
    return;
  }
  // Ours: the run's time budget (an operator's cycle time; the evaluation
  // stops a run at 150 s). A run stopped from outside delivers nothing: its
  // contacts are never classified (the classification is made at the
  // search's end). So with kBudgetMargin_s left the pipeline ends where it
  // is and classifies what it has; the strict score then judges that graph
  // (a contact not found is missed, as in any run). On tuning seeds 1 and
  // 4, 2 of 112 runs ran out of time, each with every post found and left
  // unclassified.
  if (pipeline_.time_budget_s > 0.0 && ctx.t_s - start_s_ >= pipeline_.time_budget_s - kBudgetMargin_s) {
    endOnBudget(ctx, port);
    return;
  }
  if (state_ == State::kFixture || state_ == State::kSearch) {
    // Before the first contact the DLO hangs straight between the grippers:
    // the wrists' drift since the tare is what pulls across the line. It is
    // taken off once the fixture check found no fixture.
    const bool contact = !book_.contacts.empty() || tracker_.inContact();  // the active record is one of them
    const bool free_taut = tare_.taken() && tracker_.linedUp(ctx, 0.5 * pipeline_.contact_angle_rad);
    drift_.step(ctx, contact, free_taut, state_ == State::kSearch, book_, port);
  } else if (state_ != State::kTension && state_ != State::kTare) {
    drift_.close(ctx, book_);  // the search handed over (two pegs, the probe, the route)
  }
  switch (state_) {
    case State::kTension: {
      ++tension_ticks_;
      if (!primitiveEnded(port)) break;
      const double f_taut = kTautFraction * pipeline_.tension_N;
      const bool taut = ctx.f_R_B.norm() > f_taut && ctx.f_L_B.norm() > f_taut;
      const long budget = ctx.ticksIn(kTautBudget_s);
      if (!taut && tension_ticks_ < budget) {
        CoordinatedMoveParams hold;
        hold.direction_B = Eigen::Vector3d::UnitZ();
        hold.distance_m = kHoldAmplitude_m;
        hold.speed_m_s = kTensionSpeed_m_s;
        hold.back_and_forth = 1;
        hold.tension_N = pipeline_.tension_N;
        port.run(std::make_unique<CoordinatedMove>(hold));
        break;
      }
      if (!taut) {
        char buf[160];
        std::snprintf(buf, sizeof buf, "the DLO did not come taut in %.0f s (pulls %.2f %.2f N): going on", kTautBudget_s,
                      ctx.f_R_B.norm(), ctx.f_L_B.norm());
        book_.events.push(PipelineEvent::Kind::kRecovery, ctx.t_s, -1, buf);
      }
      if (pipeline_.tare_s > 0.0) {
        state_ = State::kTare;
        tare_.start();
        drift_.start();
        break;
      }
      state_ = State::kFixture;
      fixture_.start(ctx, port);
      break;
    }
    case State::kTare:
      if (tare_.step(ctx, book_, port) == WristTare::Result::kDone) {
        fixture_.setTare(tare_.taken());
        state_ = State::kFixture;
        fixture_.start(ctx, port);
      }
      break;
    case State::kFixture:
      switch (fixture_.step(ctx, book_, port)) {
        case FixtureBehaviour::Result::kRunning: break;
        case FixtureBehaviour::Result::kNoFixture:
          state_ = State::kSearch;
          search_.start(ctx, port);
          break;
        case FixtureBehaviour::Result::kDone: finish(ctx); break;
      }
      break;
    case State::kSearch:
      switch (search_.step(ctx, tracker_, book_, port)) {
        case SearchBehaviour::Result::kRunning: break;
        case SearchBehaviour::Result::kTwoPegs:
          tracker_.clearTwoPegs();
          search_.markTwoPegsDone();
          state_ = State::kTwoPegs;
          two_pegs_.start(ctx, search_.leg(), tracker_, book_, port);
          break;
        case SearchBehaviour::Result::kRoute:
          state_ = State::kRoute;
          route_.start(ctx, search_, tracker_, book_, port);
          break;
        case SearchBehaviour::Result::kProbe:
          state_ = State::kProbe;
          probe_.start(ctx, tracker_, book_, port);
          break;
        case SearchBehaviour::Result::kDone: finish(ctx); break;
      }
      break;
    case State::kProbe:
      // Back to the search with the leg's motion ended: its next step
      // reverses the sweep (or ends the search) as it would have.
      // A probe the two-peg manoeuvre asked for hands back to it.
      if (probe_.step(ctx, search_, tracker_, book_, port) != ProbeBehaviour::Result::kDone) break;
      if (!probe_for_two_pegs_) {
        state_ = State::kSearch;
        break;
      }
      probe_for_two_pegs_ = false;
      state_ = State::kTwoPegs;
      twoPegsResult(ctx, two_pegs_.afterProbe(ctx, tracker_, book_, port), port);
      break;
    case State::kTwoPegs:
      twoPegsResult(ctx, two_pegs_.step(ctx, search_, tracker_, book_, port), port);
      break;
    case State::kRoute:
      switch (route_.step(ctx, search_, tracker_, book_, port)) {
        case RouteBehaviour::Result::kRunning: break;
        case RouteBehaviour::Result::kResume:
          route_.resume(ctx, search_, tracker_, book_);
          resumeSearch(ctx, port);
          break;
        case RouteBehaviour::Result::kFailed: fail(ctx, route_.failure()); break;
      }
      break;
    default:
      break;
  }
}

}  // namespace capstan::engine
