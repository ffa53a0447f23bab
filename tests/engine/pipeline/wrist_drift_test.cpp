// The wrists' drift followed while the DLO hangs free (WristDrift) through a
// fake MotionPort, and the force-only bias behind MotionPort::tareForce.

#include "engine/model/tool_compensation.h"
#include "engine/pipeline/wrist_drift.h"

#include "fake_port.h"

#include <gtest/gtest.h>

#include <cmath>

namespace capstan::engine {
namespace {

using test::countEvents;
using K = PipelineEvent::Kind;
using V = Eigen::Vector3d;

// The Scene's DLO hangs straight along y; each wrist reads its drift less
// what the port took off so far (as the engine's bias would).
struct Rig {
  Rig() : params(test::defaultParams()), port(scene.graph(params.model)), book(params.estimator), drift(params.pipeline) {
    drift.start();
  }
  void run(double seconds, bool free, bool apply, bool contact = false) {
    const long n = std::lround(seconds / scene.dt_s);
    for (long k = 0; k < n; ++k) {
      TickContext c = scene.straight();
      c.f_R_B += drift_R - takenOff(Arm::kRight);
      c.f_L_B += drift_L - takenOff(Arm::kLeft);
      c.V_R.head<3>() = velocity;
      c.V_L.head<3>() = velocity;
      drift.step(c, contact, free, apply, book, port);
      scene.advance();
    }
  }
  V takenOff(Arm arm) const {
    V sum = V::Zero();
    for (const auto& t : port.force_tares) sum += t.arm == arm ? t.force_B : V::Zero();
    return sum;
  }

