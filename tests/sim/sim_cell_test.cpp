// The simulated cell, per configuration: a scripted motion pulls the cable
// taut around its obstacles and holds it for 10 s of simulated time while a
// tension loop (on the simulator's true cable force, the "force the script
// applies") keeps f_d on each gripper's span. The wrist sensors, compensated
// for tool weight and bias and put through eq. (1), must read that force.
#include "engine/control/robot_model.h"
#include "engine/model/dlo_graph.h"
#include "engine/model/tool_compensation.h"
#include "sim/scenario.h"
#include "sim/sim_backend.h"
#include "sim/taut_script.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>

namespace capstan::sim {
namespace {

using engine::Arm;


const engine::RobotModel& robot() {
  static const engine::RobotModel r = engine::RobotModel::loadUrdf(engine::RobotModel::defaultUrdfPath());
  return r;
}

double angleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(a.normalized().dot(b.normalized()), -1.0, 1.0)) * 180.0 / std::numbers::pi;
}

class SimCellScenario : public ::testing::TestWithParam<std::string> {};

TEST_P(SimCellScenario, HoldsTheCableTautAroundItsObstacles) {
  const std::string config = GetParam();
  const Scenario sc = loadScenario(scenarioPath(config));
  SimBackend backend(sc, robot());
  const double dt = 1.0 / sc.sim.control_hz;
  const double f_d = sc.desired_tension_N;
  const TautScript script(backend);
  const ObstacleSpec* fixture = nullptr;
  for (const auto& o : sc.obstacles) {
    if (o.type == ObstacleSpec::Type::kFixture) fixture = &o;
  }

  engine::ToolParams tool;
  tool.mass_kg = sc.sensor.tool_mass_kg;
  tool.com_S_m = sc.sensor.tool_com_S_m;
  tool.force_bias_N = sc.sensor.force_bias_N;
  tool.torque_bias_Nm = sc.sensor.torque_bias_Nm;

  Eigen::Vector3d f_mean[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  double edge_first = 0.0, edge_last = 0.0, dir_err[2] = {0, 0};
  int samples = 0, dir_samples[2] = {0, 0};
  double worst_gap = 0.0, worst_stretch = 0.0;
  const int ticks = static_cast<int>(16.0 / dt);
  for (int k = 0; k < ticks; ++k) {
    const double t = k * dt;
    const engine::Measurement m = backend.read();
    ASSERT_EQ(m.status, engine::BackendStatus::kOk) << m.status_text << " at t=" << t;
    ASSERT_FALSE(backend.cell().diverged()) << "t=" << t;
    worst_gap = std::max(worst_gap, m.truth.max_segment_gap_m);
    worst_stretch = std::max(worst_stretch, m.truth.max_stretch);
    ASSERT_FALSE(backend.cell().cablePenetratesObstacle()) << "the cable passed through a post at t=" << t;

    backend.write(script.command(m));
    if (std::getenv("CAPSTAN_TEST_TRACE") && (k % 50 == 0 || t > 9.2)) {
      std::printf("t=%5.2f span R %.3f L %.3f  R [%.3f %.3f %.3f] L [%.3f %.3f %.3f] gap %.2f mm\n", t,
                  backend.cell().linkTension_N(script.spanLink_s(0)), backend.cell().linkTension_N(script.spanLink_s(1)),
                  m.right.X_BT.translation().x(), m.right.X_BT.translation().y(), m.right.X_BT.translation().z(),
                  m.left.X_BT.translation().x(), m.left.X_BT.translation().y(), m.left.X_BT.translation().z(),
                  m.truth.max_segment_gap_m * 1e3);
    }

    if (t < TautScript::kSettleTime_s) continue;  // settle, then measure over the last 5 s
    // eq. (1) from the wrists through the graph, with the true contacts in it.
    const auto cw_R = engine::compensateTool(m.right.wrench_S, m.right.X_BS, m.right.X_BT.translation(), tool);
    const auto cw_L = engine::compensateTool(m.left.wrench_S, m.left.X_BS, m.left.X_BT.translation(), tool);
    engine::ModelParams mp;
    mp.mass_per_length_kg_per_m = sc.cable.mass_per_length_kg_per_m;
    auto graph = engine::DloGraph::betweenGrippers(mp, m.right.X_BT.translation(), Eigen::Quaterniond::Identity(),
                                                   m.left.X_BT.translation(), Eigen::Quaterniond::Identity());
    // Contacts between the grippers, in their order along the cable.
    std::vector<std::pair<int, Eigen::Vector3d>> between;
    for (const auto& c : m.truth.contacts) {
      if (!c.in_contact || c.cls == engine::FeatureClass::kFullyConstrained) continue;
      int nearest = 0;
      for (size_t i = 0; i < m.truth.cable_B.size(); ++i) {
        if ((m.truth.cable_B[i] - c.contact_now_B).norm() < (m.truth.cable_B[nearest] - c.contact_now_B).norm())
          nearest = static_cast<int>(i);
      }
      between.push_back({nearest, c.contact_now_B});
    }
    std::sort(between.begin(), between.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    int lower = graph.points()[0].id;
    const int left_id = graph.points()[1].id;
    for (const auto& [node, p] : between) {
      engine::FeaturePoint c;
      c.cls = engine::FeatureClass::kUnilateral;
      c.p_B = p;
      lower = *graph.insertBetween(lower, left_id, c);
    }
    if (fixture) {
      engine::FeaturePoint f;
      f.cls = engine::FeatureClass::kFullyConstrained;
      f.p_B = fixture->clamp_B_m;
      fixture->clamps_start ? graph.prepend(f) : graph.append(f);
      // The other gripper carries the free part of the cable.
      const Arm free_arm = fixture->clamps_start ? Arm::kLeft : Arm::kRight;
      const double hanging = fixture->clamps_start ? sc.cable.length_m - sc.grasp_left_s_m : sc.grasp_right_s_m;
      for (const auto& p : graph.points()) {
        if (p.cls == engine::FeatureClass::kGripper && p.arm == free_arm) {
          graph.find(p.id)->hanging_mass_kg = hanging * sc.cable.mass_per_length_kg_per_m;
        }
      }
    }
    graph.update(cw_R.force_B_N, cw_L.force_B_N);
    // The spans the script tensions: the right gripper's and the left gripper's.
    const auto path = graph.pathIndices();
    int e_R = -1, e_L = -1;
    for (int e = 0; e < static_cast<int>(graph.edges().size()); ++e) {
      const auto* from = graph.find(graph.edges()[e].from_id);
      const auto* to = graph.find(graph.edges()[e].to_id);
      const bool fixture_edge = from->cls == engine::FeatureClass::kFullyConstrained ||
                                to->cls == engine::FeatureClass::kFullyConstrained;
      const bool r_end = (from->arm == Arm::kRight) || (to->arm == Arm::kRight);
      const bool l_end = (from->arm == Arm::kLeft) || (to->arm == Arm::kLeft);
      // A leader's span is its fixture span; otherwise the span towards the other gripper.
      if (r_end && (fixture && fixture->clamps_start ? fixture_edge : !fixture_edge) && e_R < 0) e_R = e;
      if (l_end && (fixture && !fixture->clamps_start ? fixture_edge : !fixture_edge)) e_L = e;
    }
    ASSERT_GE(e_R, 0);
    ASSERT_GE(e_L, 0);
    edge_first += graph.edges()[e_R].tension_N;
    edge_last += graph.edges()[e_L].tension_N;
    f_mean[0] += cw_R.force_B_N;
    f_mean[1] += cw_L.force_B_N;
    ++samples;
    // Force direction at each wrist against its first contact.
    for (int a = 0; a < 2; ++a) {
      const int e = a == 0 ? e_R : e_L;
      const auto* from = graph.find(graph.edges()[e].from_id);
      const auto* to = graph.find(graph.edges()[e].to_id);
      const auto* contact = from->cls == engine::FeatureClass::kGripper ? to : from;
      const auto* grip = from->cls == engine::FeatureClass::kGripper ? from : to;
      if (contact->cls == engine::FeatureClass::kGripper) continue;  // no contact between the grippers
      const Eigen::Vector3d pull = a == 0 ? (e == e_R && from == grip ? graph.tensionVector(e) : -graph.tensionVector(e))
                                          : (to == grip ? -graph.tensionVector(e) : graph.tensionVector(e));
      dir_err[a] += angleDeg(pull, contact->p_B - grip->p_B);
      ++dir_samples[a];
    }
  }
  ASSERT_GT(samples, 0);
  std::printf("%s: tension right %.3f N, left %.3f N (f_d %.2f); force direction error right %.2f deg, left %.2f deg; "
              "max gap %.3f mm, stretch %.3f %%\n",
              config.c_str(), edge_first / samples, edge_last / samples, f_d,
              dir_samples[0] ? dir_err[0] / dir_samples[0] : 0.0, dir_samples[1] ? dir_err[1] / dir_samples[1] : 0.0,
              worst_gap * 1e3, worst_stretch * 100.0);
  EXPECT_LT(worst_gap, 1e-3) << "largest joint gap [m]";
  EXPECT_LT(worst_stretch, 0.02) << "largest segment stretch";
  // Tensions from the wrists (eq. 1) against the force the script holds.
  EXPECT_NEAR(edge_first / samples, f_d, 0.05 * f_d) << "right wrist's span";
  EXPECT_NEAR(edge_last / samples, f_d, 0.05 * f_d) << "left wrist's span";
  for (int a = 0; a < 2; ++a) {
    if (dir_samples[a] == 0) continue;
    EXPECT_LT(dir_err[a] / dir_samples[a], 3.0) << (a == 0 ? "right" : "left") << " wrist force vs first contact [deg]";
  }
  // Every post the cable touched was touched on its surface.
  const auto truth = backend.read().truth;
  int touched = 0;
  for (const auto& c : truth.contacts) {
    if (c.cls == engine::FeatureClass::kFullyConstrained) {
      EXPECT_LT((c.contact_mean_B - fixture->clamp_B_m).norm(), 1e-9);
      ++touched;
      continue;
    }
    if (c.contact_ticks == 0) continue;
    ++touched;
    const double radial = (c.surface_mean_B.head<2>() - c.surface_axis_point_B.head<2>()).norm();
    EXPECT_NEAR(radial, c.surface_radius_m, 1e-3) << c.obstacle << "/" << c.element;
    const double axis = (c.contact_mean_B.head<2>() - c.surface_axis_point_B.head<2>()).norm();
    EXPECT_NEAR(axis, c.surface_radius_m + 0.5 * sc.cable.diameter_m, 1e-3) << c.obstacle << "/" << c.element;
    EXPECT_GT(c.contact_mean_B.z(), 0.0);
  }
  int expected = 0;
  for (const auto& e : sc.expected) expected += e.cls == engine::FeatureClass::kBilateral ? e.points / 2 : e.points;
  EXPECT_GE(touched, expected) << "obstacles touched";
}

INSTANTIATE_TEST_SUITE_P(Configurations, SimCellScenario,
                         ::testing::Values("config1", "config2", "config3", "config4", "config5"),
                         [](const auto& param_info) { return param_info.param; });

}  // namespace
}  // namespace capstan::sim

