// TwoPegBehaviour (Algorithm 3, lines 6-11: two pegs met at once) through a
// fake MotionPort: it drops the estimate that leaned on both pegs, turns the
// DLO off one peg with C, estimates the one left, then the mirror, and
// hands back to the search at the recovery pose.

#include "engine/pipeline/two_peg_behaviour.h"

#include "engine/pipeline/contact_geometry.h"
#include "engine/primitives/circle_around.h"

#include "fake_port.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <functional>
#include <numbers>
#include <optional>
#include <utility>
#include <vector>

namespace capstan::engine {
namespace {

using test::countEvents;
using K = PipelineEvent::Kind;
using R = TwoPegBehaviour::Result;
using V = Eigen::Vector3d;

// As in contact_tracker_test: the second peg touched once the grippers moved
// on from x = 0.40 to 0.46, within W of the first's estimate.
const V kPeg1(0.37, -0.03, 0.03);
const V kPeg2(0.395, 0.08, 0.03);

// The paper's straight spans (EI = 0): the synthetic lines through a peg are
// then exactly what the estimator expects even where the DLO bends 60 deg
// (with the default EI its lines are moved by the elastica's offset, 1.6 mm
// there; contact_tracker_test covers the defaults at milder bends).
Params straightSpans() {
  Params p = test::defaultParams();
  p.model.bending_stiffness_Nm2 = 0.0;
  return p;
}

struct Rig {
  Rig()
      : params(straightSpans()),
        port(scene.graph(params.model)),
        book(params.estimator),
        tracker(params.model, params.estimator, params.pipeline, EstimatorKind::kTwoSensor),
        search(params.estimator, params.pipeline),
        two_pegs(params.model, params.estimator, params.pipeline) {}

  TickContext ctx(TickContext c) {
    c.graph = &port.graph();
    return c;
  }
  /// The search's tracker until two pegs are pending, then the manoeuvre
  /// starts as the pipeline starts it.
  /// `move_m`: how far the grippers go on from the first estimate's
  /// convergence to the second peg.
  void meetTwoPegs(std::optional<int> leg = std::nullopt, double move_m = 0.06) {
    ContactTracker::Mode m = search.trackerMode(true, false);
    for (int k = 0; k < 60; ++k, scene.advance()) tracker.step(ctx(scene.peg(kPeg1)), m, book, port);
    scene.moveBy(V(move_m, 0, 0));
    for (int k = 0; k < 3 && !tracker.twoPegsPending(); ++k, scene.advance()) {
      tracker.step(ctx(scene.pegs(kPeg1, kPeg2)), m, book, port);
    }
    ASSERT_TRUE(tracker.twoPegsPending());
    tracker.clearTwoPegs();
    search.markTwoPegsDone();
    const TickContext c = ctx(scene.pegs(kPeg1, kPeg2));
    two_pegs.start(c, leg.value_or(search.leg()), tracker, book, port);
    twists = port.tick(c);
    scene.advance();
  }
  template <class F>
  R tick(F make) {
    const TickContext c = ctx(make());
    const R r = two_pegs.step(c, search, tracker, book, port);
    twists = port.tick(c);
    scene.advance();
    return r;
  }
  /// Ends the running C; the next tick starts what follows.
  template <class F>
  R endMove(F make) {
    port.endActive(ctx(make()));
    return tick(make);
  }
  auto peg(const V& p) {
    return [this, p] { return scene.peg(p); };
  }
  auto straight() {
    return [this] { return scene.straight(); };
  }
  /// The DLO on kPeg2, the tension limit `limits` gives.
  auto onPeg2Under(const SafetyLimits* limits) {
    return [this, limits] {
      TickContext c = scene.peg(kPeg2);
      c.safety = limits;
      return c;
    };
  }

