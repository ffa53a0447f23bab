#include "sim/engine_setup.h"

#include <filesystem>

namespace capstan::sim {

engine::EngineConfig engineConfig(const Scenario& sc, const engine::Params& params) {
  engine::EngineConfig c;
  c.params = params;
  c.params.model.mass_per_length_kg_per_m = sc.cable.mass_per_length_kg_per_m;
  c.params.model.friction_mu = sc.cable.friction_mu;
  engine::ToolParams tool;
  tool.mass_kg = sc.sensor.tool_mass_kg;
  tool.com_S_m = sc.sensor.tool_com_S_m;
  tool.force_bias_N = sc.sensor.force_bias_N;
  tool.torque_bias_Nm = sc.sensor.torque_bias_Nm;
  c.tool_right = tool;
  c.tool_left = tool;
  c.safety.max_tension_N = sc.max_tension_N;
  c.safety.workspace_min_B_m = sc.workspace_min_B_m;
  c.safety.workspace_max_B_m = sc.workspace_max_B_m;
  c.dlo_between_grippers_m = sc.grasp_left_s_m - sc.grasp_right_s_m;
  c.dlo_axial_stiffness_N = sc.cable.axial_stiffness_N;
  // Free ends hang beyond a grasp unless a fixture holds that end.
  bool start_clamped = false, end_clamped = false;
  for (const auto& o : sc.obstacles) {
    if (o.type == ObstacleSpec::Type::kFixture) (o.clamps_start ? start_clamped : end_clamped) = true;
  }
  c.hanging_right_m = start_clamped ? 0.0 : sc.grasp_right_s_m;
  c.hanging_left_m = end_clamped ? 0.0 : sc.cable.length_m - sc.grasp_left_s_m;
  return c;
}

engine::RunLogMeta runLogMeta(const Scenario& sc, engine::Backend& backend) {
  engine::RunLogMeta meta;
  meta.backend = "sim";
  meta.control_rate_hz = backend.capabilities().control_rate_hz;
  meta.scenario = sc.name;
  // Absolute: a replay from another directory finds it.
  meta.scenario_file = sc.file.empty() ? sc.file : std::filesystem::absolute(sc.file).lexically_normal().string();
  meta.seed = sc.seed;
  for (const auto& ex : sc.expected) meta.expected_obstacles.push_back(ex.obstacle);
  meta.truth = backend.read().truth.contacts;
  return meta;
}

}  // namespace capstan::sim