namespace capstan::sim {
namespace {

// The chain stays whole when pulled taut from 1 N to 5 N (PLATFORM.md: with
// the true inertia it exploded above 0.7 N).
class SimCellTension : public ::testing::TestWithParam<double> {};

TEST_P(SimCellTension, StaysWholeWhenPulledTaut) {
  Scenario sc = loadScenario(scenarioPath("config1"));
  sc.desired_tension_N = GetParam();
  sc.max_tension_N = 2.0 * GetParam();
  SimBackend backend(sc, robot());
  const TautScript script(backend);
  double worst_gap = 0.0, worst_stretch = 0.0, tension = 0.0;
  int n = 0;
  while (backend.read().t_s < 12.0) {
    const engine::Measurement m = backend.read();
    ASSERT_EQ(m.status, engine::BackendStatus::kOk) << m.status_text;
    worst_gap = std::max(worst_gap, m.truth.max_segment_gap_m);
    worst_stretch = std::max(worst_stretch, m.truth.max_stretch);
    if (m.t_s > TautScript::kSettleTime_s) {
      tension += m.truth.cable_tension_right_N;
      ++n;
    }
    backend.write(script.command(m));
  }
  EXPECT_LT(worst_gap, 1e-3);
  EXPECT_LT(worst_stretch, 0.02);
  ASSERT_GT(n, 0);
  EXPECT_NEAR(tension / n, GetParam(), 0.05 * GetParam());
  EXPECT_FALSE(backend.cell().cablePenetratesObstacle());
}

INSTANTIATE_TEST_SUITE_P(FromOneToFiveNewton, SimCellTension, ::testing::Values(1.0, 3.0, 5.0));

// Stop 48: the fingers hold the cable straight through them, along the
// gripper line. A stiff DLO (EI 1.25e-4, 32 g/m, the generator's pegs cell
// 16 of seed 25) pulled taut at 2 N with nothing to touch: the first
// segment beside each grasp slopes 1.1 deg down and the next 1.0 (5.0 and
// 1.5 when the fingers kept the initial layout's slope), and the 10 cm end
// beyond the right grasp leaves it 11 deg down and droops further out, a
// cantilever (it left 49 deg down, held so, and straightened to 14).
TEST(SimCellFingers, HoldTheCableStraightAlongTheGripperLine) {
  Scenario sc = loadScenario(scenarioPath("config1"));
  sc.obstacles.clear();
  sc.expected.clear();
  sc.cable.length_m = 0.40;
  sc.cable.bending_stiffness_Nm2 = 1.25e-4;
  sc.cable.mass_per_length_kg_per_m = 0.0316;
  sc.cable.segment_length_m = 0.02;
  sc.grasp_right_s_m = 0.10;
  sc.grasp_left_s_m = 0.40;
  sc.pull_push_m = 0.0;
  SimBackend backend(sc, robot());
  const TautScript script(backend);
  while (backend.read().t_s < TautScript::kSettleTime_s + 1.0) backend.write(script.command(backend.read()));
  const engine::Measurement m = backend.read();
  ASSERT_EQ(m.status, engine::BackendStatus::kOk) << m.status_text;
  EXPECT_NEAR(m.truth.cable_tension_right_N, sc.desired_tension_N, 0.1 * sc.desired_tension_N);
  const auto& n = m.truth.cable_B;
  const auto slopeDeg = [&](int a, int b) {  // of the chord from node a to node b, below level
    const Eigen::Vector3d d = n[b] - n[a];
    return std::atan2(-d.z(), d.head<2>().norm()) * 180.0 / std::numbers::pi;
  };
  const int r = static_cast<int>(std::lround(sc.grasp_right_s_m / sc.cable.segment_length_m));
  const int l = static_cast<int>(std::lround(sc.grasp_left_s_m / sc.cable.segment_length_m));
  ASSERT_LT((n[r] - m.right.X_BT.translation()).norm(), 1e-3);
  ASSERT_LT((n[l] - m.left.X_BT.translation()).norm(), 1e-3);
  // The span: the first segment beside each grasp slopes as the next does.
  EXPECT_LT(std::abs(slopeDeg(r, r + 1) - slopeDeg(r + 1, r + 2)), 0.5);
  EXPECT_LT(std::abs(slopeDeg(l, l - 1) - slopeDeg(l - 1, l - 2)), 0.5);
  EXPECT_LT(slopeDeg(r, r + 1), 2.0);
  // The end beyond the right grasp leaves it near level, then droops.
  EXPECT_LT(slopeDeg(r, r - 1), 20.0);
  EXPECT_GT(slopeDeg(r - 2, r - 3), slopeDeg(r, r - 1));
}

}  // namespace
}  // namespace capstan::sim