  Params params;
  test::Scene scene;
  test::FakePort port;
  ContactBook book;
  ContactTracker tracker;
  SearchBehaviour search;
  TwoPegBehaviour two_pegs;
  ArmTwists twists;
};

TEST(TwoPegBehaviour, StartDropsTheEstimateOnBothPegsAndTurnsTheRightArmForwards) {
  Rig r;
  r.meetTwoPegs();
  EXPECT_TRUE(test::contactPoints(r.port.graph()).empty());  // leaned on both pegs: not a point
  EXPECT_TRUE(r.book.contacts.empty());
  EXPECT_EQ(r.book.active, -1);
  EXPECT_FALSE(r.tracker.inContact());
  EXPECT_TRUE(r.port.wasAborted("two pegs at once"));
  EXPECT_EQ(countEvents(r.book.events, K::kRecovery), 1);
  EXPECT_EQ(r.port.started, (std::vector<std::string>{"C"}));
  EXPECT_EQ(r.two_pegs.stateName(), "two pegs: right arm forwards (C)");
  EXPECT_GT(r.twists.V_R.x(), 0.0);
}

/// The manoeuvre's Cs as (mover, signed angle in deg, + counterclockwise),
/// each ended as soon as it starts, the holds given up on their 2 W.
std::vector<std::pair<Arm, double>> manoeuvreCs(Rig& r) {
  std::vector<std::pair<Arm, double>> cs;
  for (int k = 0; k < 20000 && cs.size() < 6; ++k) {
    if (const CircleAround* c = r.port.activeAs<CircleAround>()) {
      cs.emplace_back(c->params().mover, c->params().angle_rad * 180.0 / std::numbers::pi);
      r.endMove(r.straight());
    } else {
      r.tick(r.straight());
    }
  }
  return cs;
}

TEST(TwoPegBehaviour, TheArmTurningItsSpanOffThePegsCirclesTwoPegLeaveTheOtherThetaD) {
  // Met on a forward leg: L backwards (and R backwards in the mirror) turns
  // its span off the pegs, by two_peg_leave (10 deg); R forwards (and L
  // forwards) by theta_d (20 deg); each arm back where it started. The right
  // arm stands at -y of p_i, so forwards (+x) is counterclockwise about it
  // for the right arm (a positive angle) and clockwise for the left.
  Rig r;
  r.meetTwoPegs(+1);
  const std::vector<std::pair<Arm, double>> fwd = manoeuvreCs(r);
  ASSERT_EQ(fwd.size(), 6u);
  const std::vector<std::pair<Arm, double>> want = {{Arm::kRight, 20.0}, {Arm::kLeft, 10.0},  {Arm::kRight, -30.0},
                                                    {Arm::kLeft, -30.0}, {Arm::kRight, 10.0}, {Arm::kLeft, 20.0}};
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(fwd[i].first, want[i].first) << "C " << i;
    EXPECT_NEAR(fwd[i].second, want[i].second, 1e-9) << "C " << i;
  }
  // Met on a backward leg the other arms leave: R forwards by 10 deg first.
  Rig b;
  b.meetTwoPegs(-1);
  const std::vector<std::pair<Arm, double>> bwd = manoeuvreCs(b);
  ASSERT_EQ(bwd.size(), 6u);
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_EQ(bwd[i].first, want[i].first) << "C " << i;
  EXPECT_NEAR(bwd[0].second, 10.0, 1e-9);
  EXPECT_NEAR(bwd[1].second, 20.0, 1e-9);
  EXPECT_NEAR(bwd[2].second, -30.0, 1e-9);
  EXPECT_NEAR(bwd[3].second, -30.0, 1e-9);
  EXPECT_NEAR(bwd[4].second, 20.0, 1e-9);
  EXPECT_NEAR(bwd[5].second, 10.0, 1e-9);
  // The event says so.
  const std::vector<PipelineEvent>& ev = b.book.events.all();
  EXPECT_TRUE(std::any_of(ev.begin(), ev.end(), [](const PipelineEvent& e) {
    return e.text.rfind("two pegs: R forwards and L backwards by 10 deg and 20 deg about", 0) == 0;
  }));
}

TEST(TwoPegBehaviour, MovesThenEstimatesThePegLeftAndFixesItBeforeTheMirror) {
  Rig r;
  r.meetTwoPegs();
  EXPECT_EQ(r.tick(r.peg(kPeg2)), R::kRunning);  // C runs: no estimate meanwhile
  EXPECT_TRUE(r.book.contacts.empty());
  r.endMove(r.peg(kPeg2));
  EXPECT_EQ(r.two_pegs.stateName(), "two pegs: left arm backwards (C)");
  EXPECT_LT(r.twists.V_L.x(), 0.0);
  r.endMove(r.peg(kPeg2));
  EXPECT_EQ(r.two_pegs.stateName(), "two pegs: estimate the peg left (eq. 5)");
  EXPECT_EQ(r.port.countStarted("C"), 2);
  // The DLO is left on one peg, holding still: it converges, is refined
  // for two_peg_refine_s, then fixed, and the mirror starts.
  const int converged_before = countEvents(r.book.events, K::kConverged);
  int ticks = 0;
  while (r.port.countStarted("C") == 2 && ticks < 2000) {
    EXPECT_EQ(r.tick(r.peg(kPeg2)), R::kRunning);
    ++ticks;
  }
  EXPECT_EQ(countEvents(r.book.events, K::kConverged), converged_before + 1);
  ASSERT_EQ(r.book.contacts.size(), 1u);
  const ContactRecord& rec = r.book.contacts[0];
  EXPECT_TRUE(rec.fixed);
  EXPECT_GE(rec.fixed_s - rec.converged_s, r.params.pipeline.two_peg_refine_s);
  EXPECT_LT(rec.fixed_s - rec.converged_s, r.params.pipeline.two_peg_refine_s + 0.05);
  EXPECT_LT((rec.estimate_B - kPeg2).norm(), 0.5e-3);
  const FeaturePoint* fp = r.port.graph().find(rec.point_id);
  ASSERT_NE(fp, nullptr);
  EXPECT_TRUE(fp->fixed);
  EXPECT_FALSE(r.book.last_fixed.has_value());
  EXPECT_FALSE(r.tracker.inContact());
  EXPECT_EQ(r.two_pegs.stateName(), "two pegs: right arm backwards (C)");
  EXPECT_LT(r.twists.V_R.x(), 0.0);
}

// The first hold after the pressing arm's C turned its span by `turn_deg`
// about the peg it leans on: on a forward leg (`leg` +1) the right gripper
// circles kPeg1, its line passing kPeg1 all the way, while the left span
// lies on `other_on`; on a backward one (-1) the left gripper circles kPeg2,
// the right span on `other_on`. The leaving arm's C does not turn. Then the
// hold, the DLO on the pressed peg alone or still on both pegs. Returns the
// records after it.
std::vector<ContactRecord> firstHoldAfterPressing(Rig& r, int leg, const V& other_on, bool hold_on_both,
                                                   double turn_deg = 20.0) {
  r.meetTwoPegs(leg);
  const bool right = leg > 0;
  const V& pressed = right ? kPeg1 : kPeg2;
  const auto during = [&] { return right ? r.scene.pegs(kPeg1, other_on) : r.scene.pegs(other_on, kPeg2); };
  if (!right) r.endMove(during);  // R's C, the leaving one on a backward leg
  EXPECT_EQ(r.two_pegs.stateName(), right ? "two pegs: right arm forwards (C)" : "two pegs: left arm backwards (C)");
  const double step = (turn_deg * std::numbers::pi / 180.0) / 100.0;
  Eigen::Vector3d& mover = right ? r.scene.p_R : r.scene.p_L;
  for (int k = 0; k < 100; ++k) {
    const Eigen::Vector2d d = (mover - pressed).head<2>();
    mover.head<2>() = pressed.head<2>() + Eigen::Rotation2Dd(step) * d;
    r.tick(during);
  }
  r.endMove(during);
  if (right) r.endMove(during);  // L's C, the leaving one on a forward leg
  EXPECT_EQ(r.two_pegs.stateName(), "two pegs: estimate the peg left (eq. 5)");
  const auto hold = [&] { return hold_on_both ? r.scene.pegs(kPeg1, kPeg2) : r.scene.peg(pressed); };
  for (int ticks = 0; r.two_pegs.stateName() == "two pegs: estimate the peg left (eq. 5)" && ticks < 2000; ++ticks) {
    r.tick(hold);
  }
  EXPECT_EQ(r.two_pegs.stateName(), "two pegs: right arm backwards (C)");
  return r.book.contacts;
}

bool saidLeansOnTwo(const Rig& r) {
  return test::countEventsSaying(r.book.events, "the DLO leans on two contacts, not fixed") > 0;
}

TEST(TwoPegBehaviour, TheFirstHoldFixesThePegItsPressingSpanTurnedAbout) {
  for (const int leg : {+1, -1}) {
    Rig r;
    const V& pressed = leg > 0 ? kPeg1 : kPeg2;
    const std::vector<ContactRecord> fixed = firstHoldAfterPressing(r, leg, pressed, false);
    ASSERT_EQ(fixed.size(), 1u) << "leg " << leg;
    EXPECT_TRUE(fixed[0].fixed);
    EXPECT_LT((fixed[0].estimate_B - pressed).norm(), 0.5e-3) << "leg " << leg;
    EXPECT_FALSE(saidLeansOnTwo(r));
  }
}

TEST(TwoPegBehaviour, AFirstHoldStillOnBothPegsIsNotFixedWhereTheirLinesCross) {
  // The leaving span did not turn off its peg: eq. (5)'s lines cross beyond
  // both pegs, 5 cm and more from the one the pressing span's lines crossed
  // at. The pressing arm is R on a forward leg, L on a backward one.
  for (const int leg : {+1, -1}) {
    Rig r;
    const V& other = leg > 0 ? kPeg2 : kPeg1;
    EXPECT_TRUE(firstHoldAfterPressing(r, leg, other, true).empty()) << "leg " << leg;
    EXPECT_TRUE(saidLeansOnTwo(r));
    EXPECT_EQ(countEvents(r.book.events, K::kFixed), 0);
    EXPECT_EQ(r.port.graph().points().size(), 2u);  // the grippers only
  }
  // That crossing is what the hold fixes without the check, and where the
  // pressing span turned less than triangulation_spread (here not at all),
  // for its lines' crossing says nothing then.
  const auto fixesTheCrossing = [](Rig& r, double turn_deg) {
    const std::vector<ContactRecord> fixed = firstHoldAfterPressing(r, +1, kPeg2, true, turn_deg);
    ASSERT_EQ(fixed.size(), 1u);
    EXPECT_GT((fixed[0].estimate_B - kPeg1).norm(), 0.04);
    EXPECT_GT((fixed[0].estimate_B - kPeg2).norm(), 0.04);
    EXPECT_FALSE(saidLeansOnTwo(r));
  };
  {
    Rig r;
    r.params.pipeline.two_peg_hold_check = false;
    r.two_pegs = TwoPegBehaviour(r.params.model, r.params.estimator, r.params.pipeline);
    fixesTheCrossing(r, 20.0);
  }
  {
    Rig r;
    fixesTheCrossing(r, 0.0);
  }
}

TEST(TwoPegBehaviour, AHoldOnAPegThisLegAlreadyFixedEndsAtOnce) {
  // A hook's post met as two pegs: after the mirror the DLO lies on the peg
  // the first hold fixed. The tracker drops it as the same contact again,
  // and the hold moves on then, not after 2 W.
  Rig r;
  r.meetTwoPegs();
  r.endMove(r.peg(kPeg2));
  r.endMove(r.peg(kPeg2));
  for (int ticks = 0; r.port.countStarted("C") == 2 && ticks < 2000; ++ticks) r.tick(r.peg(kPeg2));
  ASSERT_EQ(r.book.contacts.size(), 1u);
  ASSERT_TRUE(r.book.contacts[0].fixed);
  r.endMove(r.peg(kPeg2));
  r.endMove(r.peg(kPeg2));
  ASSERT_EQ(r.two_pegs.stateName(), "two pegs: estimate the peg left (eq. 5)");
  const double t0 = r.scene.t_s;
  for (int ticks = 0; r.two_pegs.stateName() == "two pegs: estimate the peg left (eq. 5)" && ticks < 2000; ++ticks) {
    EXPECT_EQ(r.tick(r.peg(kPeg2)), R::kRunning);
  }
  const double held_s = r.scene.t_s - t0;
  EXPECT_EQ(r.two_pegs.stateName(), "two pegs: right arm forwards (C)");
  EXPECT_LT(held_s, r.params.estimator.W_s);
  bool said = false;
  for (const PipelineEvent& e : r.book.events.all()) said |= e.text == "the same contact again: not a new point";
  EXPECT_TRUE(said);
  EXPECT_EQ(r.book.contacts.size(), 1u);
  EXPECT_EQ(countEvents(r.book.events, K::kFixed), 1);
}

// A limit the scene's force on kPeg2 is 0.94 of: past the turn-back
// fraction (0.85), under the limit itself (C would fail there and end the run).
SafetyLimits tightLimits(Rig& r) {
  const TickContext at_peg = r.scene.peg(kPeg2);
  SafetyLimits tight;
  tight.max_tension_N = std::max(at_peg.f_R_B.norm(), at_peg.f_L_B.norm()) / 0.94;
  return tight;
}

TEST(TwoPegBehaviour, ACNearTheTensionLimitStopsTurnsBackAQuarterAndTheManoeuvreGoesOn) {
  Rig r;
  // The first hold as it is without the skip (the next test has it).
  r.params.pipeline.two_peg_skip_pressed = false;
  r.two_pegs = TwoPegBehaviour(r.params.model, r.params.estimator, r.params.pipeline);
  r.meetTwoPegs();
  const TickContext at_peg = r.scene.peg(kPeg2);
  SafetyLimits roomy;
  const SafetyLimits tight = tightLimits(r);
  ASSERT_GT(std::max(at_peg.f_R_B.norm(), at_peg.f_L_B.norm()),
            r.params.pipeline.turn_back_fraction * tight.max_tension_N);
  auto under = [&r](const SafetyLimits* limits) { return r.onPeg2Under(limits); };
  const auto aborts = [&r] { return std::count(r.port.aborted.begin(), r.port.aborted.end(), "tension near the limit"); };
  EXPECT_EQ(r.tick(under(&roomy)), R::kRunning);
  EXPECT_EQ(r.two_pegs.stateName(), "two pegs: right arm forwards (C)");
  EXPECT_GT(r.twists.V_R.x(), 0.0);
  // Near the limit the C stops, and the same arm turns back first (a
  // quarter of theta_d), so that the manoeuvre does not go on at the limit.
  EXPECT_EQ(r.tick(under(&tight)), R::kRunning);
  EXPECT_TRUE(r.port.wasAborted("tension near the limit"));
  EXPECT_EQ(r.two_pegs.stateName(), "two pegs: right arm backwards (C, off the tension limit)");
  EXPECT_LT(r.twists.V_R.x(), 0.0);
  EXPECT_EQ(r.port.countStarted("C"), 2);
  // The back-off starts near the limit: it runs until the tension was under it once.
  for (int k = 0; k < 5; ++k) EXPECT_EQ(r.tick(under(&tight)), R::kRunning);
  EXPECT_EQ(r.two_pegs.stateName(), "two pegs: right arm backwards (C, off the tension limit)");
  EXPECT_EQ(aborts(), 1);
  // Reaching the limit again, the back-off just stops: no back-off of the
  // back-off; the manoeuvre's next move (L backwards) starts.
  EXPECT_EQ(r.tick(under(&roomy)), R::kRunning);
  EXPECT_EQ(r.tick(under(&tight)), R::kRunning);
  EXPECT_EQ(aborts(), 2);
  EXPECT_EQ(r.two_pegs.stateName(), "two pegs: left arm backwards (C)");
  EXPECT_EQ(r.port.countStarted("C"), 3);
  // That C stops near the limit once under it too, turns back, and the
  // hold that follows leaves no failed primitive for the pipeline to end
  // the run on.
  EXPECT_EQ(r.tick(under(&roomy)), R::kRunning);
  EXPECT_EQ(r.tick(under(&tight)), R::kRunning);
  EXPECT_EQ(r.two_pegs.stateName(), "two pegs: left arm forwards (C, off the tension limit)");
  EXPECT_EQ(r.tick(under(&roomy)), R::kRunning);
  EXPECT_EQ(r.tick(under(&tight)), R::kRunning);
  EXPECT_EQ(aborts(), 4);
  EXPECT_EQ(r.two_pegs.stateName(), "two pegs: estimate the peg left (eq. 5)");
  EXPECT_TRUE(r.port.active() == nullptr || r.port.active()->status().state != PrimitiveState::kFailed);
  int back_offs = 0;
  for (const PipelineEvent& e : r.book.events.all()) back_offs += e.text.find("turns back a quarter") != std::string::npos;
  EXPECT_EQ(back_offs, 2);
}

TEST(TwoPegBehaviour, TheFirstHoldAfterACStoppedNearTheTensionLimitIsSkipped) {
  // The pressed span met a contact the test had not seen: the hold would
  // lean on two and fix their lines' crossing. The mirror goes on, and its
  // hold is not skipped.
  Rig r;
  ASSERT_TRUE(r.params.pipeline.two_peg_skip_pressed);  // the default
  r.meetTwoPegs();
  const int converged_before = countEvents(r.book.events, K::kConverged);
  SafetyLimits roomy;
  const SafetyLimits tight = tightLimits(r);
  auto under = [&r](const SafetyLimits* limits) { return r.onPeg2Under(limits); };
  // A C under room, then at the limit: its back-off (`off_limit`) and the
  // next C (`next`) run to their ends. False if either state was not seen.
  const auto stopsAtTheLimit = [&](const char* off_limit, const char* next) {
    EXPECT_EQ(r.tick(under(&roomy)), R::kRunning);
    EXPECT_EQ(r.tick(under(&tight)), R::kRunning);
    if (r.two_pegs.stateName() != off_limit) return false;
    r.endMove(under(&roomy));
    if (r.two_pegs.stateName() != next) return false;
    r.endMove(under(&roomy));
    return true;
  };
  ASSERT_TRUE(stopsAtTheLimit("two pegs: right arm backwards (C, off the tension limit)",
                              "two pegs: left arm backwards (C)"))
      << r.two_pegs.stateName();
  EXPECT_EQ(r.two_pegs.stateName(), "two pegs: right arm backwards (C)");
  EXPECT_TRUE(r.book.contacts.empty());
  EXPECT_EQ(countEvents(r.book.events, K::kConverged), converged_before);
  bool said = false;
  for (const PipelineEvent& e : r.book.events.all()) said |= e.text.find("the hold would lean on two, skipped") != std::string::npos;
  EXPECT_TRUE(said);
  // The mirror's C stopping at the limit too: it turns back, and its hold
  // runs and fixes the peg the DLO is left on.
  ASSERT_TRUE(stopsAtTheLimit("two pegs: right arm forwards (C, off the tension limit)",
                              "two pegs: left arm forwards (C)"))
      << r.two_pegs.stateName();
  EXPECT_EQ(r.two_pegs.stateName(), "two pegs: estimate the peg left (eq. 5)");
  for (int ticks = 0; ticks < 2000 && r.two_pegs.stateName() == "two pegs: estimate the peg left (eq. 5)"; ++ticks) {
    r.tick(under(&roomy));
  }
  EXPECT_EQ(r.two_pegs.stateName(), "two pegs: right arm forwards (C)");
  ASSERT_EQ(r.book.contacts.size(), 1u);
  EXPECT_TRUE(r.book.contacts[0].fixed);
  EXPECT_LT((r.book.contacts[0].estimate_B - kPeg2).norm(), 0.5e-3);
  // The last two Cs, and the search resumes with the one point.
  EXPECT_EQ(r.endMove(under(&roomy)), R::kRunning);
  EXPECT_EQ(r.endMove(under(&roomy)), R::kResume);
  EXPECT_EQ(r.book.contacts.size(), 1u);
  EXPECT_EQ(test::contactPoints(r.port.graph()).size(), 1u);
}

TEST(TwoPegBehaviour, FullManoeuvreGivesUpPegsNotFoundAndResumesTheSearch) {
  Rig r;
  r.meetTwoPegs();
  std::vector<std::string> states{r.two_pegs.stateName()};
  std::vector<double> mover_x;  // the mover's forward speed at each C's first tick
  mover_x.push_back(r.twists.V_R.x());
  R res = R::kRunning;
  double estimate_s = 0.0;
  for (int guard = 0; guard < 20 && res == R::kRunning; ++guard) {
    if (r.two_pegs.stateName() == "two pegs: estimate the peg left (eq. 5)") {
      // Nothing found holding still: given up after 2 W.
      const double t0 = r.scene.t_s;
      while (res == R::kRunning && r.two_pegs.stateName() == states.back()) res = r.tick(r.straight());
      estimate_s = r.scene.t_s - t0;
    } else {
      res = r.endMove(r.straight());
    }
    if (res != R::kRunning) break;
    const std::string s = r.two_pegs.stateName();
    states.push_back(s);
    if (s.find("right arm") != std::string::npos) mover_x.push_back(r.twists.V_R.x());
    if (s.find("left arm") != std::string::npos) mover_x.push_back(r.twists.V_L.x());
  }
  EXPECT_EQ(res, R::kResume);
  const std::vector<std::string> expected{
      "two pegs: right arm forwards (C)", "two pegs: left arm backwards (C)",
      "two pegs: estimate the peg left (eq. 5)", "two pegs: right arm backwards (C)",
      "two pegs: left arm forwards (C)", "two pegs: estimate the peg left (eq. 5)",
      "two pegs: right arm forwards (C)", "two pegs: left arm backwards (C)"};
  EXPECT_EQ(states, expected);
  // Forwards is +x_B, backwards -x_B, whichever side of p_i the arm is on.
  const std::vector<int> sign{+1, -1, -1, +1, +1, -1};
  ASSERT_EQ(mover_x.size(), sign.size());
  for (size_t k = 0; k < sign.size(); ++k) EXPECT_GT(sign[k] * mover_x[k], 0.0) << "move " << k;
  EXPECT_NEAR(estimate_s, 2.0 * r.params.estimator.W_s, 0.01);
  EXPECT_EQ(r.port.countStarted("C"), 6);
  EXPECT_TRUE(r.book.contacts.empty());
  EXPECT_EQ(countEvents(r.book.events, K::kFixed), 0);
  // Back at the recovery pose the DLO still lies on the pegs: no new contact
  // before it left them.
  ContactTracker::Mode m = r.search.trackerMode(true, false);
  for (int k = 0; k < 20; ++k, r.scene.advance()) r.tracker.step(r.ctx(r.scene.pegs(kPeg1, kPeg2)), m, r.book, r.port);
  EXPECT_FALSE(r.tracker.inContact());
}

// Two points fixed by one manoeuvre within 2 T_c1 of each other, with no S
// between them, are one thick post seen from its two sides: one point at
// their midpoint. Two pegs farther apart stay two.
void runToResumeWithTwoFixed(Rig& r, const V& a, const V& b, double move_m = 0.06) {
  r.meetTwoPegs(std::nullopt, move_m);
  for (const V& p : {a, b}) {
    const auto& pts = r.port.graph().points();
    FeaturePoint fp;
    fp.cls = FeatureClass::kUnilateral;
    fp.p_B = fp.surface_B = p;
    fp.converged = fp.fixed = true;
    ContactRecord rec;
    rec.key = static_cast<int>(r.book.contacts.size()) + 100;
    rec.point_id = *r.port.graph().insertBetween(pts[pts.size() - 2].id, pts.back().id, fp);
    rec.estimate_B = p;
    rec.converged = rec.fixed = true;
    r.book.contacts.push_back(rec);
  }
  R res = R::kRunning;
  for (int guard = 0; guard < 20 && res == R::kRunning; ++guard) {
    if (r.two_pegs.stateName() == "two pegs: estimate the peg left (eq. 5)") {
      const std::string s = r.two_pegs.stateName();
      while (res == R::kRunning && r.two_pegs.stateName() == s) res = r.tick(r.straight());
    } else {
      res = r.endMove(r.straight());
    }
  }
  ASSERT_EQ(res, R::kResume);
}

TEST(TwoPegBehaviour, TwoPointsOfOneManoeuvreWithinTwoTc1AreOnePostSeenFromItsTwoSides) {
  Rig r;
  const V a(0.45, -0.011, 0.03), b(0.45, 0.011, 0.03);  // 22 mm apart, across the DLO's path
  runToResumeWithTwoFixed(r, a, b);
  ASSERT_EQ(r.book.contacts.size(), 1u);
  EXPECT_TRUE(r.book.contacts[0].estimate_B.isApprox(0.5 * (a + b), 1e-12));
  int contacts_in_graph = 0;
  for (const FeaturePoint& p : r.port.graph().points()) contacts_in_graph += p.cls == FeatureClass::kUnilateral;
  EXPECT_EQ(contacts_in_graph, 1);
  const FeaturePoint* kept = r.port.graph().find(r.book.contacts[0].point_id);
  ASSERT_NE(kept, nullptr);
  EXPECT_TRUE(kept->p_B.isApprox(0.5 * (a + b), 1e-12));
  bool said = false;
  for (const PipelineEvent& e : r.book.events.all()) said = said || e.text.find("one post") != std::string::npos;
  EXPECT_TRUE(said);
}

TEST(TwoPegBehaviour, TwoPointsOfOneManoeuvreFartherThanTwoTc1StayTwo) {
  Rig r;
  // 60 mm (configuration 3's front posts), both to the left of the first
  // estimate (kPeg1): that is no middle peg between them (keepFirstPeg).
  const V a(0.45, 0.0, 0.03), b(0.45, 0.06, 0.03);
  runToResumeWithTwoFixed(r, a, b);
  EXPECT_EQ(r.book.contacts.size(), 2u);
  int contacts_in_graph = 0;
  for (const FeaturePoint& p : r.port.graph().points()) contacts_in_graph += p.cls == FeatureClass::kUnilateral;
  EXPECT_EQ(contacts_in_graph, 2);
}


// Three pegs in a row, the middle one met first (kPeg1: the estimate
// converged on it alone, then kPeg2 joined within W). The manoeuvre fixed two
// outer points, neither on the left wrist's line at the test: the first
// estimate was a peg of its own, and it is fixed again between them.
int pathPosition(const DloGraph& g, int id) {
  const auto path = g.pathIndices();
  for (std::size_t k = 0; k < path.size(); ++k) {
    if (g.points()[path[k]].id == id) return static_cast<int>(k);
  }
  return -1;
}

TEST(TwoPegBehaviour, AFirstEstimateBetweenTheTwoFixedPointsThatNoLinePassedIsKeptInItsPlace) {
  Rig r;
  const V a(0.40, -0.12, 0.03), b(0.40, 0.12, 0.03);  // 30 and 24 mm off the lines at the test
  runToResumeWithTwoFixed(r, a, b);
  ASSERT_EQ(r.book.contacts.size(), 3u);
  // Where it was in the book: met first.
  const ContactRecord& kept = r.book.contacts.front();
  EXPECT_TRUE(kept.fixed);
  EXPECT_LT((kept.estimate_B - kPeg1).norm(), 2e-3);
  const DloGraph& g = r.port.graph();
  const FeaturePoint* fp = g.find(kept.point_id);
  ASSERT_NE(fp, nullptr);
  EXPECT_TRUE(fp->fixed);
  EXPECT_TRUE(fp->p_B.isApprox(kept.estimate_B, 1e-12));
  // Along the DLO between the two outer points.
  const int at_a = pathPosition(g, r.book.contacts[1].point_id), at_b = pathPosition(g, r.book.contacts[2].point_id);
  const int at_kept = pathPosition(g, kept.point_id);
  EXPECT_GT(at_kept, std::min(at_a, at_b));
  EXPECT_LT(at_kept, std::max(at_a, at_b));
  bool said = false;
  for (const PipelineEvent& e : r.book.events.all()) {
    said = said || (e.kind == K::kFixed && e.text.find("a peg of its own") != std::string::npos);
  }
  EXPECT_TRUE(said);
}

TEST(TwoPegBehaviour, AFirstEstimateWhereTheLinesThroughTheTwoFixedPointsCrossedIsNotKept) {
  // Each wrist's line at the test passed one of the points fixed: the first
  // estimate was their crossing, and stays dropped.
  Rig r;
  const V on_right_line = r.scene.p_R + V(0.06, 0.0, 0.0) + 0.5 * (kPeg1 - (r.scene.p_R + V(0.06, 0.0, 0.0)));
  runToResumeWithTwoFixed(r, on_right_line, kPeg2);
  EXPECT_EQ(r.book.contacts.size(), 2u);
  int contacts_in_graph = 0;
  for (const FeaturePoint& p : r.port.graph().points()) contacts_in_graph += p.cls == FeatureClass::kUnilateral;
  EXPECT_EQ(contacts_in_graph, 2);
  // Whichever of the two the manoeuvre fixed first.
  Rig swapped;
  runToResumeWithTwoFixed(swapped, kPeg2, on_right_line);
  EXPECT_EQ(swapped.book.contacts.size(), 2u);
}

TEST(TwoPegBehaviour, AFirstEstimateWithin2Tc1OfAFixedPointIsThatPointNotAPegOfItsOwn) {
  // 35 mm from the right one (off both lines at the test, between them):
  // that contact round its wrap. At 45 mm it is kept.
  const V b(0.40, 0.12, 0.03);
  Rig r;
  runToResumeWithTwoFixed(r, V(0.37, -0.065, 0.03), b);
  EXPECT_EQ(r.book.contacts.size(), 2u);
  Rig farther;
  runToResumeWithTwoFixed(farther, V(0.37, -0.075, 0.03), b);
  EXPECT_EQ(farther.book.contacts.size(), 3u);
}

TEST(TwoPegBehaviour, AFirstEstimateTheGrippersMovedLittleFromIsNotKept) {
  // The second peg joined 6 mm of travel after convergence: under T_c1 / 2,
  // too soon to tell a peg that stays from a crossing that moves.
  // Both points 29 to 33 mm off the lines at the test either way.
  const V a(0.43, -0.12, 0.03), b(0.43, 0.12, 0.03);
  Rig r;
  runToResumeWithTwoFixed(r, a, b, 0.006);
  EXPECT_EQ(r.book.contacts.size(), 2u);
  for (const PipelineEvent& e : r.book.events.all()) EXPECT_EQ(e.text.find("a peg of its own"), std::string::npos);
  Rig far;  // 60 mm on: kept
  runToResumeWithTwoFixed(far, a, b, 0.06);
  EXPECT_EQ(far.book.contacts.size(), 3u);
}

TEST(TwoPegBehaviour, AFirstEstimateOutsideTheTwoFixedPointsIsNotKept) {
  // Not between them along the DLO: the first estimate is no middle peg.
  Rig r;
  const V a(0.40, 0.02, 0.03), b(0.40, 0.12, 0.03);
  runToResumeWithTwoFixed(r, a, b);
  EXPECT_EQ(r.book.contacts.size(), 2u);
}

// The mirror's hold on a hook's two slots: the right span still runs to the
// post the first hold fixed, the left one lies on a post of the other slot.
// Their lines cross far off both (eq. 5 would fix a point there): the
// contact is chained on the left span past the fixed post, for the probe.
// Through one post, where the right line passes the fixed post by under
// T_c1 but the lines cross within 5 T_c1 of it (configuration 3), the hold
// estimates as before.
struct MirrorHold {
  V fixed_post;
  R result = R::kRunning;
  int ticks = 0;
};
MirrorHold holdAfterAFixedPost(Rig& r, const V& fixed_post, const std::function<TickContext()>& hold) {
  r.tracker.setDloLength(0.40, 0.0);  // what the probe's guess needs
  r.meetTwoPegs();
  r.endMove(r.peg(fixed_post));
  r.endMove(r.peg(fixed_post));
  for (int ticks = 0; r.port.countStarted("C") == 2 && ticks < 2000; ++ticks) r.tick(r.peg(fixed_post));
  MirrorHold m;
  m.fixed_post = fixed_post;
  EXPECT_EQ(r.book.contacts.size(), 1u);
  if (r.book.contacts.empty() || !r.book.contacts[0].fixed) return m;
  m.fixed_post = r.book.contacts[0].estimate_B;
  r.endMove(r.peg(fixed_post));
  r.endMove(r.peg(fixed_post));
  EXPECT_EQ(r.two_pegs.stateName(), "two pegs: estimate the peg left (eq. 5)");
  for (; m.ticks < 2000 && m.result == R::kRunning &&
         r.two_pegs.stateName() == "two pegs: estimate the peg left (eq. 5)";
       ++m.ticks) {
    m.result = r.tick(hold);
  }
  return m;
}

TEST(TwoPegBehaviour, AMirrorHoldWhoseOtherSpanRunsToTheFixedPostAndWhoseLinesCrossFarOffIsChainedForTheProbe) {
  Rig r;
  const V post_a(0.47, -0.04, 0.03);  // the first hold's post, on the right span
  const V post_b(0.44, 0.05, 0.03);   // the other slot's, on the left span
  const MirrorHold m = holdAfterAFixedPost(r, post_a, [&] { return r.scene.pegs(post_a, post_b); });
  const TickContext c = r.scene.pegs(post_a, post_b);
  const auto x = planarCrossing(c.X_R.translation(), c.f_R_B, c.X_L.translation(), c.f_L_B);
  ASSERT_TRUE(x.has_value());
  ASSERT_GT((*x - m.fixed_post).head<2>().norm(), 5.0 * r.params.estimator.T_c1_m);  // the setup's premise
  EXPECT_EQ(m.result, R::kProbe);
  EXPECT_LT(m.ticks, 5);  // decided before eq. (5) could converge there
  ASSERT_GE(r.book.active, 0);
  const ContactRecord& rec = r.book.contacts[r.book.active];
  EXPECT_FALSE(rec.converged);
  EXPECT_TRUE(rec.near_lines_only);
  EXPECT_TRUE(rec.off_known);
  ASSERT_TRUE(rec.probe_hint_B.has_value());
  EXPECT_EQ(r.book.chain_side, Arm::kLeft);
  ASSERT_TRUE(r.book.last_fixed.has_value());
  EXPECT_TRUE(r.book.last_fixed->isApprox(m.fixed_post));
  EXPECT_TRUE(r.tracker.chainedPending(r.book));
  // The probe's centre: on the left wrist's line, where it passes p_i.
  const auto guess = r.tracker.chainedGuess(c, r.book, Arm::kLeft);
  ASSERT_TRUE(guess.has_value());
  EXPECT_LT(lineOffset(c.f_L_B, *guess - c.X_L.translation()).across_m, 1e-9);
  bool said = false;
  for (const PipelineEvent& e : r.book.events.all()) said |= e.text.find("(chained), for the probe") != std::string::npos;
  EXPECT_TRUE(said);
  // Once the probe is done the hold ends as it would have: its contact
  // dropped (it did not converge), and the next move starts.
  EXPECT_EQ(r.two_pegs.afterProbe(r.ctx(c), r.tracker, r.book, r.port), R::kRunning);
  EXPECT_EQ(r.book.active, -1);
  EXPECT_FALSE(r.book.last_fixed.has_value());
  EXPECT_EQ(r.two_pegs.stateName(), "two pegs: right arm forwards (C)");
}

TEST(TwoPegBehaviour, AMirrorHoldOnOnePostNearTheFixedOneIsEstimatedWithBothLines) {
  Rig r;
  const V post_a(0.45, -0.03, 0.03);
  const V post_b(0.43, 0.03, 0.03);  // 63 mm on, as configuration 3's posts of two slots
  const MirrorHold m = holdAfterAFixedPost(r, post_a, [&] { return r.scene.peg(post_b); });
  const TickContext c = r.scene.peg(post_b);
  // The right line to post_b passes the fixed post by under T_c1 (the premise).
  ASSERT_LT(lineOffset(c.f_R_B, m.fixed_post - c.X_R.translation()).across_m, r.params.estimator.T_c1_m);
  EXPECT_NE(m.result, R::kProbe);
  ASSERT_EQ(r.book.contacts.size(), 2u);
  EXPECT_TRUE(r.book.contacts[1].fixed);
  EXPECT_FALSE(r.book.contacts[1].near_lines_only);
  EXPECT_LT((r.book.contacts[1].estimate_B - post_b).norm(), 0.5e-3);
}

}  // namespace
}  // namespace capstan::engine
