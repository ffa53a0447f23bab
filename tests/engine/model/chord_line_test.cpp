// The chord of a span from a gripper: its direction (half the span's weight
// added back) and where it passes the gripper (the bending moment in the
// fingers, from the wrist's torque), on hand-made spans.
#include "engine/model/tool_compensation.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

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
  for (const bool in_plane : {false, true}) {
    EXPECT_LT((chordLineOrigin(p, g, Eigen::Vector3d::Zero(), in_plane) - p).norm(), 1e-15);
    // A vertical pull has no span direction: the TCP.
    EXPECT_LT((chordLineOrigin(p, {0, 0, -2}, {0.001, 0.002, 0.003}, in_plane) - p).norm(), 1e-15);
  }
}

// A span whose chord passes 0.3 mm above the TCP (the fingers bend the DLO
// down as it leaves them): the moment balance gives tau = delta x g, and the
// line through the returned point along g meets the far end C again. Without
// in_plane a torque about the vertical does not move it.
TEST(ChordLineOrigin, TheFingersMomentMovesTheLineOntoTheFarEnd) {
  const Eigen::Vector3d p(0.4, -0.14, 0.03);
  const Eigen::Vector3d g = Eigen::Vector3d(0.03, 0.2, -0.002).normalized() * 2.0;  // along the chord, 2 N
  Eigen::Vector3d up = Eigen::Vector3d::UnitZ() - Eigen::Vector3d::UnitZ().dot(g.normalized()) * g.normalized();
  const Eigen::Vector3d delta = 0.0003 * up.normalized();  // perpendicular to g, in the vertical plane
  const Eigen::Vector3d c = p + delta + 0.2 * g.normalized();  // the far end, on the true chord
  const Eigen::Vector3d tau = delta.cross(g);
  ASSERT_GT(distanceToLine(c, p, g), 2.5e-4);  // through the TCP: 0.3 mm off
  for (const bool in_plane : {false, true}) {
    const Eigen::Vector3d o = chordLineOrigin(p, g, tau, in_plane);
    EXPECT_LT(distanceToLine(c, o, g), 1e-9);
  }
  const Eigen::Vector3d o = chordLineOrigin(p, g, tau, false);
  const Eigen::Vector3d o_z = chordLineOrigin(p, g, tau + Eigen::Vector3d(0, 0, 2.5e-3), false);
  EXPECT_LT((o_z - o).norm(), 1e-12);
}

// The fingers bend the DLO in the board's plane too: a span clamped along
// the gripper line leaves it turned, and its straight part passes 0.6 mm
// beside the TCP, horizontally. With in_plane the wrist's torque about the
// vertical puts the line on the far end; without, it stays 0.6 mm off. A
// twist about the span (torque along g) moves neither.
TEST(ChordLineOrigin, InPlaneTheFingersMomentAboutTheVerticalMovesTheLineOntoTheFarEnd) {
  const Eigen::Vector3d p(0.4, 0.14, 0.03);
  const Eigen::Vector3d g = Eigen::Vector3d(0.05, -0.2, -0.001).normalized() * 1.8;
  const Eigen::Vector3d side = Eigen::Vector3d(-g.y(), g.x(), 0.0).normalized();  // horizontal, across the span
  for (const double offset : {0.0006, -0.0006}) {
    const Eigen::Vector3d delta = offset * side;
    const Eigen::Vector3d c = p + delta + 0.25 * g.normalized();
    const Eigen::Vector3d tau = delta.cross(g) + 0.004 * g.normalized();  // the line's moment, and a twist
    ASSERT_GT(std::abs(tau.z()), 1e-3);
    EXPECT_LT(distanceToLine(c, chordLineOrigin(p, g, tau, true), g), 1e-9) << offset;
    EXPECT_NEAR(distanceToLine(c, chordLineOrigin(p, g, tau, false), g), 0.0006, 1e-6) << offset;
  }
}

