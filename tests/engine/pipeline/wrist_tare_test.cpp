// The wrists re-zeroed on the straight DLO (WristTare) through a fake
// MotionPort, and the bias arithmetic behind MotionPort::tare (tareTool).

#include "engine/pipeline/pipeline.h"
#include "engine/model/tool_compensation.h"
#include "engine/pipeline/wrist_tare.h"

#include "fake_port.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace capstan::engine {
namespace {

using test::countEvents;
using K = PipelineEvent::Kind;
using V = Eigen::Vector3d;

struct Rig {
  Rig() : params(test::defaultParams()), port(scene.graph(params.model)), book(params.estimator), tare(params.model, params.pipeline) {
    tare.setDlo(0.30, 0.0, 0.0);  // the Scene's span, nothing hanging beyond the grasps
  }
  /// Ticks the tare until it is done (at most `max` ticks), the wrists reading `c` plus the residuals.
  int runUntilDone(const TickContext& c0, int max = 1000) {
    TickContext c = c0;
    c.t_s = scene.t_s;
    tare.start();
    for (int k = 0; k < max; ++k) {
      c = c0;
      c.t_s = scene.t_s;
      c.f_R_B += bias_f_R;
      c.f_L_B += bias_f_L;
      c.tau_R_B += bias_tau_R;
      c.tau_L_B += bias_tau_L;
      const auto r = tare.step(c, book, port);
      scene.advance();
      if (r == WristTare::Result::kDone) return k + 1;
    }
    return -1;
  }

