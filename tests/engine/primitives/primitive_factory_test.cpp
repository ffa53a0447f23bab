// The factory the console's buttons and the scripted sessions build A-E with:
// what it refuses (with the reason) and which point a target selects.
#include "engine/primitives/primitive_factory.h"

#include <gtest/gtest.h>

namespace capstan::engine {
namespace {

DloGraph graphWithPegAndFixture() {
  DloGraph g = DloGraph::betweenGrippers(ModelParams{}, Eigen::Vector3d(0.4, -0.15, 0.03), Eigen::Quaterniond::Identity(),
                                         Eigen::Vector3d(0.4, 0.15, 0.03), Eigen::Quaterniond::Identity());
  FeaturePoint peg;
  peg.cls = FeatureClass::kUnilateral;
  peg.p_B = Eigen::Vector3d(0.43, -0.05, 0.03);
  const int r = g.points().front().id, l = g.points().back().id;
  EXPECT_TRUE(g.insertBetween(r, l, peg));
  FeaturePoint fixture;
  fixture.cls = FeatureClass::kFullyConstrained;
  fixture.p_B = Eigen::Vector3d(0.4, 0.45, 0.03);
  g.append(fixture);
  return g;  // 0 G right, 1 U, 2 G left, 3 F
}

std::string refusal(char type, const std::map<std::string, double>& v, const DloGraph& g) {
  std::string why;
  const auto p = makePrimitive(type, v, g, 2.0, 6.0, &why);
  return p ? std::string("accepted") : why;
}

TEST(PrimitiveFactory, RefusesTargetsThatDoNotExistOrAreOfTheWrongClass) {
  const DloGraph g = graphWithPegAndFixture();
  EXPECT_NE(refusal('C', {{"target", 7}}, g).find("does not exist"), std::string::npos);
  EXPECT_NE(refusal('C', {{"target", -1}}, g).find("does not exist"), std::string::npos);
  EXPECT_NE(refusal('C', {{"target", 0}}, g).find("needs a contact"), std::string::npos);  // a gripper
  EXPECT_NE(refusal('D', {{"target", 1}}, g).find("needs a fixture"), std::string::npos);  // a peg
  EXPECT_EQ(refusal('C', {{"target", 1}}, g), "accepted");
  EXPECT_EQ(refusal('D', {{"target", 3}}, g), "accepted");
  EXPECT_EQ(refusal('E', {{"target", 1}}, g), "accepted");
}

TEST(PrimitiveFactory, RefusesForcesDistancesSpeedsAndAnglesOutOfRange) {
  const DloGraph g = graphWithPegAndFixture();
  EXPECT_NE(refusal('A', {{"tension_N", 50.0}}, g).find("above the safety limit"), std::string::npos);
  EXPECT_NE(refusal('A', {{"tension_N", 0.0}}, g).find("above 0"), std::string::npos);
  EXPECT_NE(refusal('A', {{"distance_m", 0.0}}, g).find("distance"), std::string::npos);
  EXPECT_NE(refusal('B', {{"distance_m", 2.0}}, g).find("distance"), std::string::npos);
  EXPECT_NE(refusal('A', {{"speed_m_s", 1.0}}, g).find("speed"), std::string::npos);
  EXPECT_NE(refusal('A', {{"direction0", 0.0}, {"direction1", 0.0}, {"direction2", 0.0}}, g).find("direction"),
            std::string::npos);
  EXPECT_NE(refusal('C', {{"angle_deg", 0.0}}, g).find("angle"), std::string::npos);
  EXPECT_NE(refusal('D', {{"angle_deg", 400.0}}, g).find("angle"), std::string::npos);
  EXPECT_NE(refusal('C', {{"speed_deg_s", 0.0}}, g).find("angular speed"), std::string::npos);
  EXPECT_EQ(refusal('A', {{"distance_m", 0.03}, {"speed_m_s", 0.02}}, g), "accepted");
}

}  // namespace
}  // namespace capstan::engine
