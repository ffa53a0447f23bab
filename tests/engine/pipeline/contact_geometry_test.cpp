// The geometry the pipeline's estimates share (engine/pipeline/contact_geometry.h)
// against analytic answers.

#include "engine/pipeline/contact_geometry.h"

#include "engine/model/tool_compensation.h"
#include "fake_port.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

namespace capstan::engine {
namespace {

constexpr double kPi = std::numbers::pi;
using V = Eigen::Vector3d;

TEST(ContactGeometry, AngleBetweenKnownPairs) {
  EXPECT_NEAR(angleBetween(V::UnitX(), V::UnitY()), kPi / 2, 1e-12);
  EXPECT_NEAR(angleBetween(V::UnitX(), 3.0 * V::UnitX()), 0.0, 1e-7);
  EXPECT_NEAR(angleBetween(V::UnitX(), -2.0 * V::UnitX()), kPi, 1e-7);
  EXPECT_NEAR(angleBetween(V(1, 0, 0), V(0.5, std::sqrt(3.0) / 2, 0)), kPi / 3, 1e-12);
  // Scale-free, and symmetric.
  const V a(0.3, -1.2, 0.7), b(-2.0, 0.1, 0.4);
  EXPECT_NEAR(angleBetween(a, b), angleBetween(5.0 * a, 0.01 * b), 1e-12);
  EXPECT_NEAR(angleBetween(a, b), angleBetween(b, a), 1e-12);
  EXPECT_NEAR(angleBetween(a, b), std::acos(a.dot(b) / (a.norm() * b.norm())), 1e-12);
}

TEST(ContactGeometry, AngleBetweenAZeroVectorIsZero) {
  EXPECT_EQ(angleBetween(V::Zero(), V::UnitX()), 0.0);
  EXPECT_EQ(angleBetween(V::UnitY(), V::Zero()), 0.0);
  EXPECT_EQ(angleBetween(V(1e-7, 0, 0), V(0, 1e-7, 0)), 0.0);  // |a||b| < 1e-12
}

TEST(ContactGeometry, SignedPlanarAngleTurnsFromTheSecondToTheFirstAboutZ) {
  EXPECT_NEAR(signedPlanarAngle(V::UnitY(), V::UnitX()), kPi / 2, 1e-12);   // x to y: counterclockwise
  EXPECT_NEAR(signedPlanarAngle(V::UnitX(), V::UnitY()), -kPi / 2, 1e-12);
  EXPECT_NEAR(std::abs(signedPlanarAngle(-V::UnitX(), V::UnitX())), kPi, 1e-12);
  // The vertical parts do not count; its size is planarAngle's.
  const V a(0.3, -1.2, 0.7), b(-2.0, 0.1, -5.0);
  EXPECT_NEAR(std::abs(signedPlanarAngle(a, b)), planarAngle(a, b), 1e-12);
  EXPECT_NEAR(signedPlanarAngle(a, b), -signedPlanarAngle(b, a), 1e-12);
  EXPECT_NEAR(signedPlanarAngle(a + 3.0 * V::UnitZ(), b), signedPlanarAngle(a, b), 1e-12);
  // No horizontal part: 0.
  EXPECT_EQ(signedPlanarAngle(V::UnitZ(), V::UnitX()), 0.0);
  EXPECT_EQ(signedPlanarAngle(V::UnitX(), V::Zero()), 0.0);
}

TEST(ContactGeometry, StretchedLengthUnderTension) {
  EXPECT_NEAR(stretchedLength(0.30, 2.0, 800.0), 0.30 * (1.0 + 2.0 / 800.0), 1e-15);
  EXPECT_DOUBLE_EQ(stretchedLength(0.30, 2.0, 0.0), 0.30);    // inextensible
  EXPECT_DOUBLE_EQ(stretchedLength(0.30, 2.0, -5.0), 0.30);   // EA <= 0: inextensible
  EXPECT_DOUBLE_EQ(stretchedLength(0.30, 0.0, 800.0), 0.30);  // no tension, no stretch
}

TEST(ContactGeometry, LengthConstrainedPointRecoversTheContactOnTheNearLine) {
  // DLO: far gripper -> p_prev (fixed contact) -> p (new contact) -> near gripper p_n.
  const V p_far(0.40, -0.15, 0.03), p_prev(0.37, -0.05, 0.03), p(0.36, 0.06, 0.03), p_n(0.41, 0.15, 0.03);
  const double length = (p_far - p_prev).norm() + (p_prev - p).norm() + (p - p_n).norm();
  const V u = (p - p_n).normalized();
  const auto got = lengthConstrainedPoint(p_n, u, p_far, p_prev, length);
  ASSERT_TRUE(got.has_value());
  EXPECT_LT((*got - p).norm(), 1e-12);
  // Longer DLO: the point moves on along the near line, still on it.
  const auto longer = lengthConstrainedPoint(p_n, u, p_far, p_prev, length + 0.01);
  ASSERT_TRUE(longer.has_value());
  EXPECT_GT((*longer - p_n).dot(u), (p - p_n).dot(u));
  EXPECT_LT(((*longer - p_n) - (*longer - p_n).dot(u) * u).norm(), 1e-12);
  const double s = (*longer - p_n).norm();
  EXPECT_NEAR((p_far - p_prev).norm() + (p_prev - *longer).norm() + s, length + 0.01, 1e-12);
}

TEST(ContactGeometry, LengthConstrainedPointNoneWhenTheDloIsTooShort) {
  const V p_far(0.40, -0.15, 0.03), p_prev(0.37, -0.05, 0.03), p_n(0.41, 0.15, 0.03);
  const V u = (V(0.36, 0.06, 0.03) - p_n).normalized();
  // Shorter than far -> prev -> near gripper in straight lines: no point fits.
  const double too_short = (p_far - p_prev).norm() + (p_prev - p_n).norm() - 0.005;
  EXPECT_FALSE(lengthConstrainedPoint(p_n, u, p_far, p_prev, too_short).has_value());
}

TEST(ContactGeometry, NearLineTriangulationCrossesAtTheKnownPoint) {
  const V q(0.36, 0.06, 0.03);
  NearLineTriangulation tri;
  EXPECT_EQ(tri.lines(), 0);
  // The near gripper pivoting about q (as A makes it): lines from p_n through q.
  for (int k = 0; k <= 10; ++k) {
    const double a = 0.02 * k;  // up to 0.2 rad
    const V p_n = q + 0.12 * V(std::sin(a), std::cos(a), 0.0);
    tri.add((q - p_n).normalized(), p_n);
  }
  EXPECT_EQ(tri.lines(), 11);
  EXPECT_NEAR(tri.spread_rad(), 0.2, 1e-9);
  const auto c = tri.crossing();
  ASSERT_TRUE(c.has_value());
  EXPECT_LT((*c - q).norm(), 1e-9);
  tri.reset();
  EXPECT_EQ(tri.lines(), 0);
  EXPECT_EQ(tri.spread_rad(), 0.0);
}

TEST(ContactGeometry, TheReferenceMovesTheLinesKeptBeforeItAndAfterItWasCleared) {
  // Lines pivoting about q, each passing it 1 mm off on its left: the
  // shift the reference applies (1 mm back across each line) puts the
  // crossing on q, for the lines added before the reference as for those
  // added after it was cleared; unmoved they cross off q.
  const V q(0.36, 0.06, 0.03);
  const auto across = [](const V& u) { return V(V::UnitZ().cross(u).normalized()); };
  const auto back = [&](const V& u, const V&) { return V(-0.001 * across(u)); };
  const auto addLines = [&](NearLineTriangulation& tri, int from, int to, bool moved) {
    for (int k = from; k <= to; ++k) {
      const double a = 0.02 * k;
      const V p_n = q + 0.12 * V(std::sin(a), std::cos(a), 0.0);
      const V u = (q - p_n).normalized();
      const V off = p_n + 0.001 * across(u);
      tri.add(u, moved ? V(off + back(u, off)) : off);
    }
  };
  NearLineTriangulation tri;
  addLines(tri, 0, 4, false);
  ASSERT_FALSE(tri.reference().has_value());
  tri.setReference(q, back);
  ASSERT_TRUE(tri.reference().has_value());
  addLines(tri, 5, 10, true);  // after the reference: the caller moves them
  EXPECT_LT((*tri.crossing() - q).norm(), 1e-9);
  tri.clearReference();
  EXPECT_FALSE(tri.reference().has_value());
  addLines(tri, 11, 15, false);
  EXPECT_GT((*tri.crossing() - q).norm(), 1e-4);  // the unmoved ones pull it off
  tri.setReference(q, back);
  EXPECT_LT((*tri.crossing() - q).norm(), 1e-9);
  tri.reset();
  EXPECT_FALSE(tri.reference().has_value());
}

TEST(ContactGeometry, NearLineTriangulationIsTheLeastSquaresPointOfSkewLines) {
  // The x axis and a line along y through (0, 0, 1) never meet: the point
  // nearest both is the middle of their common perpendicular.
  NearLineTriangulation tri;
  tri.add(V::UnitX(), V(0.3, 0, 0));
  tri.add(V::UnitY(), V(0, -0.2, 1));
  EXPECT_NEAR(tri.spread_rad(), kPi / 2, 1e-12);
  const auto c = tri.crossing();
  ASSERT_TRUE(c.has_value());
  EXPECT_LT((*c - V(0, 0, 0.5)).norm(), 1e-12);
}

TEST(ContactGeometry, PaperPropagatedForceMirrorsTheHorizontalPart) {
  EXPECT_EQ(paperPropagatedForce(V(1.0, -2.0, 0.5)), V(-1.0, 2.0, 0.5));
}

TEST(ContactGeometry, SpanLinesOfStraightWeightlessSpansAreTheWristLines) {
  test::Scene s;
  s.rho_g_N_per_m = 0.0;
  const V peg(0.38, 0.0, 0.03);
  const TickContext ctx = s.peg(peg);
  const SpanLines l = spanLines(ctx, V(0.40, 0.0, 0.03), 0.0, 0.0, EstimatorParams{});
  EXPECT_LT((l.f_R - ctx.f_R_B).norm(), 1e-15);
  EXPECT_LT((l.f_L - ctx.f_L_B).norm(), 1e-15);
  EXPECT_LT((l.o_R - s.p_R).norm(), 1e-15);
  EXPECT_LT((l.o_L - s.p_L).norm(), 1e-15);
}

TEST(ContactGeometry, SpanLinesAddHalfTheSpanWeightBack) {
  test::Scene s;
  const TickContext ctx = s.peg(V(0.38, 0.0, 0.03));
  const V p_mid(0.40, 0.0, 0.03);
  const double rho_g = 0.02 * 9.81;
  const SpanLines l = spanLines(ctx, p_mid, rho_g, 0.0, EstimatorParams{});
  EXPECT_NEAR(l.f_R.z() - ctx.f_R_B.z(), 0.5 * rho_g * (s.p_R - p_mid).norm(), 1e-15);
  EXPECT_NEAR(l.f_L.z() - ctx.f_L_B.z(), 0.5 * rho_g * (s.p_L - p_mid).norm(), 1e-15);
  EXPECT_LT((l.f_R - ctx.f_R_B).head<2>().norm(), 1e-15);
}

// Stop 48: a wrist holds its span and the end hanging beyond its grasp;
// the line is drawn from the span's pull alone (the end's whole weight, as
// the graph is told it), and switched off the end stays in the pull.
TEST(ContactGeometry, SpanLinesTakeEachWristsHangingEndOffItsPull) {
  test::Scene s;
  const V peg(0.38, 0.0, 0.03), p_mid(0.40, 0.0, 0.03);
  ModelParams model;
  model.mass_per_length_kg_per_m = 0.02;
  DloGraph graph = s.graph(model);
  const double m_R = 0.02 * 0.12, m_L = 0.02 * 0.03;  // 120 mm and 30 mm hanging
  for (const auto& p : graph.points()) {
    FeaturePoint* g = graph.find(p.id);
    if (g->cls == FeatureClass::kGripper) g->hanging_mass_kg = g->arm == Arm::kRight ? m_R : m_L;
  }
  EXPECT_NEAR(graph.hangingPull(Arm::kRight).z(), -m_R * model.gravity_m_per_s2, 1e-15);
  EXPECT_NEAR(graph.hangingPull(Arm::kLeft).z(), -m_L * model.gravity_m_per_s2, 1e-15);
  EXPECT_EQ(graph.hangingPull(Arm::kLeft).head<2>(), Eigen::Vector2d::Zero());
  TickContext ctx = s.peg(peg);
  // What the wrists read: the spans and, downwards, their ends.
  ctx.f_R_B += graph.hangingPull(Arm::kRight);
  ctx.f_L_B += graph.hangingPull(Arm::kLeft);
  ctx.graph = &graph;
  const double rho_g = model.weightPerLength_N_per_m();
  const SpanLines off = spanLines(ctx, p_mid, rho_g, 0.0, EstimatorParams{});
  EstimatorParams end_kept;
  end_kept.hanging_end_off = false;
  const SpanLines kept = spanLines(ctx, p_mid, rho_g, 0.0, end_kept);
  const auto chord = [&](const V& p_grip, const V& f) {
    return chordForce(f, p_grip, p_mid, rho_g);
  };
  // Off: the chord of the span's own pull, the same as a wrist with no end.
  const TickContext bare = s.peg(peg);
  EXPECT_LT((off.f_R - chord(s.p_R, bare.f_R_B)).norm(), 1e-15);
  EXPECT_LT((off.f_L - chord(s.p_L, bare.f_L_B)).norm(), 1e-15);
  // Kept: lower by the end's weight, each line tilted down by W / T.
  EXPECT_NEAR(kept.f_R.z() - off.f_R.z(), -m_R * model.gravity_m_per_s2, 1e-15);
  EXPECT_NEAR(kept.f_L.z() - off.f_L.z(), -m_L * model.gravity_m_per_s2, 1e-15);
  EXPECT_LT((spanPull(ctx.f_R_B, &graph, Arm::kRight, true) - bare.f_R_B).norm(), 1e-15);
  EXPECT_EQ(spanPull(ctx.f_R_B, &graph, Arm::kRight, false), ctx.f_R_B);
  // No graph (a unit context): nothing to take off.
  EXPECT_EQ(spanPull(ctx.f_R_B, nullptr, Arm::kRight, true), ctx.f_R_B);
  ctx.graph = nullptr;
  EXPECT_LT((spanLines(ctx, p_mid, rho_g, 0.0, EstimatorParams{}).f_R - kept.f_R).norm(), 1e-15);
  // A fixture linked beyond the right gripper (Algorithm 1): that end is
  // held, not hanging, as eq. (1) counts it; the left one still hangs.
  FeaturePoint clamp;
  clamp.cls = FeatureClass::kFullyConstrained;
  clamp.p_B = V(0.40, -0.30, 0.10);
  clamp.linked = true;
  graph.prepend(clamp);
  EXPECT_EQ(graph.hangingPull(Arm::kRight), V::Zero());
  EXPECT_NEAR(graph.hangingPull(Arm::kLeft).z(), -m_L * model.gravity_m_per_s2, 1e-15);
}

TEST(ContactGeometry, SpanLinesElasticaShiftIsMomentOverTensionAwayFromThePush) {
  // A symmetric bend round a peg behind (-x) the grippers: both lines move by
  // M / T = 2 sqrt(EI T) sin(bend / 4) / T, across each line, towards +x.
  test::Scene s;
  s.rho_g_N_per_m = 0.0;
  const V peg(0.38, 0.0, 0.03);
  const TickContext ctx = s.peg(peg);
  const double EI = 2.0e-5, T = s.tension_N;
  const SpanLines l = spanLines(ctx, peg, 0.0, EI, EstimatorParams{});
  const double bend = kPi - angleBetween(ctx.f_R_B, ctx.f_L_B);
  const double d = 2.0 * std::sqrt(EI * T) * std::sin(0.25 * bend) / T;
  EXPECT_NEAR((l.o_R - s.p_R).norm(), d, 1e-12);
  EXPECT_NEAR((l.o_L - s.p_L).norm(), d, 1e-12);
  EXPECT_GT((l.o_R - s.p_R).x(), 0.0);
  EXPECT_NEAR((l.o_R - s.p_R).dot(ctx.f_R_B), 0.0, 1e-15);  // across the line
  EXPECT_GT(d, 1e-4);                                       // it is not nothing
}

// The contacted surface: a cable radius from the centre line towards the
// obstacle, along the two spans' pull (they pull the DLO against the
// obstacle inside its bend), in the horizontal plane.
TEST(ContactGeometry, TheContactedSurfaceLiesACableRadiusAlongTheSpansPull) {
  const Eigen::Vector3d p(0.40, 0.0, 0.03);
  // The grippers at +-x and +y of the contact: the spans pull the DLO
  // towards +y, against the peg inside the bend.
  const Eigen::Vector3d a = p + Eigen::Vector3d(0.15, 0.10, 0.02), b = p + Eigen::Vector3d(-0.15, 0.10, 0.02);
  const Eigen::Vector3d s = contactSurfacePoint(p, a, b, 0.002);
  EXPECT_TRUE(s.isApprox(p + Eigen::Vector3d(0.0, 0.002, 0.0), 1e-12)) << s.transpose();
  // Asymmetric spans: along their bisector, still a radius away, z kept.
  const Eigen::Vector3d s2 = contactSurfacePoint(p, p + Eigen::Vector3d(0.2, 0.0, 0.0), p + Eigen::Vector3d(0.0, 0.1, 0.0), 0.003);
  EXPECT_NEAR((s2 - p).norm(), 0.003, 1e-12);
  EXPECT_NEAR(s2.z(), p.z(), 1e-15);
  EXPECT_TRUE((s2 - p).normalized().isApprox(Eigen::Vector3d(1, 1, 0).normalized(), 1e-12));
  // Straight through, an unknown diameter or a degenerate span: the centre line.
  EXPECT_EQ(contactSurfacePoint(p, p + Eigen::Vector3d(0.1, 0, 0), p - Eigen::Vector3d(0.1, 0, 0), 0.002), p);
  EXPECT_EQ(contactSurfacePoint(p, a, b, 0.0), p);
  EXPECT_EQ(contactSurfacePoint(p, p, b, 0.002), p);
}

// The DLO's turns at two contacts between the grippers, walking from the
// right gripper: one post wrapped turns it one way at both ends of its arc,
// a slot's two posts in an S.
TEST(ContactGeometry, TwoBendsWalkFromTheRightGripperWhicheverPointComesFirst) {
  const V p_R(0.40, -0.20, 0.03), p_L(0.40, 0.20, 0.03);
  // Round a post ahead of the grippers, walking +y: the DLO turns
  // counterclockwise (+) at both ends of its arc.
  const V a(0.46, -0.01, 0.03), b(0.46, 0.01, 0.03);
  const TwoBends t = twoBends(p_R, a, b, p_L);
  const double in = std::atan2(0.06, 0.19);  // from R to a, against the y axis
  EXPECT_NEAR(t.at_right, in, 1e-12);
  EXPECT_NEAR(t.at_left, in, 1e-12);
  EXPECT_NEAR(t.chord_m, 0.02, 1e-12);
  // Given in the other order, the same walk.
  const TwoBends u = twoBends(p_R, b, a, p_L);
  EXPECT_NEAR(u.at_right, t.at_right, 1e-12);
  EXPECT_NEAR(u.at_left, t.at_left, 1e-12);
}

TEST(ContactGeometry, OneWrapIsTwoPointsWithinTheChordAndNoClearS) {
  const double s_bend = 4.0 * kPi / 180.0;
  // One post: same sense, near.
  EXPECT_TRUE(oneWrap(TwoBends{-0.3, -0.3, 0.022}, 0.04, s_bend));
  // Turns under the S angle carry the estimates' error: no S is told.
  EXPECT_TRUE(oneWrap(TwoBends{0.02, -0.3, 0.022}, 0.04, s_bend));
  // A slot's two posts: a clear S.
  EXPECT_FALSE(oneWrap(TwoBends{0.3, -0.3, 0.022}, 0.04, s_bend));
  // Two pegs farther apart than the chord, whatever their turns.
  EXPECT_FALSE(oneWrap(TwoBends{-0.3, -0.3, 0.06}, 0.04, s_bend));
}


TEST(ContactGeometry, PlanarCrossingOfTwoLines) {
  const V a(0.0, 0.0, 0.02), b(1.0, 1.0, 0.04);
  const auto x = planarCrossing(a, V(1.0, 0.0, 0.3), b, V(0.0, -2.0, 0.0));
  ASSERT_TRUE(x.has_value());
  EXPECT_TRUE(x->isApprox(V(1.0, 0.0, 0.03), 1e-12));  // z: the mean of the two origins'
  // Behind either origin too: lines, not rays.
  const auto behind = planarCrossing(a, V(-1.0, 0.0, 0.0), b, V(0.0, 1.0, 0.0));
  ASSERT_TRUE(behind.has_value());
  EXPECT_TRUE(behind->head<2>().isApprox(Eigen::Vector2d(1.0, 0.0), 1e-12));
  EXPECT_FALSE(planarCrossing(a, V(1.0, 1.0, 0.0), b, V(-2.0, -2.0, 0.0)).has_value());  // parallel
  EXPECT_FALSE(planarCrossing(a, V(0.0, 0.0, 1.0), b, V(1.0, 0.0, 0.0)).has_value());    // no planar direction
}

TEST(ContactGeometry, OppositeSidesOnlyBeyond120Degrees) {
  EXPECT_TRUE(oppositeSides(V(0.002, 0.0, 0.0), V(-0.003, 0.0, 0.0)));
  EXPECT_TRUE(oppositeSides(V(1.0, 0.0, 0.0), V(std::cos(2.2), std::sin(2.2), 0.0)));   // 126 deg
  EXPECT_FALSE(oppositeSides(V(1.0, 0.0, 0.0), V(std::cos(2.0), std::sin(2.0), 0.0)));  // 115 deg
  EXPECT_FALSE(oppositeSides(V(0.002, 0.0, 0.0), V(0.002, 0.001, 0.0)));
  EXPECT_FALSE(oppositeSides(V::Zero(), V(-1.0, 0.0, 0.0)));  // unknown diameter
}

}  // namespace
}  // namespace capstan::engine
