// Pipeline (Algorithms 1 to 3 as a state machine over its behaviours)
// through a fake MotionPort: the order of the phases, the hand-overs, which
// primitive failures end it and which a behaviour handles itself.

#include "engine/pipeline/pipeline.h"

#include "fake_port.h"

#include <gtest/gtest.h>

namespace capstan::engine {
namespace {

using test::countEvents;
using K = PipelineEvent::Kind;
using V = Eigen::Vector3d;

using test::kPeg1;
using test::kPeg2;

struct Rig {
  /// time_budget_s < 0: the production params' budget.
  explicit Rig(double time_budget_s = -1.0)
      : params([time_budget_s] {
          Params p = test::defaultParams();
          p.pipeline.tare_s = 0.0;  // the wrists' tare: wrist_tare_test.cpp
          if (time_budget_s >= 0.0) p.pipeline.time_budget_s = time_budget_s;
          return p;
        }()),
        port(scene.graph(params.model)),
        pipeline(params.model, params.estimator, params.pipeline, EstimatorKind::kTwoSensor) {
    pipeline.setDlo(0.30, 0.0, 0.0, 0.0);
  }
  TickContext ctx(TickContext c) {
    c.graph = &port.graph();
    c.safety = &safety;
    return c;
  }
  auto straight() {
    return [this] { return scene.straight(); };
  }
  auto peg(const V& p) {
    return [this, p] { return scene.peg(p); };
  }
  /// One engine tick: the pipeline, then the primitive.
  template <class F>
  void tick(F make) {
    const TickContext c = ctx(make());
    pipeline.step(c, port);
    port.tick(c);
    scene.advance();
  }
  template <class F>
  void run(int n, F make) {
    for (int k = 0; k < n; ++k) tick(make);
  }
  void tick() { tick(straight()); }
  /// Ends the active primitive; the next tick moves on.
  template <class F>
  void endAndTick(F make) {
    port.endActive(ctx(make()));
    tick(make);
  }
  void endAndTick() { endAndTick(straight()); }
  /// Through the slack and the fixture check (no fixture) to the first leg.
  void toFirstLeg() {
    tick();          // started: A takes up the slack
    endAndTick();    // B, left
    endAndTick();    // B, right
    endAndTick();    // no fixture: the search lowers the DLO (already at search height)
    tick();          // the first leg
  }

