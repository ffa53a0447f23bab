// FixtureBehaviour (the fixture check with B, then Algorithm 1 with D)
// through a fake MotionPort that steps the real primitives it starts, on
// forces from a fixture clamping the DLO at a known point.

#include "engine/pipeline/fixture_behaviour.h"

#include "engine/model/slack_span.h"
#include "engine/model/tool_compensation.h"
#include "engine/pipeline/contact_geometry.h"
#include "engine/primitives/single_arm_move.h"
#include "fake_port.h"

#include <gtest/gtest.h>

#include <cmath>

namespace capstan::engine {
namespace {

using test::countEvents;
using K = PipelineEvent::Kind;
using R = FixtureBehaviour::Result;
using V = Eigen::Vector3d;

constexpr double kBetween_m = 0.30;  // the DLO between the grippers (Scene: 0.30 apart)

struct Rig {
  Rig() : params(test::defaultParams()), port(scene.graph(params.model)), book(params.estimator),
          fixture(params.model, params.pipeline) {
    fixture.setDlo(kBetween_m, 0.0, 0.0);
    p_F = scene.p_L + V(0.0, 0.30, 0.0);  // 0.30 beyond the left gripper: fixture_guess_m
  }
  double rho_g() const { return params.model.mass_per_length_kg_per_m * params.model.gravity_m_per_s2; }
  /// The wrists' forces: the span between them at tension_N (its weight
  /// shared), and a fixture span from `leader` to `fix` at fixture_N (half its
  /// weight on the leader). follower_N scales the follower's pull (slack).
  TickContext ctx(double fixture_N, Arm leader = Arm::kLeft, double follower_N = -1.0) {
    TickContext c = scene.straight();
    c.graph = &port.graph();
    const V fix = leader == Arm::kLeft ? p_F : V(scene.p_R - V(0.0, 0.30, 0.0));
    const V p_lead = c.pose(leader).translation();
    // A DLO stiff at the fingers (finger_EI) runs straight on the line
    // from where its bend in the vertical plane through the pull leaves
    // the TCP (verticalFingerBendShift, the elastica the unit test
    // integrates); a string runs from the TCP.
    V dir = (fix - p_lead).normalized();
    for (int k = 0; k < 8 && finger_EI > 0.0; ++k) {
      const V axis = c.pose(leader).linear() * fingers_axis_T;
      dir = (fix - p_lead - verticalFingerBendShift(finger_EI, fixture_N * dir, axis)).normalized();
    }
    const V pull = fixture_N * dir - V(0.0, 0.0, 0.5 * rho_g() * (fix - p_lead).norm());
    V reads = pull + leader_error;
    for (const auto& t : port.tares) {
      if (t.arm == leader) reads -= t.force_B;  // re-zeroed since (the TCPs do not turn here)
    }
    (leader == Arm::kLeft ? c.f_L_B : c.f_R_B) += reads;
    if (follower_N >= 0.0) {
      V& f = leader == Arm::kLeft ? c.f_R_B : c.f_L_B;
      f *= follower_N / f.norm();
    }
    return c;
  }
  /// One engine tick: the behaviour, then the primitive.
  R tick(const TickContext& c) {
    const R r = fixture.step(c, book, port);
    last_twists = port.tick(c);
    scene.advance();
    return r;
  }
  R run(int n, double fixture_N, double follower_N = -1.0) {
    R r = R::kRunning;
    for (int k = 0; k < n && r == R::kRunning; ++k) r = tick(ctx(fixture_N, Arm::kLeft, follower_N));
    return r;
  }
  void begin() {
    const TickContext c = ctx(0.0);
    fixture.start(c, port);
    last_twists = port.tick(c);
    scene.advance();
  }
  /// Detected beyond the left gripper: D runs counterclockwise.
  void detect() {
    begin();
    run(5, 1.0);
  }

