// The chord of a span from a gripper: its direction (half the span's weight
// added back) and where it passes the gripper (the bending moment in the
// fingers, from the wrist's torque), on hand-made spans.
#include "engine/model/tool_compensation.h"

#include <gtest/gtest.h>

namespace capstan::engine {
namespace {

// The distance from point c to the line through o along u.
double distanceToLine(const Eigen::Vector3d& c, const Eigen::Vector3d& o, const Eigen::Vector3d& u) {
  return (c - o).cross(u.normalized()).norm();
}

TEST(ChordForce, AddsHalfTheSpansWeightUpwards) {
  const Eigen::Vector3d f(2.0, 0.5, -0.03);
  const Eigen::Vector3d g = chordForce(f, {0, 0, 0}, {0.3, 0.4, 0}, 0.2);  // 0.5 m span, 0.2 N/m
  EXPECT_LT((g - Eigen::Vector3d(2.0, 0.5, -0.03 + 0.05)).norm(), 1e-15);
}

TEST(ChordLineOrigin, WithoutATorqueTheLineGoesThroughTheTcp) {
  const Eigen::Vector3d p(0.4, -0.1, 0.03), g(1.5, 1.2, -0.02);
  EXPECT_LT((chordLineOrigin(p, g, Eigen::Vector3d::Zero()) - p).norm(), 1e-15);
  // A vertical pull has no span direction: the TCP.
  EXPECT_LT((chordLineOrigin(p, {0, 0, -2}, {0.001, 0.002, 0}) - p).norm(), 1e-15);
}

// A span whose chord passes 0.3 mm above the TCP (the fingers bend the DLO
// down as it leaves them): the moment balance gives tau = delta x g, and the
// line through the returned point along g meets the far end C again. A torque
// about the vertical (the DLO's bending round a post, not this plane's) does
// not move it.
TEST(ChordLineOrigin, TheFingersMomentMovesTheLineOntoTheFarEnd) {
  const Eigen::Vector3d p(0.4, -0.14, 0.03);
  const Eigen::Vector3d g = Eigen::Vector3d(0.03, 0.2, -0.002).normalized() * 2.0;  // along the chord, 2 N
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ().dot(g.normalized()) * g.normalized();
  const Eigen::Vector3d delta = 0.0003 * up.normalized();  // perpendicular to g, in the vertical plane
  const Eigen::Vector3d c = p + delta + 0.2 * g.normalized();  // the far end, on the true chord
  const Eigen::Vector3d tau = delta.cross(g);
  ASSERT_GT(distanceToLine(c, p, g), 2.5e-4);  // through the TCP: 0.3 mm off
  const Eigen::Vector3d o = chordLineOrigin(p, g, tau);
  EXPECT_LT(distanceToLine(c, o, g), 1e-9);
  const Eigen::Vector3d o_post = chordLineOrigin(p, g, tau + Eigen::Vector3d(0, 0, 2.5e-3));
  EXPECT_LT((o_post - o).norm(), 1e-12);
}

}  // namespace
}  // namespace capstan::engine
