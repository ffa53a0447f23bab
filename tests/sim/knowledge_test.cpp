// What the engine is told of a simulated cell: the operator's knowledge
// differs from the world by the scenario's stated errors; perfect is the world.
#include "sim/engine_setup.h"

#include "engine/config/params.h"
#include "engine/io/config_error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

namespace capstan::sim {
namespace {

TEST(Knowledge, TheOperatorsDiffersFromTheWorldWithinTheStatedErrors) {
  const Scenario sc = loadScenario(scenarioPath("config1"));
  const KnowledgeSpec& e = sc.knowledge;
  int differ = 0;
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const engine::CellKnowledge k = operatorKnowledge(sc, seed, Knowledge::kOperator);
    for (const engine::ToolParams* t : {&k.tool_right, &k.tool_left}) {
      const Eigen::Vector3d df = t->force_bias_N - sc.sensor.force_bias_N;
      const Eigen::Vector3d dt = t->torque_bias_Nm - sc.sensor.torque_bias_Nm;
      EXPECT_LE(df.cwiseAbs().maxCoeff(), e.force_bias_residual_N + 1e-12);
      EXPECT_LE(dt.cwiseAbs().maxCoeff(), e.torque_bias_residual_Nm + 1e-12);
      EXPECT_LE(std::abs(t->mass_kg / sc.sensor.tool_mass_kg - 1.0), e.tool_mass_rel + 1e-12);
      EXPECT_LE((t->com_S_m - sc.sensor.tool_com_S_m).cwiseAbs().maxCoeff(), e.tool_com_m + 1e-12);
      differ += df.norm() > 1e-6 ? 1 : 0;
    }
    const double rho = k.mass_per_length_kg_per_m / sc.cable.mass_per_length_kg_per_m;
    EXPECT_GE(rho, 1.0 / e.mass_per_length_factor - 1e-12);
    EXPECT_LE(rho, e.mass_per_length_factor + 1e-12);
    const double ei = k.bending_stiffness_Nm2 / sc.cable.bending_stiffness_Nm2;
    EXPECT_GE(ei, 1.0 / e.bending_stiffness_factor - 1e-12);
    EXPECT_LE(ei, e.bending_stiffness_factor + 1e-12);
    EXPECT_LE(std::abs(k.axial_stiffness_N / sc.cable.axial_stiffness_N - 1.0), e.axial_stiffness_rel + 1e-12);
    EXPECT_DOUBLE_EQ(k.friction_mu, e.friction_guess);
    EXPECT_LE(std::abs(k.between_grippers_m - (sc.grasp_left_s_m - sc.grasp_right_s_m)), e.length_m + 1e-12);
  }
  EXPECT_EQ(differ, 40) << "every draw is off the world";
}

TEST(Knowledge, TheSameSeedDrawsTheSameAndAnotherSeedAnother) {
  const Scenario sc = loadScenario(scenarioPath("config2"));
  const auto a = operatorKnowledge(sc, 7, Knowledge::kOperator);
  const auto b = operatorKnowledge(sc, 7, Knowledge::kOperator);
  const auto c = operatorKnowledge(sc, 8, Knowledge::kOperator);
  EXPECT_EQ(a.tool_right.force_bias_N, b.tool_right.force_bias_N);
  EXPECT_EQ(a.mass_per_length_kg_per_m, b.mass_per_length_kg_per_m);
  EXPECT_NE(a.tool_right.force_bias_N, c.tool_right.force_bias_N);
}

TEST(Knowledge, PerfectKnowledgeIsTheWorld) {
  const Scenario sc = loadScenario(scenarioPath("config4"));  // a fixture holds the end
  const auto k = operatorKnowledge(sc, 3, Knowledge::kPerfect);
  EXPECT_EQ(k.tool_right.force_bias_N, sc.sensor.force_bias_N);
  EXPECT_EQ(k.tool_left.torque_bias_Nm, sc.sensor.torque_bias_Nm);
  EXPECT_EQ(k.tool_left.mass_kg, sc.sensor.tool_mass_kg);
  EXPECT_EQ(k.tool_left.com_S_m, sc.sensor.tool_com_S_m);
  EXPECT_EQ(k.mass_per_length_kg_per_m, sc.cable.mass_per_length_kg_per_m);
  EXPECT_EQ(k.bending_stiffness_Nm2, sc.cable.bending_stiffness_Nm2);
  EXPECT_EQ(k.axial_stiffness_N, sc.cable.axial_stiffness_N);
  EXPECT_EQ(k.friction_mu, sc.cable.friction_mu);
  EXPECT_EQ(k.hanging_left_m, 0.0) << "perfect knowledge knows the fixture";
  // The operator measures the cable beyond the grasp, fixture or not.
  const auto op = operatorKnowledge(sc, 3, Knowledge::kOperator);
  EXPECT_GT(op.hanging_left_m, 0.2);
}

TEST(Knowledge, TheCableBetweenTheGraspsIsTheOneTheSimulatedGrippersHold) {
  // A generated cell's grasps fall between the chain's nodes; the simulated
  // grippers hold the nearest node, and that is the length an operator measures.
  Scenario sc = loadScenario(scenarioPath("config1"));
  sc.cable.length_m = 0.54;
  sc.cable.segment_length_m = 0.025;  // 22 segments of 24.5 mm
  sc.grasp_right_s_m = 0.0958;        // node 4: 98.2 mm
  sc.grasp_left_s_m = 0.4624;         // node 19: 466.4 mm
  const CableChain chain = cableChain(sc.cable);
  ASSERT_EQ(chain.segments, 22);
  EXPECT_EQ(chain.node(sc.grasp_right_s_m), 4);
  EXPECT_EQ(chain.node(sc.grasp_left_s_m), 19);
  const GraspArcs g = simulatedGrasps(sc);
  EXPECT_NEAR(g.right_s_m, 4 * 0.54 / 22, 1e-12);
  EXPECT_NEAR(g.left_s_m, 19 * 0.54 / 22, 1e-12);
  const auto perfect = operatorKnowledge(sc, 1, Knowledge::kPerfect);
  EXPECT_NEAR(perfect.between_grippers_m, 15 * 0.54 / 22, 1e-12);  // 368.2 mm, not the scenario's 366.6
  EXPECT_NEAR(perfect.hanging_right_m, g.right_s_m, 1e-12);
  EXPECT_NEAR(perfect.hanging_left_m, 0.54 - g.left_s_m, 1e-12);
  for (unsigned seed = 1; seed <= 10; ++seed) {
    const auto op = operatorKnowledge(sc, seed, Knowledge::kOperator);
    EXPECT_LE(std::abs(op.between_grippers_m - perfect.between_grippers_m), sc.knowledge.length_m + 1e-12);
  }
  // The paper's configurations grasp at nodes: told what the scenario says.
  const Scenario c2 = loadScenario(scenarioPath("config2"));
  EXPECT_NEAR(operatorKnowledge(c2, 1, Knowledge::kPerfect).between_grippers_m,
              c2.grasp_left_s_m - c2.grasp_right_s_m, 1e-12);
}

TEST(Knowledge, AKnowledgeSectionWithABadValueNamesTheField) {
  std::string text = "knowledge:\n  force_bias_residual_N: -1\n";
  try {
    // A whole scenario with the bad section appended.
    std::ifstream in(scenarioPath("config1"));
    std::stringstream ss;
    ss << in.rdbuf();
    parseScenario(ss.str() + text, "bad.yaml");
    FAIL() << "accepted a negative residual";
  } catch (const engine::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("force_bias_residual_N"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("bad.yaml"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace capstan::sim
