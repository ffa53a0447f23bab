// The pull of a slack DLO hanging from a gripper to a fixed end (the
// catenary): the weight shared between the two ends, the horizontal
// tension balanced, the limits of a level, a vertical and a taut span.
#include "engine/model/slack_span.h"

#include <gtest/gtest.h>

#include <cmath>

namespace capstan::engine {
namespace {

using V = Eigen::Vector3d;
constexpr double kRhoG = 0.3;  // N/m

// Both ends' pulls: the DLO's weight, and nothing horizontal left over.
void expectBalanced(const V& a, const V& b, double length) {
  const auto pa = slackSpanPull(a, b, length, kRhoG), pb = slackSpanPull(b, a, length, kRhoG);
  ASSERT_TRUE(pa && pb);
  EXPECT_NEAR(pa->z() + pb->z(), -kRhoG * length, 1e-9);
  EXPECT_NEAR(pa->x() + pb->x(), 0.0, 1e-9);
  EXPECT_NEAR(pa->y() + pb->y(), 0.0, 1e-9);
  // Each pulls its end horizontally towards the other.
  EXPECT_GT(pa->head<2>().dot((b - a).head<2>()), 0.0);
}

TEST(SlackSpanPull, TheEndsShareTheWeightAndBalanceTheHorizontalPull) {
  expectBalanced(V(0.40, 0.20, 0.25), V(0.45, 0.40, 0.10), 0.30);  // configuration 4's: the end below
  expectBalanced(V(0.40, -0.10, 0.24), V(0.39, -0.35, 0.26), 0.30);  // an end a little above
  expectBalanced(V(0, 0, 0), V(0.1, 0, 0), 1.0);                   // deep sag
  expectBalanced(V(0, 0, 0), V(0.299, 0, 0), 0.3);                 // nearly taut
}

TEST(SlackSpanPull, ALevelSpanHangsHalfItsWeightOnEachEnd) {
  const auto p = slackSpanPull(V(0, 0, 0), V(0.2, 0, 0), 0.3, kRhoG);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->z(), -0.5 * kRhoG * 0.3, 1e-9);
  EXPECT_GT(p->x(), 0.0);
  EXPECT_NEAR(p->y(), 0.0, 1e-12);
}

// The lower the end, the more of the DLO the gripper carries; configuration
// 4's end 150 mm down and 206 mm off holds 60 mm of the 300 (solved apart:
// a = 85.5 mm, the vertex 150 mm out; its arc 300 mm and rise -150 mm checked).
TEST(SlackSpanPull, TheLowerTheEndTheMoreTheGripperCarries) {
  const V g(0.40, 0.20, 0.25), end(0.45, 0.40, 0.10);
  const auto p = slackSpanPull(g, end, 0.30, kRhoG);
  ASSERT_TRUE(p);
  EXPECT_NEAR(-p->z() / kRhoG, 0.2398, 0.0005);
  EXPECT_NEAR(p->head<2>().norm() / kRhoG, 0.0855, 0.0005);
  double last = 0.0;
  for (const double drop : {-0.1, 0.0, 0.1, 0.2}) {
    const auto q = slackSpanPull(g, g + V(0.1, 0, -drop), 0.30, kRhoG);
    ASSERT_TRUE(q);
    EXPECT_LT(q->z(), last) << drop;  // more weight down
    last = q->z();
  }
}

TEST(SlackSpanPull, AnEndStraightBelowHangsTheDloInAU) {
  const auto p = slackSpanPull(V(0, 0, 0.3), V(0, 0, 0.2), 0.3, kRhoG);  // 0.1 m down, 0.3 m of DLO
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->z(), -kRhoG * 0.2, 1e-12);
  EXPECT_EQ(p->head<2>().norm(), 0.0);
  // Just off the vertical the catenary comes to nearly the same.
  const auto q = slackSpanPull(V(0, 0, 0.3), V(0.002, 0, 0.2), 0.3, kRhoG);
  ASSERT_TRUE(q);
  EXPECT_NEAR(q->z(), p->z(), 0.01 * kRhoG);
}

TEST(SlackSpanPull, ATautOrBadSpanHasNoSlackPull) {
  EXPECT_FALSE(slackSpanPull(V(0, 0, 0), V(0.3, 0, 0), 0.3, kRhoG));
  EXPECT_FALSE(slackSpanPull(V(0, 0, 0), V(0.3, 0.1, 0), 0.3, kRhoG));
  EXPECT_FALSE(slackSpanPull(V(0, 0, 0), V(0.1, 0, 0), 0.0, kRhoG));
  EXPECT_FALSE(slackSpanPull(V(0, 0, 0), V(0.1, 0, 0), 0.3, 0.0));
  EXPECT_FALSE(slackSpanPull(V(0, 0, NAN), V(0.1, 0, 0), 0.3, kRhoG));
  EXPECT_FALSE(slackSpanPull(V(0, 0, 0), V(0.1, 0, 0), INFINITY, kRhoG));
}

}  // namespace
}  // namespace capstan::engine