// One half of a symmetric elastica over a point contact at the origin,
// integrated from the contact: tangent along +x there, the far end pulled
// with tension T along e = (cos phi, sin phi). EI theta'' = -T sin(phi -
// theta) (the moment balance of a rod carrying the constant force T e), with
// theta'(0) from the shift's own moment. Returns the far end after 12
// lengths sqrt(EI / T) and the tangent angle there.
struct Tail {
  Eigen::Vector3d end;
  double theta;
};
Tail integrateTail(double EI, double T, double phi, double kappa0) {
  const double lambda = std::sqrt(EI / T);
  const int n = 20000;
  const double h = 12.0 * lambda / n;
  double th = 0.0, k = kappa0, x = 0.0, y = 0.0;
  auto dk = [&](double t) { return -T / EI * std::sin(phi - t); };
  for (int i = 0; i < n; ++i) {
    // RK4 on (x, y, theta, kappa).
    const double t1 = th, k1 = k;
    const double t2 = th + 0.5 * h * k1, k2 = k + 0.5 * h * dk(t1);
    const double t3 = th + 0.5 * h * k2, k3 = k + 0.5 * h * dk(t2);
    const double t4 = th + h * k3, k4 = k + h * dk(t3);
    x += h / 6.0 * (std::cos(t1) + 2 * std::cos(t2) + 2 * std::cos(t3) + std::cos(t4));
    y += h / 6.0 * (std::sin(t1) + 2 * std::sin(t2) + 2 * std::sin(t3) + std::sin(t4));
    th += h / 6.0 * (k1 + 2 * k2 + 2 * k3 + k4);
    k += h / 6.0 * (dk(t1) + 2 * dk(t2) + 2 * dk(t3) + dk(t4));
  }
  return {Eigen::Vector3d(x, y, 0.0), th};
}

TEST(ElasticaLineShift, WithoutStiffnessOrBendThereIsNone) {
  const Eigen::Vector3d f(-1.9, -0.3, 0.0), straight(1.9, 0.0, 0.0);
  EXPECT_EQ(elasticaLineShift(0.0, f, -f), Eigen::Vector3d::Zero());
  EXPECT_EQ(elasticaLineShift(0.0, f, Eigen::Vector3d(1.9, -0.3, 0.0)), Eigen::Vector3d::Zero());
  EXPECT_LT(elasticaLineShift(2e-5, straight, -straight).norm(), 1e-12);
  EXPECT_EQ(elasticaLineShift(2e-5, f, Eigen::Vector3d(0.05, 0.0, 0.0)), Eigen::Vector3d::Zero());  // slack
}

// The integrated tail straightens along e (the shift's moment is the
// separatrix's), and the line through its straight part, moved by the
// shift, passes through the contact; unmoved it misses by 0.23 to 2.3 mm.
TEST(ElasticaLineShift, MovesTheStraightPartsLineOntoTheContact) {
  const double EI = 2e-5;  // the rope of configurations 1 to 3
  for (double T : {1.0, 2.0, 3.0}) {
    for (double phi_deg : {5.0, 15.0, 30.0}) {
      SCOPED_TRACE("T " + std::to_string(T) + " N, phi " + std::to_string(phi_deg) + " deg");
      const double phi = phi_deg * std::numbers::pi / 180.0;
      const Eigen::Vector3d e(std::cos(phi), std::sin(phi), 0.0), e_mirror(-std::cos(phi), std::sin(phi), 0.0);
      // The pulls on the grippers point back along each span, at the contact.
      const Eigen::Vector3d shift = elasticaLineShift(EI, -T * e, -T * e_mirror);
      const Tail tail = integrateTail(EI, T, phi, shift.norm() * T / EI);
      EXPECT_NEAR(tail.theta, phi, 1e-4);
      ASSERT_GT(distanceToLine(Eigen::Vector3d::Zero(), tail.end, e), 1e-4);
      EXPECT_LT(distanceToLine(Eigen::Vector3d::Zero(), tail.end + shift, e), 2e-6);
    }
  }
}

TEST(FingerBendShift, WithoutStiffnessPullOrBendThereIsNone) {
  const Eigen::Vector3d a = Eigen::Vector3d::UnitX();
  EXPECT_EQ(fingerBendShift(0.0, Eigen::Vector3d(1.5, -1.0, 0.0), a), Eigen::Vector3d::Zero());
  EXPECT_EQ(fingerBendShift(1e-4, Eigen::Vector3d(0.05, -0.05, 0.0), a), Eigen::Vector3d::Zero());  // slack
  EXPECT_LT(fingerBendShift(1e-4, Eigen::Vector3d(2.0, 0.0, 0.0), a).norm(), 1e-12);  // along the fingers
}

