// The probe's choice of motion (planProbe): the sense that bends the DLO
// more at the contact, the workspace, and the span whose turn adds the most
// information.

#include "engine/pipeline/probe_behaviour.h"

#include "engine/primitives/coordinated_move.h"
#include "fake_port.h"

#include <gtest/gtest.h>

namespace capstan::engine {
namespace {

using V = Eigen::Vector3d;

constexpr double kTurn = 0.35, kSpeed = 0.012, kRate = 0.2, kDt = 0.004;

// The left span from a chain end at the board's middle to the left gripper,
// the pending contact half way along it.
ProbeCandidate leftSpan(double end_x) {
  ProbeCandidate c;
  c.arm = Arm::kLeft;
  c.gripper_B = V(0.42, 0.20, 0.03);
  c.guess_B = V(0.42, 0.10, 0.03);
  c.chain_end_B = V(end_x, 0.0, 0.03);
  return c;
}

TEST(ProbePlan, TurnsTheNearSpanTheWayThatBendsTheDloMoreAtTheContact) {
  const SafetyLimits limits;
  // The chain's end behind the contact (-x): the gripper turns to -x, which
  // is counterclockwise about z for a gripper at +y of the contact.
  const auto behind = planProbe({leftSpan(0.40)}, kTurn, kSpeed, kRate, kDt, limits);
  ASSERT_TRUE(behind);
  EXPECT_EQ(behind->arm, Arm::kLeft);
  EXPECT_GT(behind->angle_rad, 0.0);
  EXPECT_NEAR(std::abs(behind->angle_rad), kTurn, 1e-12);
  EXPECT_TRUE(behind->center_B.isApprox(V(0.42, 0.10, 0.03)));
  // The gripper moves at the speed asked: 12 mm/s at 0.1 m is 0.12 rad/s.
  EXPECT_NEAR(behind->angular_speed_rad_s, 0.12, 1e-9);
  const auto ahead = planProbe({leftSpan(0.44)}, kTurn, kSpeed, kRate, kDt, limits);
  ASSERT_TRUE(ahead);
  EXPECT_LT(ahead->angle_rad, 0.0);
  EXPECT_GT(behind->min_eigenvalue, 0.0);
}

TEST(ProbePlan, AGripperThatWouldLeaveTheWorkspaceIsNotTurned) {
  SafetyLimits limits;
  // The turn to -x takes the gripper 35 mm back: a box edge 2 cm behind it.
  limits.workspace_min_B_m.x() = 0.40;
  EXPECT_FALSE(planProbe({leftSpan(0.40)}, kTurn, kSpeed, kRate, kDt, limits));
  // The other sense (chain end ahead) turns it forwards, inside.
  EXPECT_TRUE(planProbe({leftSpan(0.44)}, kTurn, kSpeed, kRate, kDt, limits));
  // A gripper 1 cm from the guess: its line turns by little per mm of the guess's error.
  ProbeCandidate near = leftSpan(0.40);
  near.guess_B = V(0.42, 0.19, 0.03);
  EXPECT_FALSE(planProbe({near}, kTurn, kSpeed, kRate, kDt, SafetyLimits{}));
  EXPECT_FALSE(planProbe({}, kTurn, kSpeed, kRate, kDt, SafetyLimits{}));
}

TEST(ProbePlan, ChoosesTheSpanWhoseTurnLeavesTheMostInformationInItsLeastDirection) {
  ProbeCandidate left = leftSpan(0.40);
  ProbeCandidate right;
  right.arm = Arm::kRight;
  right.gripper_B = V(0.42, -0.20, 0.03);
  right.guess_B = V(0.42, -0.10, 0.03);
  right.chain_end_B = V(0.40, 0.0, 0.03);
  // The right span's lines have already turned (information across its
  // lines and along them); the left one's are all parallel (none along y).
  right.information << 400.0, 0.0, 0.0, 300.0;
  left.information << 800.0, 0.0, 0.0, 0.0;
  const auto plan = planProbe({left, right}, kTurn, kSpeed, kRate, kDt, SafetyLimits{});
  ASSERT_TRUE(plan);
  EXPECT_EQ(plan->arm, Arm::kRight);
  // The right turn alone adds what the left one does (the same geometry,
  // mirrored): the choice is the lines the span already has.
  const auto alone = planProbe({right}, kTurn, kSpeed, kRate, kDt, SafetyLimits{});
  right.information.setZero();
  const auto fresh = planProbe({right}, kTurn, kSpeed, kRate, kDt, SafetyLimits{});
  ASSERT_TRUE(alone && fresh);
  EXPECT_GT(alone->min_eigenvalue, fresh->min_eigenvalue);
  // A turn of nothing plans nothing.
  EXPECT_FALSE(planProbe({right}, 0.0, kSpeed, kRate, kDt, SafetyLimits{}));
}

// A leg that turned back on the tension leaves its A aborted, which reports
// failed; a probe with no turn to make must not leave it active (the
// pipeline would end the run on it: two tuning runs did).
TEST(ProbeBehaviour, WithNoTurnToMakeItClearsTheAbortedLegAndHandsBack) {
  const Params p = test::defaultParams();
  test::Scene scene;
  test::FakePort port(scene.graph(p.model));
  ContactBook book(p.estimator);
  ContactTracker tracker(p.model, p.estimator, p.pipeline, EstimatorKind::kTwoSensor);
  SearchBehaviour search(p.estimator, p.pipeline);
  ProbeBehaviour probe(p.estimator, p.pipeline);
  TickContext c = scene.straight();
  c.graph = &port.graph();
  port.run(std::make_unique<CoordinatedMove>(CoordinatedMoveParams{}));
  port.tick(c);
  port.abort("tension near the limit");
  ASSERT_EQ(port.active()->status().state, PrimitiveState::kFailed);
  probe.start(c, tracker, book, port);  // nothing pending: no turn fits
  EXPECT_EQ(port.active(), nullptr);
  EXPECT_EQ(test::countEvents(book.events, PipelineEvent::Kind::kRecovery), 1);
  EXPECT_EQ(probe.step(c, search, tracker, book, port), ProbeBehaviour::Result::kDone);
}

}  // namespace
}  // namespace capstan::engine