  Params params;
  test::Scene scene;
  test::FakePort port;
  ContactBook book;
  WristDrift drift;
  V drift_R = V(0.006, 0.01, -0.004), drift_L = V(-0.004, -0.02, 0.003);
  V velocity = V::Zero();
};

TEST(WristDrift, TakesAStillWristsPullAcrossTheLineOffWithItsTimeConstant) {
  Rig r;
  ASSERT_DOUBLE_EQ(r.params.pipeline.drift_tau_s, 5.0);
  r.run(WristDrift::kStillFor_s + 5.0, true, true);
  // Still for kStillFor_s, then one time constant: 1 - 1/e of the drift
  // across the line (x), nothing along it (y, the tension) or vertically
  // (z, the weight).
  const double one_tau = 1.0 - std::exp(-1.0);
  EXPECT_NEAR(r.takenOff(Arm::kRight).x(), 0.006 * one_tau, 1e-4);
  EXPECT_NEAR(r.takenOff(Arm::kLeft).x(), -0.004 * one_tau, 1e-4);
  r.run(30.0, true, true);
  EXPECT_NEAR(r.takenOff(Arm::kRight).x(), 0.006, 5e-5);
  EXPECT_NEAR(r.takenOff(Arm::kLeft).x(), -0.004, 5e-5);
  for (Arm a : {Arm::kRight, Arm::kLeft}) {
    EXPECT_NEAR(r.takenOff(a).y(), 0.0, 1e-12);
    EXPECT_NEAR(r.takenOff(a).z(), 0.0, 1e-12);
  }
  EXPECT_TRUE(r.drift.takenRight().isApprox(r.takenOff(Arm::kRight), 1e-12));
  EXPECT_NEAR(r.drift.followedSeconds(), 35.0, 0.01);
  r.run(1.0, false, true);  // a dip of tension: paused, nothing said
  EXPECT_EQ(countEvents(r.book.events, K::kTared), 0);
  r.drift_R.x() += 0.004;
  r.run(WristDrift::kStillFor_s + 30.0, true, true);
  EXPECT_NEAR(r.takenOff(Arm::kRight).x(), 0.010, 5e-5);
  EXPECT_EQ(countEvents(r.book.events, K::kTared), 0);
}

TEST(WristDrift, SaysWhatItTookOffOnceTheDloStopsHangingFreeAndThenStops) {
  Rig r;
  r.run(20.0, true, true);
  const V taken = r.takenOff(Arm::kRight);
  r.run(1.0, true, true, true);  // the first contact
  ASSERT_EQ(countEvents(r.book.events, K::kTared), 1);
  EXPECT_NE(r.book.events.all().back().text.find("drift across the gripper line"), std::string::npos);
  // Lined up again later, the DLO may lie on what it met: nothing more.
  const std::size_t tares = r.port.force_tares.size();
  r.drift_R.x() += 0.01;
  r.run(10.0, true, true);
  EXPECT_EQ(r.port.force_tares.size(), tares);
  EXPECT_TRUE(r.takenOff(Arm::kRight).isApprox(taken, 1e-15));
  r.run(1.0, true, true, true);
  r.drift.close(r.scene.straight(), r.book);  // the search's end
  EXPECT_EQ(countEvents(r.book.events, K::kTared), 1);
}

TEST(WristDrift, HoldsWhatItFollowedUntilItMayApplyIt) {
  Rig r;
  r.run(WristDrift::kStillFor_s + 20.0, true, false);  // the fixture check: followed, not taken off
  EXPECT_TRUE(r.port.force_tares.empty());
  const double four_tau = 1.0 - std::exp(-4.0);
  EXPECT_NEAR(r.drift.followedRight().x(), 0.006 * four_tau, 1e-5);
  r.run(1.0, false, false);  // a dip of tension
  EXPECT_EQ(countEvents(r.book.events, K::kTared), 0);
  r.run(r.scene.dt_s, true, true);  // the search: all of it at once
  ASSERT_EQ(r.port.force_tares.size(), 2u);
  EXPECT_NEAR(r.takenOff(Arm::kRight).x(), 0.006 * four_tau, 1e-5);
  EXPECT_NEAR(r.takenOff(Arm::kLeft).x(), -0.004 * four_tau, 1e-5);
}

TEST(WristDrift, AFixtureFoundInTheCheckGetsNothingTakenOffAndNothingSaid) {
  Rig r;
  r.run(20.0, true, false);
  r.run(1.0, true, false, true);  // the clamp met: the pull followed was its
  r.run(5.0, true, true);
  EXPECT_TRUE(r.port.force_tares.empty());
  EXPECT_EQ(countEvents(r.book.events, K::kTared), 0);
}

TEST(WristDrift, DoesNotFollowWhileAGripperMovesAcrossTheLineNorJustAfter) {
  Rig r;
  r.velocity = V(0.006, 0.0, 0.0);  // a search leg: the DLO's pull back is the motion's
  r.run(10.0, true, true);
  EXPECT_TRUE(r.takenOff(Arm::kRight).isZero());
  EXPECT_DOUBLE_EQ(r.drift.followedSeconds(), 0.0);
  r.velocity = V::Zero();  // the leg ends: its pull dies away first
  r.run(WristDrift::kStillFor_s - 0.1, true, true);
  EXPECT_DOUBLE_EQ(r.drift.followedSeconds(), 0.0);
  r.velocity = V(0.0, 0.02, 0.01);  // along the line and down (the fixture check, the descent)
  r.run(10.1, true, true);
  EXPECT_NEAR(r.takenOff(Arm::kRight).x(), 0.006 * (1.0 - std::exp(-2.0)), 1e-4);
}

TEST(WristDrift, TakesOffNoMoreThanItsBound) {
  Rig r;
  r.drift_R = V(0.05, 0.0, 0.0);  // a contact coming on slowly below the detection angle
  r.run(60.0, true, true);
  EXPECT_NEAR(r.takenOff(Arm::kRight).norm(), r.params.pipeline.drift_max_N, 1e-9);
  EXPECT_NEAR(r.takenOff(Arm::kLeft).x(), -0.004, 5e-5);
}

TEST(WristDrift, SwitchedOffTakesNothingOff) {
  Rig r;
  r.params.pipeline.drift_tau_s = 0.0;
  r.drift = WristDrift(r.params.pipeline);
  r.drift.start();
  r.run(20.0, true, true);
  r.run(1.0, true, true, true);
  EXPECT_TRUE(r.port.force_tares.empty());
  EXPECT_EQ(countEvents(r.book.events, K::kTared), 0);
}

TEST(TareToolForce, MovesTheForceBiasInTheSensorFrameAndLeavesTheTorques) {
  ToolParams tool;
  tool.force_bias_N = V(0.01, 0.0, 0.0);
  tool.torque_bias_Nm = V(0.001, 0.002, 0.003);
  Eigen::Isometry3d X_BS = Eigen::Isometry3d::Identity();
  X_BS.linear() = Eigen::AngleAxisd(0.5 * M_PI, V::UnitZ()).toRotationMatrix();  // {S} x is {B} y
  tareToolForce(tool, X_BS, V(0.0, 0.004, 0.0));
  EXPECT_TRUE(tool.force_bias_N.isApprox(V(0.014, 0.0, 0.0), 1e-12));
  EXPECT_TRUE(tool.torque_bias_Nm.isApprox(V(0.001, 0.002, 0.003), 1e-15));
  tareToolForce(tool, X_BS, V(std::nan(""), 0.0, 0.0));
  EXPECT_TRUE(tool.force_bias_N.isApprox(V(0.014, 0.0, 0.0), 1e-12));
}

}  // namespace
}  // namespace capstan::engine