  Params params;
  test::Scene scene;
  test::FakePort port;
  ContactBook book;
  FixtureBehaviour fixture;
  V p_F;
  V leader_error = V::Zero();  // what the leader's wrist reads beside its pull (a tare's error)
  double finger_EI = 0.0;      // the DLO's bending stiffness at the leader's fingers (0: a string) [N m^2]
  V fingers_axis_T = V::UnitY();  // the fingers' axis out of the leader's grasp, in its TCP frame
  ArmTwists last_twists;
};

/// Detected beyond the left gripper, the leader circled about the fixture
/// as D commands it, the follower keeping the span between them taut (0.30
/// from the leader), until the behaviour is done. Returns the angle the
/// leader ends at.
double circleToTheEnd(Rig& r) {
  r.detect();
  EXPECT_EQ(r.fixture.stateName(), "circle the fixture counterclockwise (D)");
  const double omega = r.params.pipeline.circle_speed_rad_s;
  const V p_L0 = r.scene.p_L, p_R0 = r.scene.p_R;
  double theta = 0.0;
  R res = R::kRunning;
  for (int k = 0; k < 20000 && res == R::kRunning; ++k) {
    r.scene.p_L = r.p_F + rotZ(theta) * (p_L0 - r.p_F);
    r.scene.p_R = r.scene.p_L + (p_R0 - p_L0);
    res = r.tick(r.ctx(2.0));
    const bool ccw = r.fixture.stateName() == "circle the fixture counterclockwise (D)";
    theta += (ccw ? 1.0 : -1.0) * omega * r.scene.dt_s;
  }
  EXPECT_EQ(res, R::kDone);
  return theta;
}

TEST(FixtureBehaviour, NoExtraForceChecksLeftThenRightThenReportsNoFixture) {
  Rig r;
  r.begin();
  EXPECT_EQ(r.port.started, (std::vector<std::string>{"B"}));
  EXPECT_EQ(r.fixture.stateName(), "fixture check, left arm (B)");
  EXPECT_FALSE(r.fixture.handlesPrimitiveFailure());
  EXPECT_EQ(r.run(50, 0.0), R::kRunning);
  EXPECT_GT(r.last_twists.V_L.y(), 0.0);  // the left arm moves away from the right
  r.port.endActive(r.ctx(0.0));
  EXPECT_EQ(r.tick(r.ctx(0.0)), R::kRunning);
  EXPECT_EQ(r.port.started, (std::vector<std::string>{"B", "B"}));
  EXPECT_EQ(r.fixture.stateName(), "fixture check, right arm (B)");
  r.run(50, 0.0);
  EXPECT_LT(r.last_twists.V_R.y(), 0.0);
  r.port.endActive(r.ctx(0.0));
  EXPECT_EQ(r.tick(r.ctx(0.0)), R::kNoFixture);
  EXPECT_EQ(countEvents(r.book.events, K::kFixtureDetected), 0);
  EXPECT_TRUE(r.book.contacts.empty());
}

TEST(FixtureBehaviour, ExtraForceBelowTheThresholdIsNoFixture) {
  Rig r;
  r.begin();
  r.run(100, 0.8 * r.params.pipeline.extra_force_N);
  EXPECT_EQ(countEvents(r.book.events, K::kFixtureDetected), 0);
  const SingleArmMove* b = r.port.activeAs<SingleArmMove>();
  ASSERT_TRUE(b != nullptr);
  EXPECT_TRUE(b && b->running());
  EXPECT_NEAR(b ? b->maxExtraForce_N() : 0.0, 0.8 * r.params.pipeline.extra_force_N, 0.05);
}

TEST(FixtureBehaviour, ExtraForceOnTheMoverIsAFixtureBeyondIt) {
  Rig r;
  r.begin();
  r.run(20, 0.0);
  r.tick(r.ctx(1.0));  // B sees it and stops
  const SingleArmMove* b = r.port.activeAs<SingleArmMove>();
  ASSERT_TRUE(b != nullptr);
  EXPECT_TRUE(b && b->extraForceDetected());
  r.tick(r.ctx(1.0));  // the behaviour reads it
  EXPECT_EQ(countEvents(r.book.events, K::kFixtureDetected), 1);
  EXPECT_EQ(countEvents(r.book.events, K::kClassified), 1);
  EXPECT_TRUE(r.port.wasAborted("fixture found"));
  EXPECT_EQ(r.port.started, (std::vector<std::string>{"B", "D"}));
  EXPECT_EQ(r.fixture.stateName(), "circle the fixture counterclockwise (D)");
  EXPECT_TRUE(r.fixture.handlesPrimitiveFailure());
  // An F point beyond the left gripper, fixture_guess_m along the pull.
  const DloGraph& g = r.port.graph();
  ASSERT_EQ(g.points().size(), 3u);
  const FeaturePoint& f = g.points().back();
  EXPECT_EQ(f.cls, FeatureClass::kFullyConstrained);
  EXPECT_LT(angleBetween((f.p_B - r.scene.p_L).cwiseProduct(V(1, 1, 0)), r.p_F - r.scene.p_L), 1e-9);
  EXPECT_NEAR((f.p_B - r.scene.p_L).norm(), r.params.pipeline.fixture_guess_m, 1e-9);
  ASSERT_EQ(r.book.active, 0);
  EXPECT_EQ(r.book.contacts[0].cls, FeatureClass::kFullyConstrained);
  EXPECT_EQ(r.book.contacts[0].point_id, f.id);
}

TEST(FixtureBehaviour, FixtureBeyondTheRightGripperIsPrepended) {
  Rig r;
  r.begin();
  r.port.endActive(r.ctx(0.0));
  r.tick(r.ctx(0.0));  // the right arm's check
  ASSERT_EQ(r.fixture.stateName(), "fixture check, right arm (B)");
  r.tick(r.ctx(1.0, Arm::kRight));
  r.tick(r.ctx(1.0, Arm::kRight));
  EXPECT_EQ(countEvents(r.book.events, K::kFixtureDetected), 1);
  const FeaturePoint& f = r.port.graph().points().front();
  EXPECT_EQ(f.cls, FeatureClass::kFullyConstrained);
  EXPECT_LT(f.p_B.y(), r.scene.p_R.y());
}

TEST(FixtureBehaviour, SlackFollowerEndsTheCircleAndRecovers) {
  Rig r;
  r.detect();
  const PipelineParams& pp = r.params.pipeline;
  r.run(static_cast<int>((pp.fixture_settle_s + 0.1) / r.scene.dt_s), 2.0);
  EXPECT_TRUE(r.port.aborted.size() == 1u);  // "fixture found" only
  EXPECT_EQ(countEvents(r.book.events, K::kRecovery), 0);
  // The follower's pull falls to a tenth of f_d: below a third once low-passed.
  int ticks = 0;
  while (countEvents(r.book.events, K::kRecovery) == 0 && ticks < 100) {
    r.run(1, 2.0, 0.1 * pp.tension_N);
    ++ticks;
  }
  EXPECT_GT(ticks, 1);   // low-passed over fixture_filter_s, not at once
  EXPECT_LT(ticks, 50);
  EXPECT_TRUE(r.port.wasAborted("follower span slack"));
  EXPECT_EQ(r.port.countStarted("D"), 2);  // and the other direction at once
  EXPECT_EQ(r.fixture.stateName(), "circle the fixture clockwise (D)");
}

TEST(FixtureBehaviour, SlackFollowerIsIgnoredWhileDSettles) {
  Rig r;
  r.detect();
  r.run(static_cast<int>(0.8 * r.params.pipeline.fixture_settle_s / r.scene.dt_s), 2.0, 0.1);
  EXPECT_FALSE(r.port.wasAborted("follower span slack"));
  EXPECT_EQ(r.fixture.stateName(), "circle the fixture counterclockwise (D)");
}

TEST(FixtureBehaviour, FollowerForceTurningByAlphaMaxIsSlack) {
  Rig r;
  r.detect();
  r.run(static_cast<int>((r.params.pipeline.fixture_settle_s + 0.1) / r.scene.dt_s), 2.0);
  ASSERT_FALSE(r.port.wasAborted("follower span slack"));
  // Full tension, turned a right angle (to vertical): slack within a few ticks.
  for (int k = 0; k < 5; ++k) {
    TickContext c = r.ctx(2.0);
    c.f_R_B = V(0.0, 0.0, -r.params.pipeline.tension_N);
    r.tick(c);
  }
  EXPECT_TRUE(r.port.wasAborted("follower span slack"));
}

TEST(FixtureBehaviour, CirclingEstimatesTheFixtureThenFixesIt) {
  Rig r;
  const double theta = circleToTheEnd(r);
  EXPECT_EQ(r.port.countStarted("D"), 2);
  EXPECT_FALSE(r.port.wasAborted("follower span slack"));
  EXPECT_NEAR(theta, -r.params.pipeline.theta_max_rad, 0.05);  // +theta_max, then back by 2 theta_max
  EXPECT_EQ(countEvents(r.book.events, K::kConverged), 1);
  EXPECT_EQ(countEvents(r.book.events, K::kFixed), 1);
  ASSERT_EQ(r.book.contacts.size(), 1u);
  EXPECT_TRUE(r.book.contacts[0].converged);
  EXPECT_TRUE(r.book.contacts[0].fixed);
  EXPECT_LT((r.book.contacts[0].estimate_B - r.p_F).norm(), 1e-3);
  const FeaturePoint& f = r.port.graph().points().back();
  EXPECT_TRUE(f.fixed);
  EXPECT_TRUE(f.converged);
  EXPECT_LT((f.p_B - r.p_F).norm(), 1e-3);
  EXPECT_EQ(r.book.active, -1);
}

// The wrists were re-zeroed 60 mm nearer the fixture, the end beyond the
// left gripper (0.30 m of DLO) taken for a free one hanging down while it
// hung slack to the fixture, which held half its weight (level ends) and
// pulled it sideways along the gripper line. The leader's wrist reads the
// other half too much downwards (the tare took it for a bias): eq. (3)'s
// lines tilt down and the estimate comes out millimetres below the
// fixture. As it converges (it is scored from then on) the wrist is
// re-zeroed again for the slack end and the estimate moved back; with
// fixture_slack_tare off, or with no tare to correct, it stays where
// eq. (3) put it. With the TCP turned at the tare (the bias lives in the
// sensor's frame) the correction is turned with it to the TCP now.
TEST(FixtureBehaviour, ASlackEndAtTheTareIsReZeroedAgainAndTheEstimateMovedBack) {
  constexpr double kHanging_m = 0.30, kNearer_m = 0.06;
  for (const int mode : {0, 1, 2, 3}) {  // corrected; the switch off; no tare taken; the TCP turned at the tare
    Rig r;
    r.params.pipeline.fixture_slack_tare = mode != 1;
    r.params.pipeline.fixture_finger_bend = false;  // the rig's DLO is a string at the fingers here
    r.fixture = FixtureBehaviour(r.params.model, r.params.pipeline);
    r.fixture.setDlo(kBetween_m, 0.0, kHanging_m);
    WristTare::Taken taken;
    taken.X_R.translation() = r.scene.p_R + V(0.0, kNearer_m, 0.0);
    taken.X_L.translation() = r.scene.p_L + V(0.0, kNearer_m, 0.0);
    taken.u = V::UnitY();
    taken.hanging_L_N = V(0.0, 0.0, -r.rho_g() * kHanging_m);  // taken for a free end
    const Eigen::Matrix3d R_tare =
        mode == 3 ? Eigen::AngleAxisd(0.5, V(1, 2, 0).normalized()).toRotationMatrix() : Eigen::Matrix3d::Identity();
    taken.X_R.linear() = taken.X_L.linear() = R_tare;
    if (mode != 2) r.fixture.setTare(taken);
    // The slack end, level: half its weight on the gripper, the tare took it all.
    const std::optional<V> pull = slackSpanPull(taken.X_L.translation(), r.p_F, kHanging_m, r.rho_g());
    ASSERT_TRUE(pull);
    ASSERT_NEAR(pull->z(), -0.5 * r.rho_g() * kHanging_m, 1e-9);
    const V delta(0.0, 0.0, -r.rho_g() * kHanging_m - pull->z());  // across the line (y) only
    r.leader_error = R_tare.transpose() * delta;  // the TCP is not turned now
    circleToTheEnd(r);
    ASSERT_EQ(r.book.contacts.size(), 1u);
    ASSERT_TRUE(r.book.contacts[0].fixed);
    const V est = r.book.contacts[0].estimate_B;
    const int said = test::countEventsSaying(r.book.events, "hung slack to the fixture");
    if (mode == 1 || mode == 2) {
      EXPECT_LT(est.z() - r.p_F.z(), -0.002) << mode;  // eq. (3) alone: below the fixture
      EXPECT_EQ(said, 0) << mode;
      EXPECT_TRUE(r.port.tares.empty()) << mode;
      continue;
    }
    EXPECT_LT((est - r.p_F).norm(), 1e-3) << mode;
    EXPECT_LT((r.port.graph().points().back().p_B - r.p_F).norm(), 1e-3) << mode;
    EXPECT_EQ(said, 1) << mode;
    // As it converged: the estimate scored from then on is the corrected one.
    double converged_s = -1.0, corrected_s = -2.0;
    for (const PipelineEvent& e : r.book.events.all()) {
      if (e.kind == K::kConverged) converged_s = e.t_s;
      if (e.text.find("hung slack to the fixture") != std::string::npos) corrected_s = e.t_s;
    }
    EXPECT_EQ(corrected_s, converged_s);
    ASSERT_EQ(r.port.tares.size(), 1u);
    EXPECT_EQ(r.port.tares[0].arm, Arm::kLeft);
    // Computed at the estimate as it converged, a few mm off the fixture: 0.1 mN.
    EXPECT_LT((r.port.tares[0].force_B - R_tare.transpose() * delta).norm(), 1e-4) << mode;
    EXPECT_EQ(r.port.tares[0].torque_B, V::Zero());
  }
}

// Configuration 4's wire (EI 1e-4) clamped along the leader's fingers, the
// fixture 12 cm below and off the gripper line: the fixture span leaves
// the fingers level and bends towards the clamp, its straight part 3.4 mm
// above the TCP's line at the start. The line from where it leaves the bend (the
// fingers' axis the gripper line at the re-zeroing, turned with the TCP
// since) puts the fixture within 1 mm (0.06 measured), the TCP turned at
// the re-zeroing too; through the TCP (stops 29 to 48) the estimate misses
// by 3.2 mm. With no re-zeroing there is no axis and the line runs through
// the TCP.
TEST(FixtureBehaviour, TheFixturesLineLeavesTheBendAtTheLeadersFingers) {
  double miss_mm[4] = {0.0, 0.0, 0.0, 0.0};
  for (const int mode : {0, 1, 2, 3}) {  // on; the switch off; no tare taken; on, the TCP turned at the tare
    Rig r;
    r.params.model.bending_stiffness_Nm2 = r.finger_EI = 1e-4;
    r.params.pipeline.fixture_finger_bend = mode != 1;
    r.fixture = FixtureBehaviour(r.params.model, r.params.pipeline);
    r.fixture.setDlo(kBetween_m, 0.0, 0.0);
    r.p_F = r.scene.p_L + V(0.08, 0.20, -0.12);
    WristTare::Taken taken;
    taken.X_R.translation() = r.scene.p_R;
    taken.X_L.translation() = r.scene.p_L;
    taken.u = V::UnitY();
    taken.X_L.linear() = mode == 3 ? Eigen::AngleAxisd(0.5, V(1, 2, 0).normalized()).toRotationMatrix()
                                   : r.scene.straight().X_L.linear();
    r.fingers_axis_T = taken.X_L.linear().transpose() * V::UnitY();  // out of the left grasp, away from the right
    if (mode != 2) r.fixture.setTare(taken);
    circleToTheEnd(r);
    ASSERT_EQ(r.book.contacts.size(), 1u);
    ASSERT_TRUE(r.book.contacts[0].fixed) << mode;
    miss_mm[mode] = 1e3 * (r.book.contacts[0].estimate_B - r.p_F).norm();
  }
  EXPECT_LT(miss_mm[0], 1.0);
  EXPECT_GT(miss_mm[1], 2.0);
  EXPECT_NEAR(miss_mm[2], miss_mm[1], 1e-9);
  EXPECT_LT(miss_mm[3], 1.0);
}

}  // namespace
}  // namespace capstan::engine
