#include "engine/model/dlo_graph.h"
#include "engine/record/graph_writer.h"
#include "engine/model/frames.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <random>

namespace capstan::engine {
namespace {

const Eigen::Quaterniond kI = Eigen::Quaterniond::Identity();
const Eigen::Vector3d kG(0.0, 0.0, -9.81);

FeaturePoint contact(FeatureClass c, const Eigen::Vector3d& p) {
  FeaturePoint f;
  f.cls = c;
  f.p_B = p;
  return f;
}

// Edges must join consecutive linked points in order, one fewer than them.
void expectEdgesConsistent(const DloGraph& g) {
  const auto path = g.pathIndices();
  ASSERT_EQ(g.edges().size() + 1, path.size());
  for (size_t k = 0; k < g.edges().size(); ++k) {
    EXPECT_EQ(g.edges()[k].from_id, g.points()[path[k]].id);
    EXPECT_EQ(g.edges()[k].to_id, g.points()[path[k + 1]].id);
  }
}

TEST(DloGraph, InsertBetweenNeighboursReindexesAndKeepsEdgesConsistent) {
  ModelParams mp;
  auto g = DloGraph::betweenGrippers(mp, {0, -0.15, 0.1}, kI, {0, 0.15, 0.1}, kI);
  const int r = g.points()[0].id, l = g.points()[1].id;
  expectEdgesConsistent(g);
  const auto a = g.insertBetween(r, l, contact(FeatureClass::kUnilateral, {0.05, -0.05, 0.05}));
  ASSERT_TRUE(a);
  const auto b = g.insertBetween(*a, l, contact(FeatureClass::kUnilateral, {0.05, 0.05, 0.05}));
  ASSERT_TRUE(b);
  ASSERT_EQ(g.points().size(), 4u);
  EXPECT_EQ(g.indexOf(r), 0);
  EXPECT_EQ(g.indexOf(*a), 1);
  EXPECT_EQ(g.indexOf(*b), 2);
  EXPECT_EQ(g.indexOf(l), 3);
  expectEdgesConsistent(g);
  // Not neighbours, or unknown ids: refused, graph unchanged.
  EXPECT_FALSE(g.insertBetween(r, l, contact(FeatureClass::kUnilateral, {})));
  EXPECT_FALSE(g.insertBetween(r, 99, contact(FeatureClass::kUnilateral, {})));
  EXPECT_EQ(g.points().size(), 4u);
  // Masses are shared equally over the path.
  for (const auto& p : g.points()) EXPECT_NEAR(p.mass_kg, g.points()[0].mass_kg, 1e-15);
  ASSERT_TRUE(g.remove(*a));
  EXPECT_EQ(g.indexOf(*b), 1);
  expectEdgesConsistent(g);
}

TEST(DloGraph, InsertAlongOrdersContactsByTheirProjectionBetweenTheEnds) {
  ModelParams mp;
  const Eigen::Vector3d p_R(0, -0.15, 0.1), p_L(0, 0.15, 0.1);
  auto g = DloGraph::betweenGrippers(mp, p_R, kI, p_L, kI);
  const Eigen::Vector3d u = (p_L - p_R).normalized();
  const auto mid = g.insertAlong(p_R, u, contact(FeatureClass::kUnilateral, {0.05, 0.0, 0.05}));
  const auto right = g.insertAlong(p_R, u, contact(FeatureClass::kUnilateral, {0.05, -0.08, 0.05}));
  const auto left = g.insertAlong(p_R, u, contact(FeatureClass::kUnilateral, {0.05, 0.08, 0.05}));
  // Past the left gripper's projection: still before the left gripper.
  const auto beyond = g.insertAlong(p_R, u, contact(FeatureClass::kUnilateral, {0.05, 0.30, 0.05}));
  ASSERT_TRUE(mid && right && left && beyond);
  EXPECT_EQ(g.indexOf(*right), 1);
  EXPECT_EQ(g.indexOf(*mid), 2);
  EXPECT_EQ(g.indexOf(*left), 3);
  EXPECT_EQ(g.indexOf(*beyond), 4);
  EXPECT_EQ(g.indexOf(g.points().back().id), 5);
  EXPECT_EQ(g.points().back().cls, FeatureClass::kGripper);
  expectEdgesConsistent(g);
}

TEST(DloGraph, BilateralLinkingRule) {
  auto g = DloGraph::betweenGrippers({}, {0, -0.15, 0.1}, kI, {0, 0.15, 0.1}, kI);
  int lower = g.points()[0].id;
  const int l = g.points()[1].id;
  std::vector<int> ids;
  for (int j = 1; j <= 4; ++j) {
    FeaturePoint b = contact(FeatureClass::kBilateral, {0.05 * (j > 2), 0.01 * j, 0.05});
    b.bilateral_index = j;
    b.constraint_id = 7;
    lower = *g.insertBetween(lower, l, b);
    ids.push_back(lower);
  }
  // Estimating v^2 with v^1 before it and w = 0: only v^2 is linked.
  g.linkBilateral(ids[1], ids[0]);
  EXPECT_FALSE(g.find(ids[0])->linked);
  EXPECT_TRUE(g.find(ids[1])->linked);
  EXPECT_FALSE(g.find(ids[2])->linked);
  EXPECT_EQ(g.edges().size(), 2u);
  expectEdgesConsistent(g);
  // Geometry: t = |p1 - p2|, w = |p1 - p3|; then the rule links the previous point too.
  g.updateBilateralGeometry(7);
  EXPECT_NEAR(g.find(ids[0])->thickness_m, 0.01, 1e-12);
  EXPECT_NEAR(g.find(ids[0])->width_m, (g.find(ids[0])->p_B - g.find(ids[2])->p_B).norm(), 1e-12);
  g.linkBilateral(ids[3], ids[2]);
  EXPECT_TRUE(g.find(ids[3])->linked);
  EXPECT_TRUE(g.find(ids[2])->linked);
  EXPECT_FALSE(g.find(ids[1])->linked);
  EXPECT_EQ(g.edges().size(), 3u);
  expectEdgesConsistent(g);
  for (int id : ids) {
    EXPECT_TRUE(isRightHandedOrthonormal(g.find(id)->Q_B.toRotationMatrix(), 1e-9));
  }
}

// Eq. (1) with two grippers: u_0 f_0 = f_R - g m_0, f_R hand-computed.
TEST(DloGraph, TensionBetweenTwoGrippersMatchesHandComputation) {
  ModelParams mp;
  mp.mass_per_length_kg_per_m = 0.02;
  auto g = DloGraph::betweenGrippers(mp, {0, 0, 0}, kI, {0.3, 0, 0}, kI);
  const double m = 0.02 * 0.3 / 2.0;  // 3 g each
  const Eigen::Vector3d f_R = Eigen::Vector3d(2.0, 0, 0) + kG * m;
  const Eigen::Vector3d f_L = Eigen::Vector3d(-2.0, 0, 0) + kG * m;
  g.update(f_R, f_L);
  ASSERT_EQ(g.edges().size(), 1u);
  EXPECT_NEAR(g.points()[0].mass_kg, m, 1e-15);
  EXPECT_NEAR(g.edges()[0].tension_N, 2.0, 1e-12);
  EXPECT_LT((g.tensionVector(0) - Eigen::Vector3d(2.0, 0, 0)).norm(), 1e-12);
  EXPECT_NEAR(g.edges()[0].length_m, 0.3, 1e-15);
  // Shallow-cable sag rho g d^2 / (8 f).
  EXPECT_NEAR(g.edges()[0].sag_m, 0.02 * 9.81 * 0.09 / 16.0, 1e-12);
  EXPECT_FALSE(g.edges()[0].increase_tension);
  EXPECT_NEAR(g.capstanRatio(), 1.0, 1e-12);
  // A slack span sags above s_bar: the model asks for more tension.
  g.update(Eigen::Vector3d(0.05, 0, 0) + kG * m, Eigen::Vector3d(-0.05, 0, 0) + kG * m);
  EXPECT_TRUE(g.edges()[0].increase_tension);
  EXPECT_TRUE(g.increaseTension());
}

// A point inserted between the grippers splits the edge: both halves keep
// its tension until the next update (a log row at that tick reads 2 N, not 0).
TEST(DloGraph, ASplitEdgeKeepsItsTensionUntilTheNextUpdate) {
  ModelParams mp;
  mp.mass_per_length_kg_per_m = 0.02;
  auto g = DloGraph::betweenGrippers(mp, {0, 0, 0}, kI, {0.3, 0, 0}, kI);
  const double m = 0.02 * 0.3 / 2.0;
  g.update(Eigen::Vector3d(2.0, 0, 0) + kG * m, Eigen::Vector3d(-2.0, 0, 0) + kG * m);
  ASSERT_NEAR(g.edges()[0].tension_N, 2.0, 1e-12);
  ASSERT_TRUE(g.insertBetween(g.points()[0].id, g.points()[1].id,
                              contact(FeatureClass::kUnilateral, {0.15, 0.01, 0})));
  ASSERT_EQ(g.edges().size(), 2u);
  for (const auto& e : g.edges()) EXPECT_NEAR(e.tension_N, 2.0, 1e-12);
  EXPECT_NEAR(g.tensionVector(1).norm(), 2.0, 1e-12);
}

// A fixture beyond the left gripper (Fig. 3a), a hanging part before the
// right one: both sensors give the fixture span, f_{i-1} = f_L - f_R.
TEST(DloGraph, TwoSensorsGiveTheFixtureSpanAndCompensateTheHangingPart) {
  ModelParams mp;
  auto g = DloGraph::betweenGrippers(mp, {0, 0, 0}, kI, {0.2, 0, 0}, kI);
  FeaturePoint fix = contact(FeatureClass::kFullyConstrained, {0.2, 0.3, 0});
  g.append(fix);
  g.find(g.points()[0].id)->hanging_mass_kg = 0.01;
  g.update(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());  // recompute masses
  const double m = g.points()[0].mass_kg;
  ASSERT_NEAR(m, 0.02 * 0.5 / 3.0, 1e-12);
  const Eigen::Vector3d u0(1, 0, 0), u1(0, 1, 0);
  const Eigen::Vector3d f_R = 2.0 * u0 + kG * (m + 0.01);
  const Eigen::Vector3d f_L = -2.0 * u0 + 3.0 * u1 + kG * m;
  g.update(f_R, f_L);
  ASSERT_EQ(g.edges().size(), 2u);
  EXPECT_NEAR(g.edges()[0].tension_N, 2.0, 1e-12);
  EXPECT_NEAR(g.edges()[1].tension_N, 3.0, 1e-12);
  EXPECT_LT((g.tensionVector(1) - 3.0 * u1).norm(), 1e-12);
}

TEST(DloGraph, CapstanRatioAcrossAPeg) {
  ModelParams mp;
  mp.friction_mu = 0.1;
  auto g = DloGraph::betweenGrippers(mp, {0, -0.15, 0.1}, kI, {0, 0.15, 0.1}, kI);
  ASSERT_TRUE(g.insertBetween(g.points()[0].id, g.points()[1].id,
                              contact(FeatureClass::kUnilateral, {0.1, 0, 0.1})));
  g.update(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  const double m = g.points()[0].mass_kg;
  const Eigen::Vector3d u0 = (Eigen::Vector3d(0.1, 0.15, 0)).normalized();
  const Eigen::Vector3d u1 = (Eigen::Vector3d(-0.1, 0.15, 0)).normalized();
  g.update(2.0 * u0 + kG * m, -2.2 * u1 + kG * m);
  EXPECT_NEAR(g.edges()[0].tension_N, 2.0, 1e-12);
  EXPECT_NEAR(g.edges()[1].tension_N, 2.2, 1e-12);
  EXPECT_NEAR(g.capstanRatio(), 1.1, 1e-12);
  EXPECT_NEAR(g.impliedWrapAngle_rad(), std::log(1.1) / 0.1, 1e-9);
}

TEST(DloGraph, ElasticityIsTheSlopeOfTensionOverLength) {
  ModelParams mp;
  auto g = DloGraph::betweenGrippers(mp, {0, 0, 0}, kI, {0.3, 0, 0}, kI);
  const double k = 400.0, d0 = 0.295;
  for (int i = 0; i < 400; ++i) {
    const double d = 0.3 + 0.002 * std::sin(0.05 * i);
    g.setGripperPose(Arm::kLeft, {d, 0, 0}, kI);
    g.update(Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
    const double m = g.points()[0].mass_kg;
    const double f = k * (d - d0);
    g.update(Eigen::Vector3d(f, 0, 0) + kG * m, Eigen::Vector3d(-f, 0, 0) + kG * m);
  }
  EXPECT_NEAR(g.edges()[0].elasticity_N_per_m, k, 1.0);
}

TEST(Frames, EveryFrameIsRightHandedAndOrthonormal) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d chi(u(rng), u(rng), u(rng));
    const auto q = frameFromConstrainedDirection(chi);
    ASSERT_TRUE(q);
    const Eigen::Matrix3d R = q->toRotationMatrix();
    EXPECT_TRUE(isRightHandedOrthonormal(R, 1e-9));
    EXPECT_LT((R.col(2) - Eigen::Vector3d::UnitZ()).norm(), 1e-9);  // z = z_B
    EXPECT_GT(R.col(0).dot(chi), 0.0);                              // x along chi
    EXPECT_NEAR(R.col(0).z(), 0.0, 1e-12);
  }
  EXPECT_FALSE(frameFromConstrainedDirection(Eigen::Vector3d::UnitZ()));
  EXPECT_FALSE(frameFromConstrainedDirection(Eigen::Vector3d::Zero()));
}

TEST(Frames, UnilateralChiRules) {
  const auto chi = unilateralChiBetweenGrippers({0.01, 0, 0}, {0.01, 0.0, -0.01});
  ASSERT_TRUE(chi);
  EXPECT_LT((*chi - Eigen::Vector3d(2, 0, -1).normalized()).norm(), 1e-12);
  const auto next = unilateralChiFromNeighbour(Eigen::Vector3d::UnitX(), {0, 0.5, 0});
  ASSERT_TRUE(next);
  EXPECT_LT((*next - Eigen::Vector3d(1, 1, 0).normalized()).norm(), 1e-12);
  EXPECT_FALSE(unilateralChiBetweenGrippers({1, 0, 0}, {-1, 0, 0}));
  EXPECT_FALSE(unilateralChiFromNeighbour(Eigen::Vector3d::UnitX(), Eigen::Vector3d::Zero()));
}

TEST(DloGraph, SerialisesToYamlAndJson) {
  auto g = DloGraph::betweenGrippers({}, {0, -0.15, 0.1}, kI, {0, 0.15, 0.1}, kI);
  ASSERT_TRUE(g.insertBetween(g.points()[0].id, g.points()[1].id,
                              contact(FeatureClass::kUnilateral, {0.1, 0, 0.1})));
  g.update(Eigen::Vector3d(0.1, 1, 0), Eigen::Vector3d(0.1, -1, 0));
  for (const std::string& text : {engine::graphYamlString(g), engine::graphJsonString(g)}) {
    const YAML::Node n = YAML::Load(text);  // JSON is read by the YAML parser too
    ASSERT_EQ(n["points"].size(), 3u);
    EXPECT_EQ(n["points"][1]["class"].as<std::string>(), "U");
    EXPECT_NEAR(n["points"][1]["p_m"][0].as<double>(), 0.1, 1e-9);
    EXPECT_EQ(n["edges"].size(), 2u);
    EXPECT_EQ(n["points"][0]["arm"].as<std::string>(), "right");
  }
  EXPECT_EQ(engine::graphJsonString(g).front(), '{');
}

}  // namespace
}  // namespace capstan::engine