// A DLO clamped in the fingers along a = +x (the TCP at the origin) and
// pulled with T along e at psi to them: integrated from the fingers with
// the shift's moment as its curvature there, the tail straightens along e,
// and its straight part's line passes through the TCP moved by the shift;
// through the TCP itself (stops 29 to 48's fixture line) it misses by
// 0.45 to 11.5 mm. The same in any orientation (the frame turned).
TEST(FingerBendShift, PutsTheLineOnTheStraightPartOfTheClampedDlo) {
  const Eigen::Matrix3d R =
      (Eigen::AngleAxisd(0.7, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-0.4, Eigen::Vector3d::UnitX()))
          .toRotationMatrix();
  for (double EI : {2e-5, 1e-4}) {
    for (double T : {1.0, 3.0}) {
      for (double psi_deg : {10.0, 35.0, 70.0}) {
        SCOPED_TRACE("EI " + std::to_string(EI) + ", T " + std::to_string(T) + " N, psi " + std::to_string(psi_deg));
        const double psi = psi_deg * std::numbers::pi / 180.0;
        const Eigen::Vector3d e(std::cos(psi), std::sin(psi), 0.0);
        const Eigen::Vector3d shift = fingerBendShift(EI, T * e, Eigen::Vector3d::UnitX());
        EXPECT_NEAR(shift.norm(), 2.0 * std::sqrt(EI / T) * std::sin(0.5 * psi), 1e-12);
        const Tail tail = integrateTail(EI, T, psi, shift.norm() * T / EI);
        EXPECT_NEAR(tail.theta, psi, 1e-4);
        ASSERT_GT(distanceToLine(Eigen::Vector3d::Zero(), tail.end, e), 0.4e-3);
        EXPECT_LT(distanceToLine(shift, tail.end, e), 2e-6);
        EXPECT_LT((fingerBendShift(EI, R * (T * e), R * Eigen::Vector3d::UnitX()) - R * shift).norm(), 1e-12);
      }
    }
  }
}

// The fixture branch's part of it: a pull in the vertical plane of the
// fingers' axis gets the whole shift (the axis level or tilted), a turn in
// the board's plane none, and the part is continuous as the pull swings
// about the vertical through square to the axis (the axis projected onto
// the pull's plane flipped there); a vertical pull none.
TEST(FingerBendShift, ItsVerticalPartIsTheBendInThePullsVerticalPlane) {
  const double EI = 1e-4;
  const Eigen::Vector3d a = Eigen::Vector3d::UnitY();
  const Eigen::Vector3d down(0.0, 1.6, -1.2), aside(1.2, 1.6, 0.0);
  EXPECT_LT((verticalFingerBendShift(EI, down, a) - fingerBendShift(EI, down, a)).norm(), 1e-15);
  const Eigen::Vector3d tilted(0.0, std::cos(0.2), std::sin(0.2));  // the fingers 11 deg up, the pull level
  EXPECT_GT(fingerBendShift(EI, Eigen::Vector3d(0.0, 2.0, 0.0), tilted).norm(), 1e-3);
  EXPECT_LT((verticalFingerBendShift(EI, Eigen::Vector3d(0.0, 2.0, 0.0), tilted) -
             fingerBendShift(EI, Eigen::Vector3d(0.0, 2.0, 0.0), tilted)).norm(), 1e-15);
  EXPECT_GT(fingerBendShift(EI, aside, a).norm(), 1e-3);
  EXPECT_LT(verticalFingerBendShift(EI, aside, a).norm(), 1e-15);
  for (double eps : {1e-3, 1e-6}) {
    const Eigen::Vector3d before(2.0, -eps, -1.0), after(2.0, eps, -1.0);
    EXPECT_LT((verticalFingerBendShift(EI, before, a) - verticalFingerBendShift(EI, after, a)).norm(), 1e-5) << eps;
  }
  EXPECT_EQ(verticalFingerBendShift(EI, Eigen::Vector3d(0.0, 0.0, -2.0), a), Eigen::Vector3d::Zero());
}

}  // namespace
}  // namespace capstan::engine
