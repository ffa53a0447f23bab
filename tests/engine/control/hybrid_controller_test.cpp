#include "engine/control/differential_ik.h"
#include "engine/control/hybrid_controller.h"
#include "engine/control/robot_model.h"

#include <gtest/gtest.h>

#include <random>

namespace capstan::engine {
namespace {

constexpr double kp = 3.0, ko = 2.0, kf = 0.02;

TaskSpaceCommand rotatedCommand() {
  TaskSpaceCommand c;
  c.R_BC = Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.2, -0.4, 1.0).normalized()).toRotationMatrix();
  c.p_BC = Eigen::Vector3d(0.1, -0.2, 0.05);
  c.x_d_C = Eigen::Vector3d(0.03, -0.02, 0.04);
  c.f_d_C = Eigen::Vector3d(2.0, -1.0, 0.5);
  return c;
}

// Sigma splits the directions exactly: in {C}, force rows do not see the
// position error and position rows do not see the force.
TEST(HybridController, SelectionSplitsForceAndPositionDirections) {
  TaskSpaceCommand c = rotatedCommand();
  c.force_linear = {true, false, true};
  const Eigen::Isometry3d X = Eigen::Isometry3d(Eigen::Translation3d(0.4, 0.1, 0.2));
  const Eigen::Vector3d f(1.0, 0.5, -0.3);
  const Vector6d base = hybridTwist(c, X, f, kp, ko, kf);
  auto inC = [&](const Vector6d& z) { return Eigen::Vector3d(c.R_BC.transpose() * z.head<3>()); };
  // Moving the desired position changes only the position row (y of C).
  TaskSpaceCommand c2 = c;
  c2.x_d_C += Eigen::Vector3d(0.1, 0.1, 0.1);
  const Eigen::Vector3d d_pos = inC(hybridTwist(c2, X, f, kp, ko, kf)) - inC(base);
  EXPECT_NEAR(d_pos.x(), 0.0, 1e-12);
  EXPECT_NEAR(d_pos.y(), kp * 0.1, 1e-12);
  EXPECT_NEAR(d_pos.z(), 0.0, 1e-12);
  // Changing the desired force changes only the force rows (x, z of C).
  TaskSpaceCommand c3 = c;
  c3.f_d_C += Eigen::Vector3d(1.0, 1.0, 1.0);
  const Eigen::Vector3d d_force = inC(hybridTwist(c3, X, f, kp, ko, kf)) - inC(base);
  EXPECT_NEAR(d_force.x(), kf, 1e-12);
  EXPECT_NEAR(d_force.y(), 0.0, 1e-12);
  EXPECT_NEAR(d_force.z(), kf, 1e-12);
  // No angular force action: the measured force never turns the gripper.
  const Vector6d other_f = hybridTwist(c, X, Eigen::Vector3d(-3, 2, 1), kp, ko, kf);
  EXPECT_LT((other_f.tail<3>() - base.tail<3>()).norm(), 1e-12);
  const auto S = selectionMatrix(c.force_linear);
  EXPECT_EQ(S.diagonal(), (Vector6d() << 1, 0, 1, 0, 0, 0).finished());
  const auto S12 = selectionMatrix({true, false, false}, {false, true, false});
  EXPECT_EQ(S12.trace(), 2.0);
  EXPECT_EQ(S12(7, 7), 1.0);
}

