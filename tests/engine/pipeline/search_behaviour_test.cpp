// SearchBehaviour (Algorithm 2's search) through a fake MotionPort: the
// lowering, the three legs of A, turning back near the tension limit, the
// hand-overs to the two-peg manoeuvre and the route, and the classification.

#include "engine/pipeline/search_behaviour.h"

#include "engine/pipeline/probe_behaviour.h"
#include "engine/primitives/circle_around.h"
#include "engine/primitives/coordinated_move.h"
#include "fake_port.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace capstan::engine {
namespace {

using test::countEvents;
using test::countEventsSaying;
using K = PipelineEvent::Kind;
using R = SearchBehaviour::Result;
using V = Eigen::Vector3d;


struct Rig {
  explicit Rig(const Params& p = test::defaultParams())
      : params(p),
        port(scene.graph(p.model)),
        book(p.estimator),
        tracker(p.model, p.estimator, p.pipeline, EstimatorKind::kTwoSensor),
        search(p.estimator, p.pipeline) {}

  TickContext ctx(TickContext c) {
    c.graph = &port.graph();
    c.safety = &safety;
    return c;
  }
  /// One engine tick: the behaviour, then the primitive.
  template <class F>
  R tick(F make) {
    const TickContext c = ctx(make());
    const R r = search.step(c, tracker, book, port);
    port.tick(c);
    scene.advance();
    return r;
  }
  template <class F>
  R run(int n, F make) {
    R r = R::kRunning;
    for (int k = 0; k < n && r == R::kRunning; ++k) r = tick(make);
    return r;
  }
  auto straight() {
    return [this] { return scene.straight(); };
  }
  auto peg(const V& p) {
    return [this, p] { return scene.peg(p); };
  }
  /// The search's start on an engine tick (the primitive starts after it).
  void begin() {
    const TickContext c = ctx(scene.straight());
    search.start(c, port);
    port.tick(c);
    scene.advance();
  }
  /// Starts the search at search height and ends the lowering: the first leg runs.
  void startLegs() {
    begin();
    port.endActive(ctx(scene.straight()));
    tick(straight());
  }
  /// Ends the running leg on a tick with the forces `make` gives; the
  /// behaviour starts the next one.
  template <class F>
  R endLeg(F make) {
    port.endActive(ctx(make()));
    return tick(make);
  }
  R endLeg() { return endLeg(straight()); }
  bool converged() const { return countEvents(book.events, K::kConverged) > 0; }

