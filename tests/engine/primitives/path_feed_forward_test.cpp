// A's feed-forward on the gripper-gripper line: the separation rate that
// keeps the DLO's path between the grippers constant, from the directions
// the cable leaves each gripper.
#include "engine/primitives/coordinated_move.h"

#include <gtest/gtest.h>

#include <cmath>

namespace capstan::engine {
namespace {

const Eigen::Vector3d kU = Eigen::Vector3d::UnitY();  // right gripper at -y, left at +y

// The path length right gripper -> posts -> left gripper.
double pathLength(const Eigen::Vector3d& p_R, const std::vector<Eigen::Vector3d>& posts, const Eigen::Vector3d& p_L) {
  double L = 0.0;
  Eigen::Vector3d a = p_R;
  for (const auto& c : posts) {
    L += (c - a).norm();
    a = c;
  }
  return L + (p_L - a).norm();
}

// The pulls a taut DLO at tension T puts on each gripper: along its first span.
Eigen::Vector3d pull(const Eigen::Vector3d& gripper, const Eigen::Vector3d& toward, double T) {
  return T * (toward - gripper).normalized();
}

TEST(PathFeedForward, AStraightDloAsksNothing) {
  const Eigen::Vector3d f_R = 2.0 * kU, f_L = -2.0 * kU;
  EXPECT_NEAR(pathHoldingSeparationRate(f_R, f_L, kU, Eigen::Vector3d(0.006, 0, 0), 0.5, 0.012), 0.0, 1e-12);
}

// Two posts behind the motion (a slot's far side): the grippers 90 mm past
// them, moving on at 6 mm/s. The rate holds the path to first order, and
// flips the moment the motion does.
TEST(PathFeedForward, AWrappedDloKeepsItsPathAndTheReversalFlipsTheRate) {
  const std::vector<Eigen::Vector3d> posts = {{0.43, -0.03, 0.0}, {0.43, 0.03, 0.0}};
  const Eigen::Vector3d p_R(0.52, -0.17, 0.0), p_L(0.52, 0.17, 0.0);
  const Eigen::Vector3d f_R = pull(p_R, posts[0], 2.0), f_L = pull(p_L, posts[1], 2.0);
  for (const double v : {0.006, -0.006}) {
    const Eigen::Vector3d v_abs(v, 0.0, 0.0);
    const double s = pathHoldingSeparationRate(f_R, f_L, kU, v_abs, 0.5, 0.012);
    EXPECT_LT(s * v, 0.0) << "moving on shortens the path (grippers close), moving back lengthens it (they part)";
    const double dt = 1e-3;
    const Eigen::Vector3d R1 = p_R + dt * (v_abs - 0.5 * s * kU), L1 = p_L + dt * (v_abs + 0.5 * s * kU);
    const double dL = pathLength(R1, posts, L1) - pathLength(p_R, posts, p_L);
    const double dL_without = pathLength(p_R + dt * v_abs, posts, p_L + dt * v_abs) - pathLength(p_R, posts, p_L);
    EXPECT_LT(std::abs(dL), 1e-3 * std::abs(dL_without)) << "v " << v;
    EXPECT_GT(std::abs(dL_without), 1e-6);
  }
}

TEST(PathFeedForward, ASlackOrFoldedDloAsksNothingAndTheRateIsBounded) {
  const Eigen::Vector3d v_abs(0.006, 0.0, 0.0);
  // Slack: no direction to read.
  EXPECT_EQ(pathHoldingSeparationRate(Eigen::Vector3d(0.05, 0.1, 0), Eigen::Vector3d(0.4, -1.0, 0), kU, v_abs, 0.5, 0.012),
            0.0);
  // Spans turned past 60 deg from the gripper line.
  const Eigen::Vector3d f_R = 2.0 * Eigen::Vector3d(-std::sin(1.2), std::cos(1.2), 0.0);
  const Eigen::Vector3d f_L = 2.0 * Eigen::Vector3d(-std::sin(1.2), -std::cos(1.2), 0.0);
  EXPECT_EQ(pathHoldingSeparationRate(f_R, f_L, kU, v_abs, 0.5, 0.012), 0.0);
  // At 55 deg the geometry asks 2 sin / cos = 2.9 times the speed: bounded at the maximum.
  const Eigen::Vector3d g_R = 2.0 * Eigen::Vector3d(-std::sin(0.96), std::cos(0.96), 0.0);
  const Eigen::Vector3d g_L = 2.0 * Eigen::Vector3d(-std::sin(0.96), -std::cos(0.96), 0.0);
  EXPECT_NEAR(pathHoldingSeparationRate(g_R, g_L, kU, v_abs, 0.5, 0.012), -0.012, 1e-12);
  // A vertical motion (lowering) asks nothing of the board's plane, whatever the weight's tilt.
  const Eigen::Vector3d h_R(0.0, 2.0, -0.1), h_L(0.0, -2.0, -0.1);
  EXPECT_NEAR(pathHoldingSeparationRate(h_R, h_L, kU, Eigen::Vector3d(0, 0, -0.01), 0.5, 0.012), 0.0, 1e-12);
}

}  // namespace
}  // namespace capstan::engine