  Params params;
  test::Scene scene;
  test::FakePort port;
  ContactBook book;
  WristTare tare;
  V bias_f_R = V::Zero(), bias_f_L = V::Zero(), bias_tau_R = V::Zero(), bias_tau_L = V::Zero();
};

TEST(WristTare, TakesTheResidualAcrossTheLineAndTheTorqueOffEachWrist) {
  Rig r;
  // The line runs along y (Scene): x and z are across it.
  r.bias_f_R = V(0.02, -0.015, -0.05);
  r.bias_f_L = V(-0.01, 0.02, 0.03);
  r.bias_tau_R = V(0.004, -0.002, 0.001);
  r.bias_tau_L = V(-0.003, 0.0005, 0.002);
  const int ticks = r.runUntilDone(r.scene.straight());
  // The settling 0.2 s, then the mean over tare_s (0.4 s) at 250 Hz.
  EXPECT_NEAR(ticks, static_cast<int>((0.2 + r.params.pipeline.tare_s) / r.scene.dt_s), 2);
  ASSERT_EQ(r.port.tares.size(), 2u);
  EXPECT_EQ(r.port.tares[0].arm, Arm::kRight);
  EXPECT_EQ(r.port.tares[1].arm, Arm::kLeft);
  // Across the line: the bias, the DLO's weight (the Scene's half span) left as the load.
  EXPECT_NEAR(r.port.tares[0].force_B.x(), 0.02, 1e-9);
  EXPECT_NEAR(r.port.tares[0].force_B.z(), -0.05, 1e-9);
  EXPECT_NEAR(r.port.tares[1].force_B.x(), -0.01, 1e-9);
  EXPECT_NEAR(r.port.tares[1].force_B.z(), 0.03, 1e-9);
  // Along the line the tension is unknown: nothing taken off.
  EXPECT_NEAR(r.port.tares[0].force_B.y(), 0.0, 1e-9);
  EXPECT_NEAR(r.port.tares[1].force_B.y(), 0.0, 1e-9);
  EXPECT_TRUE(r.port.tares[0].torque_B.isApprox(r.bias_tau_R, 1e-9));
  EXPECT_TRUE(r.port.tares[1].torque_B.isApprox(r.bias_tau_L, 1e-9));
  EXPECT_EQ(countEvents(r.book.events, K::kTared), 1);
  EXPECT_NE(r.book.events.all().back().text.find("re-zeroed"), std::string::npos);
  // Where (the fixture's slack end is corrected from there).
  ASSERT_TRUE(r.tare.taken());
  EXPECT_LT((r.tare.taken()->X_R.translation() - r.scene.p_R).norm(), 1e-12);
  EXPECT_LT((r.tare.taken()->X_L.translation() - r.scene.p_L).norm(), 1e-12);
  EXPECT_LT((r.tare.taken()->u - (r.scene.p_L - r.scene.p_R).normalized()).norm(), 1e-12);
  // Nothing hangs beyond the grasps here (setDlo): no pull taken for an end.
  EXPECT_EQ(r.tare.taken()->hanging_R_N, V::Zero());
  EXPECT_EQ(r.tare.taken()->hanging_L_N, V::Zero());
}

// The end beyond a grasp is taken for a free one, its weight straight down;
// had it pulled otherwise, what was missed is that difference across the line.
TEST(WristTare, TakesAnEndBeyondAGraspForAFreeOneAndSaysWhatAnotherPullMissed) {
  Rig r;
  r.tare.setDlo(0.30, 0.10, 0.20);
  r.runUntilDone(r.scene.straight());
  ASSERT_TRUE(r.tare.taken());
  const double rho_g = r.params.model.weightPerLength_N_per_m();
  EXPECT_LT((r.tare.taken()->hanging_R_N - V(0, 0, -rho_g * 0.10)).norm(), 1e-15);
  EXPECT_LT((r.tare.taken()->hanging_L_N - V(0, 0, -rho_g * 0.20)).norm(), 1e-15);
  // Half the left end's weight held elsewhere, and a pull along y (the line): only z is missed.
  const V other(0.0, 0.02, -rho_g * 0.10);
  EXPECT_LT((r.tare.taken()->missedOff(Arm::kLeft, other) - V(0, 0, -rho_g * 0.10)).norm(), 1e-15);
  EXPECT_EQ(r.tare.taken()->pose(Arm::kLeft).translation(), r.tare.taken()->X_L.translation());
}

TEST(WristTare, LeavesTheWristsAsCalibratedWhenTheDloIsBent) {
  Rig r;
  r.runUntilDone(r.scene.peg(test::kPeg1));
  EXPECT_TRUE(r.port.tares.empty());
  EXPECT_FALSE(r.tare.taken());
  ASSERT_EQ(countEvents(r.book.events, K::kTared), 1);
  EXPECT_NE(r.book.events.all().back().text.find("left as calibrated"), std::string::npos);
}

TEST(WristTare, LeavesTheWristsAsCalibratedWhenTheDloIsSlack) {
  Rig r;
  r.scene.tension_N = 0.3;  // under half of f_d
  r.runUntilDone(r.scene.straight());
  EXPECT_TRUE(r.port.tares.empty());
  EXPECT_FALSE(r.tare.taken());
  EXPECT_EQ(countEvents(r.book.events, K::kTared), 1);
}

TEST(WristTare, ThePipelineReZeroesAfterTheSlackIsTakenThenChecksForAFixture) {
  Params p = test::defaultParams();
  test::Scene scene;
  test::FakePort port(scene.graph(p.model));
  SafetyLimits safety;
  Pipeline pipeline(p.model, p.estimator, p.pipeline, EstimatorKind::kTwoSensor);
  pipeline.setDlo(0.30, 0.0, 0.0, 0.0);
  auto tick = [&] {
    TickContext c = scene.straight();
    c.f_R_B += V(0.03, 0.0, 0.0);
    c.graph = &port.graph();
    c.safety = &safety;
    pipeline.step(c, port);
    port.tick(c);
    scene.advance();
  };
  tick();  // A takes up the slack
  port.endActive(scene.straight());
  tick();
  EXPECT_EQ(pipeline.stateName(), "re-zero the wrists (still)");
  for (int k = 0; k < 200 && pipeline.stateName() == "re-zero the wrists (still)"; ++k) tick();
  EXPECT_EQ(pipeline.stateName(), "fixture check, left arm (B)");
  ASSERT_EQ(port.tares.size(), 2u);
  EXPECT_NEAR(port.tares[0].force_B.x(), 0.03, 1e-9);
  EXPECT_EQ(port.started, (std::vector<std::string>{"A", "B"}));  // nothing moved while it measured
}

TEST(TareTool, TheCompensatedWrenchAtThatPoseLosesTheResidual) {
  ToolParams tool;
  tool.mass_kg = 0.25;
  tool.com_S_m = V(0.001, -0.002, 0.03);
  tool.force_bias_N = V(0.1, -0.2, 0.05);
  tool.torque_bias_Nm = V(0.001, 0.002, -0.003);
  Eigen::Isometry3d X_BS = Eigen::Isometry3d::Identity();
  X_BS.linear() = (Eigen::AngleAxisd(2.0, V(0.3, -0.5, 0.8).normalized())).toRotationMatrix();
  X_BS.translation() = V(0.4, -0.1, 0.2);
  const V p_BT = X_BS * V(0.0, 0.01, 0.12);
  Wrench w;
  w.force_N = V(1.5, -0.4, 2.2);
  w.torque_Nm = V(0.02, -0.01, 0.005);
  const CableWrench before = compensateTool(w, X_BS, p_BT, tool);
  const V df(0.03, -0.01, 0.02), dtau(0.004, 0.001, -0.002);
  tareTool(tool, X_BS, p_BT, df, dtau);
  const CableWrench after = compensateTool(w, X_BS, p_BT, tool);
  EXPECT_TRUE((before.force_B_N - after.force_B_N).isApprox(df, 1e-12));
  EXPECT_TRUE((before.torque_T_B_Nm - after.torque_T_B_Nm).isApprox(dtau, 1e-12));
  // A non-finite residual changes nothing.
  const ToolParams kept = tool;
  tareTool(tool, X_BS, p_BT, V(std::nan(""), 0, 0), dtau);
  EXPECT_EQ(tool.force_bias_N, kept.force_bias_N);
  EXPECT_EQ(tool.torque_bias_Nm, kept.torque_bias_Nm);
}

}  // namespace
}  // namespace capstan::engine