  Params params;
  SafetyLimits safety;
  test::Scene scene;
  test::FakePort port;
  ContactBook book;
  ContactTracker tracker;
  SearchBehaviour search;
};

/// The pull past the turn-back level, still under the limit, on the next
/// tick with the forces `make` gives: the leg turns back, no retry.
template <class F>
void expectTurnsBack(Rig& r, F make) {
  r.scene.tension_N = 1.05 * r.params.pipeline.turn_back_fraction * r.safety.max_tension_N;
  r.tick(make);
  EXPECT_EQ(countEventsSaying(r.book.events, "the search leg turns back"), 1);
  EXPECT_EQ(countEventsSaying(r.book.events, "runs on again"), 0);
}

TEST(SearchBehaviour, StartLowersTheDloToSearchHeightWithA) {
  Rig r;
  r.scene.moveBy(V(0, 0, 0.07));  // grippers 70 mm above search height
  r.begin();
  EXPECT_EQ(r.port.started, (std::vector<std::string>{"A"}));
  EXPECT_TRUE(r.search.lowering());
  EXPECT_EQ(r.search.stateName(), "lower to peg height (A)");
  // A at 20 mm/s for 70 mm: still lowering at 3.4 s, the first leg at 3.5 s.
  r.run(static_cast<int>(3.4 / r.scene.dt_s), r.straight());
  EXPECT_TRUE(r.search.lowering());
  EXPECT_EQ(r.port.started.size(), 1u);
  r.run(static_cast<int>(0.2 / r.scene.dt_s), r.straight());
  EXPECT_FALSE(r.search.lowering());
  EXPECT_EQ(r.port.started, (std::vector<std::string>{"A", "A"}));
  EXPECT_EQ(r.search.leg(), +1);
  EXPECT_EQ(r.search.stateName(), "search back and forth (A)");
}

TEST(SearchBehaviour, LegsGoForwardBackForwardThenTheSearchIsDone) {
  Rig r;
  r.startLegs();
  EXPECT_EQ(r.search.leg(), +1);
  EXPECT_EQ(r.run(100, r.straight()), R::kRunning);  // a leg runs on until it ends
  EXPECT_EQ(r.port.countStarted("A"), 2);
  EXPECT_EQ(r.endLeg(), R::kRunning);
  EXPECT_EQ(r.search.leg(), -1);
  EXPECT_EQ(r.endLeg(), R::kRunning);
  EXPECT_EQ(r.search.leg(), +1);
  EXPECT_EQ(r.port.countStarted("A"), 4);  // lowering and three legs
  EXPECT_EQ(r.endLeg(), R::kDone);
  EXPECT_EQ(r.port.countStarted("A"), 4);
}

TEST(SearchBehaviour, ForwardAndBackwardSidesOfASlotAreClassifiedBilateral) {
  Rig r;
  r.startLegs();
  // Leg 1, forward: the DLO pushed back by the slot's near side.
  const V front(0.37, 0.0, 0.03), back(0.39, 0.0, 0.03);
  r.run(60, r.peg(front));
  ASSERT_TRUE(r.converged());
  // Reversing fixes what the leg found; nothing new before the DLO left it.
  r.endLeg(r.peg(front));
  ASSERT_EQ(r.book.contacts.size(), 1u);
  EXPECT_TRUE(r.book.contacts[0].fixed);
  EXPECT_FALSE(r.tracker.inContact());
  EXPECT_FALSE(r.book.last_fixed.has_value());
  r.run(10, r.peg(front));  // still on it: no new contact
  EXPECT_EQ(r.book.contacts.size(), 1u);
  // Leg 2, backward: off the near side, then pushed forward by the far one.
  r.scene.moveBy(V(-0.04, 0, 0));
  r.run(r.params.pipeline.release_ticks + 5, r.straight());
  r.run(60, r.peg(back));
  ASSERT_EQ(r.book.contacts.size(), 2u);
  EXPECT_TRUE(r.book.contacts[1].converged);
  EXPECT_EQ(r.book.contacts[1].sweep_leg, -1);
  r.endLeg(r.peg(back));  // to leg 3
  r.run(r.params.pipeline.release_ticks + 5, r.straight());
  EXPECT_EQ(r.endLeg(), R::kDone);
  EXPECT_EQ(r.book.contacts[0].cls, FeatureClass::kBilateral);
  EXPECT_EQ(r.book.contacts[0].bilateral_index, 1);
  EXPECT_EQ(r.book.contacts[1].cls, FeatureClass::kBilateral);
  EXPECT_EQ(r.book.contacts[1].bilateral_index, 2);
  EXPECT_EQ(countEvents(r.book.events, K::kClassified), 2);
  EXPECT_TRUE(r.book.contacts[1].fixed);
}

// With a contact in hand (the DLO bent on it), or with the retry off.
TEST(SearchBehaviour, TensionNearTheLimitTurnsTheLegBack) {
  for (const bool bent : {true, false}) {
    Params p = test::defaultParams();
    if (!bent) p.pipeline.turn_back_retry = false;
    Rig r(p);
    r.startLegs();
    const V peg(0.37, 0.0, 0.03);
    const auto forces = [&] { return bent ? r.scene.peg(peg) : r.scene.straight(); };
    const double limit = r.safety.max_tension_N, fraction = r.params.pipeline.turn_back_fraction;
    r.scene.tension_N = 0.95 * fraction * limit;  // below the turn-back tension: A goes on
    r.run(20, forces);
    EXPECT_TRUE(r.port.aborted.empty());
    EXPECT_EQ(r.search.leg(), +1);
    EXPECT_EQ(r.tracker.inContact(), bent);
    r.scene.tension_N = 1.05 * fraction * limit;  // past it, still under the limit
    ASSERT_LT(r.scene.tension_N, limit);
    r.tick(forces);
    EXPECT_TRUE(r.port.wasAborted("tension near the limit"));
    EXPECT_EQ(countEventsSaying(r.book.events, "the search leg turns back"), 1) << bent;
    EXPECT_EQ(countEventsSaying(r.book.events, "runs on again"), 0) << bent;
    EXPECT_EQ(r.search.leg(), -1) << bent;  // the next leg, backwards
    EXPECT_EQ(r.port.countStarted("A"), 3);
    ASSERT_NE(r.port.active(), nullptr);
    EXPECT_TRUE(r.port.active()->running());
  }
}

// The pull near the limit with the DLO straight: it stuck on a contact
// before it bent on it. The leg backs off 10 mm and runs on again at its
// speed; a second turn-back on that leg turns it back.
TEST(SearchBehaviour, ALegWhoseStraightDloSticksBacksOffAndRunsOnAgainOnce) {
  Rig r;
  r.startLegs();
  const PipelineParams& pp = r.params.pipeline;
  const double high = 1.05 * pp.turn_back_fraction * r.safety.max_tension_N, low = pp.tension_N;
  r.run(20, r.straight());
  const auto move = [&] {
    const auto* a = dynamic_cast<const CoordinatedMove*>(r.port.active());
    EXPECT_NE(a, nullptr);
    return a ? a->params() : CoordinatedMoveParams{};
  };
  const double leg_m = move().distance_m;
  r.scene.tension_N = high;
  EXPECT_EQ(r.tick(r.straight()), R::kRunning);
  EXPECT_TRUE(r.port.wasAborted("tension near the limit"));
  EXPECT_EQ(countEventsSaying(r.book.events, "no contact in hand: the DLO stuck on one before it bent on it; the leg backs off 10 mm and "
                        "runs on again"),
            1);
  EXPECT_EQ(countEventsSaying(r.book.events, "the search leg turns back"), 0);
  EXPECT_EQ(r.search.leg(), +1);  // the same leg
  EXPECT_LT(move().direction_B.x(), 0.0);
  EXPECT_NEAR(move().distance_m, 0.01, 1e-9);
  EXPECT_NEAR(move().speed_m_s, pp.sweep_speed_m_s, 1e-12);
  r.scene.tension_N = low;
  r.run(5, r.straight());  // under the level again: the turn-back re-arms
  r.scene.moveBy(V(-0.01, 0, 0));
  EXPECT_EQ(r.endLeg(), R::kRunning);  // backed off: the rest of the leg
  EXPECT_EQ(r.search.leg(), +1);
  EXPECT_GT(move().direction_B.x(), 0.0);
  EXPECT_NEAR(move().speed_m_s, pp.sweep_speed_m_s, 1e-12);
  EXPECT_NEAR(move().distance_m, leg_m + 0.01, 1e-9);  // from 10 mm further back
  r.scene.tension_N = high;  // once per leg: now it turns back
  r.tick(r.straight());
  EXPECT_EQ(countEventsSaying(r.book.events, "the search leg turns back"), 1);
  EXPECT_EQ(r.search.leg(), -1);
  // The next leg may back off and run on again.
  r.scene.tension_N = low;
  r.run(5, r.straight());
  r.scene.tension_N = high;
  r.tick(r.straight());
  EXPECT_EQ(r.search.leg(), -1);
  EXPECT_GT(move().direction_B.x(), 0.0);  // backing off, forwards
  EXPECT_NEAR(move().distance_m, 0.01, 1e-9);
  EXPECT_EQ(countEventsSaying(r.book.events, "runs on again"), 2);
}

// The back-off runs against A's motion, which on a leg that must come back
// to its target is not the leg's direction: the return leg, started past
// the origin, runs backwards and backs off forwards.
TEST(SearchBehaviour, TheRetrysBackOffRunsAgainstTheMotionNotTheLeg) {
  Rig r;
  r.startLegs();
  r.endLeg();
  ASSERT_EQ(r.search.leg(), -1);
  r.scene.moveBy(V(0.02, 0, 0));  // the backward leg turned back 20 mm short of the origin
  r.endLeg();
  ASSERT_EQ(r.search.leg(), +1);
  const auto* leg = dynamic_cast<const CoordinatedMove*>(r.port.active());
  ASSERT_NE(leg, nullptr);
  ASSERT_LT(leg->params().direction_B.x(), 0.0);
  r.tick(r.straight());  // the pull under the re-arm level on this leg
  r.scene.tension_N = 1.05 * r.params.pipeline.turn_back_fraction * r.safety.max_tension_N;
  r.tick(r.straight());
  ASSERT_EQ(countEventsSaying(r.book.events, "runs on again"), 1);
  const auto* back = dynamic_cast<const CoordinatedMove*>(r.port.active());
  ASSERT_NE(back, nullptr);
  EXPECT_GT(back->params().direction_B.x(), 0.0);
  EXPECT_NEAR(back->params().distance_m, 0.01, 1e-9);
}

// A back-off that leaves the pull near the limit (the turn-back not re-armed)
// turns the leg back rather than run on into the contact unguarded.
TEST(SearchBehaviour, ABackOffThatLeavesThePullNearTheLimitTurnsTheLegBack) {
  Rig r;
  r.startLegs();
  r.scene.tension_N = 1.05 * r.params.pipeline.turn_back_fraction * r.safety.max_tension_N;
  r.tick(r.straight());
  ASSERT_EQ(countEventsSaying(r.book.events, "runs on again"), 1);
  r.run(5, r.straight());  // still near the limit
  EXPECT_EQ(r.endLeg(), R::kRunning);
  EXPECT_EQ(countEventsSaying(r.book.events, "the pull stayed near the limit as the leg backed off: the search leg turns back"), 1);
  EXPECT_EQ(r.search.leg(), -1);
}

// A contact in hand whose wrists' pulls came back within the contact angle
// (not yet released: that needs half of it) still turns the leg back.
TEST(SearchBehaviour, ALegWithAContactInHandTurnsBackThoughTheDloLiesStraight) {
  Rig r;
  r.startLegs();
  const double half_span = 0.5 * (r.scene.p_L - r.scene.p_R).norm();
  const double contact = r.params.pipeline.contact_angle_rad;
  const double bent_m = half_span * std::tan(1.5 * contact), near_m = half_span * std::tan(0.75 * contact);
  const V peg = 0.5 * (r.scene.p_R + r.scene.p_L) - V(bent_m, 0, 0);
  r.run(60, r.peg(peg));
  ASSERT_TRUE(r.tracker.inContact());
  r.scene.moveBy(V(near_m - bent_m, 0, 0));  // the grippers come back towards the peg
  r.run(5, r.peg(peg));
  ASSERT_TRUE(r.tracker.inContact());
  ASSERT_TRUE(r.tracker.linedUp(r.ctx(r.scene.peg(peg))));
  expectTurnsBack(r, r.peg(peg));
}

// A leg that starts with the DLO still wrapped on what the last one found
// (the tracker awaits its release, no contact in hand) turns back when the
// pull rises to the limit there: backing off would pull it into the wrap.
TEST(SearchBehaviour, ALegStartingOnTheLastLegsWrapTurnsBackRatherThanBackOffIntoIt) {
  Rig r;
  r.startLegs();
  const V front(0.37, 0.0, 0.03);
  r.run(60, r.peg(front));
  ASSERT_TRUE(r.converged());
  r.endLeg(r.peg(front));  // reversed: the contact fixed, its release awaited
  ASSERT_EQ(r.search.leg(), -1);
  ASSERT_FALSE(r.tracker.inContact());
  ASSERT_FALSE(r.tracker.linedUp(r.ctx(r.scene.peg(front))));
  r.run(5, r.peg(front));  // the pull under the re-arm level: the leg's turn-back armed
  expectTurnsBack(r, r.peg(front));
  EXPECT_EQ(r.search.leg(), +1);
}

/// The forward leg turned back at the tension, so the turn-back re-arms
/// only kRearmBand under its level; the backward leg ends with the pull
/// between the two, and the last leg starts with it. The retry off: only
/// the turn-back is looked at.
void startTheLastLegNearTheLimit(Rig& r) {
  r.startLegs();
  r.run(20, r.straight());
  const double limit = r.safety.max_tension_N, fraction = r.params.pipeline.turn_back_fraction;
  r.scene.tension_N = (fraction + 0.02) * limit;
  r.tick(r.straight());
  ASSERT_EQ(countEventsSaying(r.book.events, "the search leg turns back"), 1);
  ASSERT_EQ(r.search.leg(), -1);
  r.scene.tension_N = (fraction - TurnBack::kRearmBand - 0.05) * limit;  // the backward leg's pull falls: re-armed
  r.run(5, r.straight());
  r.scene.tension_N = (fraction - 0.5 * TurnBack::kRearmBand) * limit;  // over the re-arm level, under the turn-back's
  r.run(5, r.straight());
  ASSERT_EQ(r.port.aborted.size(), 1u);
  r.scene.moveBy(V(-r.params.pipeline.sweep_distance_m, 0, 0));
  r.endLeg();  // the backward leg ends at -sweep_distance with that pull
  ASSERT_EQ(r.search.leg(), +1);
}

Params retryOff(bool rearm) {
  Params p = test::defaultParams();
  p.pipeline.turn_back_retry = false;
  p.pipeline.turn_back_rearm_per_leg = rearm;
  return p;
}

// The last leg starts with the pull near the limit (above): it runs on
// while the pull rises past the turn-back level, and turns back only once
// the pull has fallen under the re-arm level on this leg. With
// turn_back_rearm_per_leg off it turns back in its first tick.
TEST(SearchBehaviour, ALegStartingWithThePullNearTheLimitTurnsBackOnlyOnceItFell) {
  for (const bool rearm : {true, false}) {
    Rig r(retryOff(rearm));
    startTheLastLegNearTheLimit(r);
    const double limit = r.safety.max_tension_N, fraction = r.params.pipeline.turn_back_fraction;
    r.scene.tension_N = (fraction + 0.02) * limit;
    const R after_rise = r.run(20, r.straight());
    if (!rearm) {
      EXPECT_EQ(after_rise, R::kDone);  // the last leg turned back: the search is done
      EXPECT_EQ(countEventsSaying(r.book.events, "the search leg turns back"), 2);
      EXPECT_EQ(r.port.aborted.size(), 2u);
      continue;
    }
    EXPECT_EQ(after_rise, R::kRunning);
    EXPECT_EQ(countEventsSaying(r.book.events, "the search leg turns back"), 1);
    EXPECT_EQ(r.port.aborted.size(), 1u);
    r.scene.tension_N = (fraction - TurnBack::kRearmBand - 0.05) * limit;  // the DLO unwraps, the pull falls
    EXPECT_EQ(r.run(5, r.straight()), R::kRunning);
    r.scene.tension_N = (fraction + 0.02) * limit;
    EXPECT_EQ(r.tick(r.straight()), R::kDone);
    EXPECT_EQ(countEventsSaying(r.book.events, "the search leg turns back"), 2);
    EXPECT_EQ(r.port.aborted.size(), 2u);
  }
}

// Let go, a pull that goes on rising turns the leg back halfway from the
// turn-back level to the limit, rather than run on to the limit (where A
// would stop the run).
TEST(SearchBehaviour, ALegLetGoTurnsBackHalfwayFromTheTurnBackLevelToTheLimit) {
  Rig r(retryOff(true));
  startTheLastLegNearTheLimit(r);
  const double limit = r.safety.max_tension_N, fraction = r.params.pipeline.turn_back_fraction;
  const double halfway = 0.5 * (fraction + 1.0);
  r.scene.tension_N = (halfway - 0.01) * limit;
  EXPECT_EQ(r.run(20, r.straight()), R::kRunning);
  EXPECT_EQ(r.port.aborted.size(), 1u);
  r.scene.tension_N = (halfway + 0.01) * limit;
  ASSERT_LT(r.scene.tension_N, limit);
  EXPECT_EQ(r.tick(r.straight()), R::kDone);
  EXPECT_TRUE(r.port.wasAborted("tension near the limit"));
  EXPECT_EQ(r.port.aborted.size(), 2u);
  EXPECT_EQ(countEventsSaying(r.book.events, "the search leg turns back"), 2);
}

const V kTwoPeg1(0.37, -0.03, 0.03), kTwoPeg2(0.395, 0.08, 0.03);

// Peg 1 converges on the first leg, the DLO moves on to both pegs at once
// (two pegs), and the manoeuvre is taken as made.
void twoPegsMet(Rig& r) {
  r.startLegs();
  EXPECT_TRUE(r.search.trackerMode(true, false).two_pegs_allowed);
  r.run(60, r.peg(kTwoPeg1));
  ASSERT_TRUE(r.converged());
  r.scene.moveBy(V(0.06, 0, 0));
  EXPECT_EQ(r.run(3, [&] { return r.scene.pegs(kTwoPeg1, kTwoPeg2); }), R::kTwoPegs);
  r.tracker.clearTwoPegs();
  r.search.markTwoPegsDone();
}

TEST(SearchBehaviour, TwoPegsAtOnceHandOverToTheManoeuvreOncePerLeg) {
  Rig r;
  twoPegsMet(r);
  const V peg1 = kTwoPeg1, peg2 = kTwoPeg2;
  EXPECT_FALSE(r.search.trackerMode(true, false).two_pegs_allowed);
  // The leg ends on the contact after peg 1 not yet estimated: the probe
  // has it first, once (ProbeBehaviour), and hands back with its motion
  // ended; then the next leg, which may have its own two pegs.
  EXPECT_EQ(r.endLeg([&] { return r.scene.pegs(peg1, peg2); }), R::kProbe);
  EXPECT_TRUE(r.tracker.chainedPending(r.book));
  EXPECT_FALSE(r.search.trackerMode(true, false).two_pegs_allowed);
  EXPECT_EQ(r.tick([&] { return r.scene.pegs(peg1, peg2); }), R::kRunning);
  EXPECT_TRUE(r.search.trackerMode(true, false).two_pegs_allowed);
}

TEST(SearchBehaviour, WithNoProbeALegEndsWhatItFound) {
  Params p = test::defaultParams();
  p.pipeline.probe_turn_rad = 0.0;
  Rig r(p);
  twoPegsMet(r);
  EXPECT_EQ(r.endLeg([&] { return r.scene.pegs(kTwoPeg1, kTwoPeg2); }), R::kRunning);
  EXPECT_TRUE(r.search.trackerMode(true, false).two_pegs_allowed);
  EXPECT_FALSE(r.tracker.chainedPending(r.book));  // the reversal ended it
}

// A leg ends on the chain with the other span bent off it by a contact the
// tracker did not open (it holds one record at a time): the bent span goes
// to the probe before the reversal, once per leg.
void fixedOnPegAtLegEnd(Rig& r) {
  r.tracker.setDloLength(0.40, 0.0);
  r.startLegs();
  r.run(60, r.peg(kTwoPeg1));
  ASSERT_TRUE(r.converged());
  // As a chained contact's record ends while the DLO stays on it: fixed, in contact.
  r.book.fixActive(r.ctx(r.scene.peg(kTwoPeg1)), r.port, "test");
  ASSERT_TRUE(r.tracker.inContact());
}

TickContext leftBentOff(const Rig& r, const V& end, double deg = 8.0) {
  const V to_L = Eigen::AngleAxisd(deg * std::numbers::pi / 180.0, V::UnitZ()) * (end - r.scene.p_L);
  return r.scene.ctx(end, r.scene.p_L + to_L);
}

// A leg ending as a span turns off the chain (2.5 deg: more than
// new_contact_angle, less than the bent test's twice it) met a contact in
// its last mm: it goes on leg_extension_m once, then reverses.
TEST(SearchBehaviour, ALegEndingAsASpanTurnsOffTheChainGoesOnOnceThenReverses) {
  Rig r;
  fixedOnPegAtLegEnd(r);
  const V end = *r.book.chain_end_L;
  const int legs = r.port.countStarted("A");
  EXPECT_EQ(r.endLeg([&] { return leftBentOff(r, end, 2.5); }), R::kRunning);
  EXPECT_EQ(r.search.leg(), +1);
  EXPECT_EQ(r.port.countStarted("A"), legs + 1);
  EXPECT_NE(r.book.events.all().back().text.find("the leg goes on 15 mm"), std::string::npos);
  EXPECT_EQ(r.endLeg([&] { return leftBentOff(r, end, 2.5); }), R::kRunning);
  EXPECT_EQ(r.search.leg(), -1);
  EXPECT_EQ(r.port.countStarted("A"), legs + 2);
}

// A leg resumed past its end after it went on (the two-peg manoeuvre or a
// route moved the DLO there) ends where it is, in its own direction.
TEST(SearchBehaviour, ALegResumedPastItsEndAfterItWentOnDoesNotTurnBackAlongIt) {
  Rig r;
  fixedOnPegAtLegEnd(r);
  const V end = *r.book.chain_end_L;
  ASSERT_EQ(r.endLeg([&] { return leftBentOff(r, end, 2.5); }), R::kRunning);
  ASSERT_EQ(r.search.leg(), +1);
  r.scene.moveBy(V(r.params.pipeline.sweep_distance_m + 0.02, 0, 0));
  r.search.startLeg(r.ctx(r.scene.straight()), r.port);
  const auto* a = dynamic_cast<const CoordinatedMove*>(r.port.active());
  ASSERT_NE(a, nullptr);
  EXPECT_GT(a->params().direction_B.x(), 0.0);
  EXPECT_LE(a->params().distance_m, 1e-3);
}

// Not a leg that turned back near the tension limit (going on would pull the
// DLO tighter), nor with leg_extension_m = 0.
TEST(SearchBehaviour, ALegThatTurnedBackOrWithNoExtensionReversesAtOnce) {
  for (const double extension_m : {0.015, 0.0}) {
    Params p = test::defaultParams();
    p.pipeline.leg_extension_m = extension_m;
    Rig r(p);
    fixedOnPegAtLegEnd(r);
    const V end = *r.book.chain_end_L;
    if (extension_m > 0.0) {
      r.scene.tension_N = 1.05 * p.pipeline.turn_back_fraction * r.safety.max_tension_N;
      r.tick([&] { return leftBentOff(r, end, 2.5); });
      ASSERT_TRUE(r.port.wasAborted("tension near the limit"));
    } else {
      r.endLeg([&] { return leftBentOff(r, end, 2.5); });
    }
    EXPECT_EQ(r.search.leg(), -1) << extension_m;
    for (const PipelineEvent& e : r.book.events.all()) EXPECT_EQ(e.text.find("goes on"), std::string::npos) << e.text;
  }
}

TEST(SearchBehaviour, ALegEndingWithASpanBentOffTheChainProbesIt) {
  Rig r;
  fixedOnPegAtLegEnd(r);
  const V end = *r.book.chain_end_L;
  EXPECT_EQ(r.endLeg([&] { return leftBentOff(r, end); }), R::kProbe);
  EXPECT_TRUE(r.tracker.chainedPending(r.book));
  EXPECT_EQ(r.tracker.pendingSpan(r.book), Arm::kLeft);
  EXPECT_EQ(r.search.leg(), +1);  // not reversed yet
}

// The probe's turn of that span (here for the search's rig, which brings
// the leg to the probe): C of the left arm about the guess, the left
// wrist's pull kept as it was when the turn started, so its lines never
// cross and the estimate never converges. With the left gripper kept still
// (an arm at the end of its reach does not follow C) the turn ends once it
// has made no half degree for probe_stall_s, says so, and the probe turns
// back; with the gripper going round the circle (2.5 deg/s) it runs on, and
// with the stall check off a still gripper waits.
TEST(ProbeBehaviour, ATurnWhoseArmStopsEndsAfterTheStallTime) {
  for (const char* mode : {"still", "going round", "check off"}) {
    SCOPED_TRACE(mode);
    Params p = test::defaultParams();
    ASSERT_DOUBLE_EQ(p.pipeline.probe_stall_s, 2.0);
    if (std::string(mode) == "check off") p.pipeline.probe_stall_s = 0.0;
    Rig r(p);
    fixedOnPegAtLegEnd(r);
    const V end = *r.book.chain_end_L;
    ASSERT_EQ(r.endLeg([&] { return leftBentOff(r, end); }), R::kProbe);
    ProbeBehaviour probe(p.estimator, p.pipeline);
    probe.start(r.ctx(leftBentOff(r, end)), r.tracker, r.book, r.port);
    r.port.tick(r.ctx(leftBentOff(r, end)));
    const auto* c = r.port.activeAs<CircleAround>();
    ASSERT_NE(c, nullptr);
    ASSERT_EQ(c->params().mover, Arm::kLeft);
    const V centre = c->params().center_B;
    const double step_rad = c->params().angle_rad * 0.05 / 100.0;  // a twentieth of the turn per 100 ticks
    const double t0 = r.scene.t_s;
    double stalled_s = -1.0;
    const V f_L = leftBentOff(r, end).f_L_B;  // kept: parallel lines, which never cross
    for (int k = 0; k < 1000 && stalled_s < 0.0; ++k) {  // 4 s
      if (std::string(mode) == "going round") {
        r.scene.p_L = centre + Eigen::AngleAxisd(step_rad, V::UnitZ()) * (r.scene.p_L - centre);
      }
      TickContext ctx = r.ctx(leftBentOff(r, end));
      ctx.f_L_B = f_L;
      probe.step(ctx, r.search, r.tracker, r.book, r.port);
      r.port.tick(ctx);
      r.scene.advance();
      if (countEventsSaying(r.book.events, "no longer follows C") > 0) stalled_s = ctx.t_s - t0;
    }
    if (std::string(mode) == "still") {
      EXPECT_NEAR(stalled_s, 2.0, 0.02);
      EXPECT_EQ(countEventsSaying(r.book.events, "did not converge in 1 turn (stalled)"), 1);
      EXPECT_NE(probe.stateName().find("back to where the leg ended"), std::string::npos) << probe.stateName();
    } else {
      EXPECT_LT(stalled_s, 0.0);
      EXPECT_NE(probe.stateName().find("left span turns"), std::string::npos) << probe.stateName();
    }
  }
}

TEST(SearchBehaviour, WithNoProbeALegEndingWithABentSpanReverses) {
  Params p = test::defaultParams();
  p.pipeline.probe_turn_rad = 0.0;
  Rig r(p);
  fixedOnPegAtLegEnd(r);
  const V end = *r.book.chain_end_L;
  EXPECT_EQ(r.endLeg([&] { return leftBentOff(r, end); }), R::kRunning);
  EXPECT_EQ(r.search.leg(), -1);
  EXPECT_EQ(r.book.active, -1);
}

TEST(SearchBehaviour, RouteMotionHandsOverOnceWPassedAfterConvergence) {
  Params p = test::defaultParams();
  p.pipeline.motion = PipelineParams::Motion::kRoute;
  Rig r(p);
  r.startLegs();
  const V peg(0.37, -0.03, 0.03);
  r.run(60, r.peg(peg));
  ASSERT_TRUE(r.converged());
  const double converged_s = r.book.contacts[0].converged_s;
  // Within W the search goes on (the two-peg test runs its course).
  EXPECT_EQ(r.run(static_cast<int>((p.estimator.W_s - 0.3) / r.scene.dt_s), r.peg(peg)), R::kRunning);
  const R res = r.run(static_cast<int>(0.6 / r.scene.dt_s), r.peg(peg));
  EXPECT_EQ(res, R::kRoute);
  EXPECT_GE(r.scene.t_s - r.scene.dt_s - converged_s, p.estimator.W_s);
}

TEST(SearchBehaviour, SearchMotionNeverRoutes) {
  Rig r;  // motion: search (default.yaml)
  r.startLegs();
  const V peg(0.37, -0.03, 0.03);
  EXPECT_EQ(r.run(static_cast<int>((r.params.estimator.W_s + 1.0) / r.scene.dt_s), r.peg(peg)), R::kRunning);
  EXPECT_TRUE(r.converged());
}

// The guarded descent: a wrist's vertical pull changing by half of f_d stops
// it (something below the DLO), unless that wrist is low enough for the end
// hanging beyond its grasp to reach the table (the end lands there; on 64
// generated tuning cells 18 descents stopped so, and the search ran above
// the posts).
TEST(SearchBehaviour, TheDescentStopsOnAVerticalPullChangeButNotOnTheWristsOwnEndLanding) {
  for (const double hanging_left_m : {0.0, 0.05, 0.12}) {
    Rig r;
    r.scene.moveBy(V(0, 0, 0.07));  // grippers at z = 0.10 m
    r.search.setHanging(0.02, hanging_left_m);
    r.begin();
    r.run(10, r.straight());
    ASSERT_TRUE(r.port.aborted.empty());
    // The left wrist's pull changes upward by half of f_d.
    const R res = r.run(5, [&] {
      TickContext c = r.scene.straight();
      c.f_L_B.z() += 0.5 * r.params.pipeline.tension_N;
      return c;
    });
    EXPECT_EQ(res, R::kRunning);
    // 0 (unknown) and 5 cm of end cannot reach the table from 10 cm: the
    // descent stops; 12 cm lands there: it goes on.
    const bool expect_stop = hanging_left_m < 0.08;
    EXPECT_EQ(r.port.wasAborted("the descent met something below"), expect_stop) << hanging_left_m;
    EXPECT_EQ(countEvents(r.book.events, K::kRecovery), expect_stop ? 1 : 0) << hanging_left_m;
  }
}

}  // namespace
}  // namespace capstan::engine