  Params params;
  SafetyLimits safety;
  test::Scene scene;
  test::FakePort port;
  Pipeline pipeline;
};

TEST(PipelineStateMachine, FirstStepTakesUpTheSlackWithA) {
  Rig r;
  EXPECT_EQ(r.pipeline.stateName(), "idle");
  r.tick();
  EXPECT_EQ(countEvents(r.pipeline.events(), K::kStarted), 1);
  EXPECT_EQ(r.port.started, (std::vector<std::string>{"A"}));
  EXPECT_EQ(r.pipeline.stateName(), "tension (A)");
  r.run(100, r.straight());  // 10 mm at 2 mm/s: still going
  EXPECT_EQ(r.pipeline.stateName(), "tension (A)");
  EXPECT_FALSE(r.pipeline.done());
}

TEST(PipelineStateMachine, SlackTakenThenFixtureCheckThenSearch) {
  Rig r;
  r.tick();
  r.endAndTick();
  EXPECT_EQ(r.pipeline.stateName(), "fixture check, left arm (B)");
  r.endAndTick();
  EXPECT_EQ(r.pipeline.stateName(), "fixture check, right arm (B)");
  r.endAndTick();
  EXPECT_EQ(r.pipeline.stateName(), "lower to peg height (A)");
  EXPECT_EQ(r.port.started, (std::vector<std::string>{"A", "B", "B", "A"}));
  r.tick();
  EXPECT_EQ(r.pipeline.stateName(), "search back and forth (A)");
  EXPECT_EQ(r.port.countStarted("A"), 3);
}

TEST(PipelineStateMachine, SearchWithNoContactEndsDoneAfterThreeLegs) {
  Rig r;
  r.toFirstLeg();
  r.endAndTick();
  r.endAndTick();
  EXPECT_FALSE(r.pipeline.done());
  r.endAndTick();
  EXPECT_TRUE(r.pipeline.done());
  EXPECT_FALSE(r.pipeline.failed());
  EXPECT_EQ(r.pipeline.stateName(), "done");
  EXPECT_EQ(countEvents(r.pipeline.events(), K::kDone), 1);
  EXPECT_EQ(r.port.countStarted("A"), 5);  // slack, lowering, three legs
  const auto started = r.port.started;
  r.run(10, r.straight());  // done: nothing more
  EXPECT_EQ(r.port.started, started);
  EXPECT_TRUE(r.pipeline.contacts().empty());
}

TEST(PipelineStateMachine, AFailedPrimitiveFailsThePipeline) {
  Rig r;
  r.tick();
  r.endAndTick();  // the fixture check's B runs
  r.port.failActive("left wrist force 7.00 N above the limit 6.00 N");
  r.tick();
  EXPECT_TRUE(r.pipeline.failed());
  EXPECT_TRUE(r.pipeline.done());
  EXPECT_EQ(r.pipeline.stateName(), "failed");
  ASSERT_EQ(countEvents(r.pipeline.events(), K::kFailed), 1);
  EXPECT_EQ(r.pipeline.events().back().text, "primitive B failed: left wrist force 7.00 N above the limit 6.00 N");
  EXPECT_EQ(r.port.countStarted("B"), 1);
}

TEST(PipelineStateMachine, AFailedCircleOfTheFixtureIsTheBehavioursOwn) {
  Rig r;
  r.tick();
  r.endAndTick();
  // A fixture 0.3 m beyond the left gripper pulls on it with 1 N.
  auto fixture = [&r] {
    TickContext c = r.scene.straight();
    c.f_L_B += V(0.0, 1.0, 0.0);
    return c;
  };
  r.run(2, fixture);
  ASSERT_EQ(r.pipeline.stateName(), "circle the fixture counterclockwise (D)");
  EXPECT_EQ(countEvents(r.pipeline.events(), K::kFixtureDetected), 1);
  r.port.failActive("follower span slack");
  r.tick(fixture);
  EXPECT_FALSE(r.pipeline.failed());
  EXPECT_EQ(r.pipeline.stateName(), "circle the fixture clockwise (D)");
  EXPECT_EQ(r.port.countStarted("D"), 2);
  r.port.failActive("follower span slack");
  r.tick(fixture);
  EXPECT_TRUE(r.pipeline.done());  // Algorithm 1 ends the pipeline
  EXPECT_FALSE(r.pipeline.failed());
}

TEST(PipelineStateMachine, ContactDuringTheSearchPublishesItsConvergedEstimate) {
  Rig r;
  r.toFirstLeg();
  EXPECT_FALSE(r.pipeline.convergedEstimate().has_value());
  r.run(60, r.peg(kPeg1));
  ASSERT_EQ(r.pipeline.contacts().size(), 1u);
  ASSERT_TRUE(r.pipeline.contacts()[0].converged);
  ASSERT_NE(r.pipeline.active(), nullptr);
  ASSERT_TRUE(r.pipeline.convergedEstimate().has_value());
  EXPECT_EQ(r.pipeline.convergedEstimate()->key, r.pipeline.contacts()[0].key);
  EXPECT_LT((r.pipeline.convergedEstimate()->p_B - kPeg1).norm(), 1e-3);
  EXPECT_TRUE(r.pipeline.monitor().converged());
  const auto news = r.pipeline.takeNewEvents();
  EXPECT_EQ(countEvents(news, K::kConverged), 1);
  EXPECT_TRUE(r.pipeline.takeNewEvents().empty());
}

TEST(PipelineStateMachine, TheTimeBudgetEndsTheRunWithWhatItFoundFixedAndClassified) {
  // A 6 s budget: the first leg (which the fake port never ends) is still
  // going with a converged contact in hand when it runs out.
  Rig r(6.0);
  r.toFirstLeg();
  r.run(60, r.peg(kPeg1));
  ASSERT_EQ(r.pipeline.contacts().size(), 1u);
  ASSERT_TRUE(r.pipeline.contacts()[0].converged);
  EXPECT_FALSE(r.pipeline.contacts()[0].fixed);
  for (int guard = 0; guard < 5000 && !r.pipeline.done(); ++guard) r.tick(r.peg(kPeg1));
  ASSERT_TRUE(r.pipeline.done());
  EXPECT_FALSE(r.pipeline.failed());
  EXPECT_TRUE(r.port.wasAborted("time budget spent"));
  EXPECT_EQ(r.port.active(), nullptr);
  const auto& events = r.pipeline.events();
  ASSERT_EQ(events.back().kind, K::kDone);
  // With 1 s of the budget left (the pipeline started at t = 0).
  EXPECT_GE(events.back().t_s, 5.0 - 1e-9);
  EXPECT_LT(events.back().t_s, 5.0 + 2.0 * r.scene.dt_s);
  EXPECT_TRUE(r.pipeline.contacts()[0].fixed);
  EXPECT_EQ(countEvents(events, K::kClassified), 1);
  EXPECT_EQ(countEvents(events, K::kDone), 1);
  // No budget: the same run is still searching at 6 s.
  Rig none(0.0);
  none.toFirstLeg();
  none.run(1500, none.peg(kPeg1));
  EXPECT_FALSE(none.pipeline.done());
}

TEST(PipelineStateMachine, TwoPegsDuringTheSearchRunTheManoeuvreThenResume) {
  Rig r;
  r.toFirstLeg();
  r.run(60, r.peg(kPeg1));
  r.scene.moveBy(V(0.06, 0, 0));
  auto both = [&r] { return r.scene.pegs(kPeg1, kPeg2); };
  for (int k = 0; k < 3 && r.pipeline.stateName().rfind("two pegs", 0) != 0; ++k) r.tick(both);
  EXPECT_EQ(r.pipeline.stateName(), "two pegs: right arm forwards (C)");
  EXPECT_TRUE(r.port.wasAborted("two pegs at once"));
  EXPECT_TRUE(r.pipeline.contacts().empty());  // the estimate on both pegs dropped
  // Through the manoeuvre, finding nothing: back to the search leg.
  const int legs_before = r.port.countStarted("A");
  for (int guard = 0; guard < 20000 && r.pipeline.stateName().rfind("two pegs", 0) == 0; ++guard) {
    if (r.pipeline.stateName() == "two pegs: estimate the peg left (eq. 5)") {
      r.tick();
    } else {
      r.endAndTick();
    }
  }
  EXPECT_EQ(r.pipeline.stateName(), "search back and forth (A)");
  EXPECT_EQ(r.port.countStarted("A"), legs_before + 1);
  EXPECT_EQ(r.port.countStarted("C"), 6);
  EXPECT_FALSE(r.pipeline.failed());
}

}  // namespace
}  // namespace capstan::engine