TEST(HybridController, PurePositionAndPureForceLimits) {
  TaskSpaceCommand c = rotatedCommand();
  c.hold_orientation = false;
  const Eigen::Isometry3d X = Eigen::Isometry3d(Eigen::Translation3d(0.4, 0.1, 0.2));
  // All position: xdot = k_p R_BC (x_d - (R_CB x + t_CB)), whatever the force.
  c.force_linear = {false, false, false};
  const Eigen::Vector3d x_C = c.R_BC.transpose() * (X.translation() - c.p_BC);
  const Vector6d pos = hybridTwist(c, X, Eigen::Vector3d(5, 5, 5), kp, ko, kf);
  EXPECT_LT((pos.head<3>() - kp * c.R_BC * (c.x_d_C - x_C)).norm(), 1e-12);
  EXPECT_LT(pos.tail<3>().norm(), 1e-15);
  // All force: xdot = k_f R_BC (f_d - R_CB f), whatever the position.
  c.force_linear = {true, true, true};
  const Eigen::Vector3d f(0.3, -0.2, 1.1);
  const Vector6d force = hybridTwist(c, X, f, kp, ko, kf);
  EXPECT_LT((force.head<3>() - kf * c.R_BC * (c.f_d_C - c.R_BC.transpose() * f)).norm(), 1e-12);
  Eigen::Isometry3d X2 = X;
  X2.translation() += Eigen::Vector3d(1, 2, 3);
  EXPECT_LT((hybridTwist(c, X2, f, kp, ko, kf) - force).norm(), 1e-12);
}

TEST(HybridController, OrientationErrorTurnsTheCurrentIntoTheDesired) {
  const Eigen::Quaterniond Qc(Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitX()));
  const Eigen::Quaterniond Qd(Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()) * Qc);
  const Eigen::Vector3d e = orientationError(Qd, Qc);
  EXPECT_NEAR(e.z(), 2.0 * std::sin(0.05), 1e-12);
  EXPECT_NEAR(e.x(), 0.0, 1e-12);
  EXPECT_NEAR(orientationError(Qc, Qc).norm(), 0.0, 1e-12);
  // The short way round: q and -q are the same rotation.
  Eigen::Quaterniond Qd_neg = Qd;
  Qd_neg.coeffs() = -Qd.coeffs();
  EXPECT_LT((orientationError(Qd_neg, Qc) - e).norm(), 1e-12);
}

TEST(DualArm, IndividualAndCoordinatedRoundTrip) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 50; ++i) {
    Vector12d z;
    for (int k = 0; k < 12; ++k) z[k] = u(rng);
    EXPECT_LT((DualArm::coordinatedFromIndividual(DualArm::individualFromCoordinated(z)) - z).norm(), 1e-12);
    EXPECT_LT((DualArm::individualFromCoordinated(DualArm::coordinatedFromIndividual(z)) - z).norm(), 1e-12);
  }
  // A pure relative velocity moves the grippers apart symmetrically.
  Vector12d rel = Vector12d::Zero();
  rel.segment<3>(6) = Eigen::Vector3d(0, 0.2, 0);
  const Vector12d ind = DualArm::individualFromCoordinated(rel);
  EXPECT_NEAR(ind[1], -0.1, 1e-12);
  EXPECT_NEAR(ind[7], 0.1, 1e-12);
  // Poses and forces.
  Eigen::Isometry3d R = Eigen::Isometry3d::Identity(), L = R;
  R.translation() = Eigen::Vector3d(0.4, -0.1, 0.2);
  L.translation() = Eigen::Vector3d(0.4, 0.1, 0.2);
  L.linear() = Eigen::AngleAxisd(0.4, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_LT((DualArm::absolutePose(R, L).translation() - Eigen::Vector3d(0.4, 0, 0.2)).norm(), 1e-12);
  EXPECT_NEAR(Eigen::AngleAxisd(DualArm::absolutePose(R, L).rotation()).angle(), 0.2, 1e-12);
  EXPECT_LT((DualArm::relativePose(R, L).translation() - Eigen::Vector3d(0, 0.2, 0)).norm(), 1e-12);
  // A taut cable pulls the right gripper along +y and the left along -y; the
  // robot applies the opposite; the relative applied force is the tension along p_rel.
  const Eigen::Vector3d f_app_R(0, -2, 0), f_app_L(0, 2, 0);
  EXPECT_LT((DualArm::relativeForce(f_app_R, f_app_L) - Eigen::Vector3d(0, 2, 0)).norm(), 1e-12);
  EXPECT_LT(DualArm::absoluteForce(f_app_R, f_app_L).norm(), 1e-12);
}

const RobotModel& robot() {
  static const RobotModel r = RobotModel::loadUrdf(RobotModel::defaultUrdfPath());
  return r;
}

TEST(DifferentialIk, TracksACommandedTwistWithinOnePercentAwayFromSingularities) {
  DifferentialIk ik;
  for (Arm a : {Arm::kRight, Arm::kLeft}) {
    const ArmKinematics& arm = robot().arm(a);
    const Eigen::VectorXd q = robot().home(a);
    Vector6d V;
    V << 0.05, -0.02, 0.03, 0.1, -0.05, 0.2;
    const IkResult r = ik.solve(arm, q, V, 0.004);
    EXPECT_LT((arm.jacobian(q) * r.qdot_rad_s - V).norm() / V.norm(), 0.01);
    EXPECT_DOUBLE_EQ(r.scale, 1.0);
    EXPECT_EQ(r.clamped_joints, 0);
    EXPECT_TRUE(r.ok());
    // Integrated for 0.2 s the TCP follows the twist.
    Eigen::VectorXd qi = q;
    for (int k = 0; k < 50; ++k) qi += ik.solve(arm, qi, V, 0.004).qdot_rad_s * 0.004;
    const Eigen::Vector3d moved = arm.tcpPose(qi).translation() - arm.tcpPose(q).translation();
    EXPECT_LT((moved - 0.2 * V.head<3>()).norm(), 0.01 * 0.2 * V.head<3>().norm() + 2e-4);
  }
}

TEST(DifferentialIk, ScalesATooFastCommandAndReportsIt) {
  DifferentialIk ik;
  const ArmKinematics& arm = robot().arm(Arm::kRight);
  const Eigen::VectorXd q = robot().home(Arm::kRight);
  Vector6d V = Vector6d::Zero();
  V.head<3>() = Eigen::Vector3d(3.0, 0.0, 0.0);  // 3 m/s: beyond the joints
  const IkResult r = ik.solve(arm, q, V, 0.004);
  EXPECT_LT(r.scale, 1.0);
  EXPECT_FALSE(r.ok());
  EXPECT_TRUE((r.qdot_rad_s.cwiseAbs().array() <= arm.velocityLimits().array() + 1e-12).all());
  // Direction kept: the scaled command still moves along +x.
  const Vector6d achieved = arm.jacobian(q) * r.qdot_rad_s;
  EXPECT_GT(achieved.head<3>().normalized().x(), 0.99);
  EXPECT_LT(r.residual, 0.01);
}

TEST(DifferentialIk, HoldsJointsAtTheirLimitMargin) {
  DifferentialIk ik;
  const ArmKinematics& arm = robot().arm(Arm::kRight);
  Eigen::VectorXd q = robot().home(Arm::kRight);
  // Drive one joint right next to its upper limit, then push the TCP so it would go further.
  q[3] = arm.upperLimits()[3] - 0.051;
  int clamped = 0;
  for (int k = 0; k < 200; ++k) {
    // The twist joint 4 alone would make, pushing it up.
    const Vector6d V = 0.5 * arm.jacobian(q).col(3);
    const IkResult r = ik.solve(arm, q, V, 0.004);
    clamped += r.clamped_joints;
    q += r.qdot_rad_s * 0.004;
    ASSERT_TRUE(arm.withinLimits(q));
    for (int j = 0; j < arm.dof(); ++j) {
      EXPECT_LE(q[j], arm.upperLimits()[j] - ik.params().limit_margin_rad + 1e-9);
      EXPECT_GE(q[j], arm.lowerLimits()[j] + ik.params().limit_margin_rad - 1e-9);
    }
  }
  EXPECT_GT(clamped, 0);
  // Bad input: zero velocity, never a throw.
  const Eigen::VectorXd bad = q * std::nan("");  // every joint NaN
  EXPECT_TRUE(ik.solve(arm, bad, Vector6d::Ones(), 0.004).qdot_rad_s.isZero());
}

}  // namespace
}  // namespace capstan::engine
