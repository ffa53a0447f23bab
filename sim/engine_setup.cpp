#include "sim/engine_setup.h"

#include "engine/io/config_error.h"

#include <cmath>
#include <cstdint>
#include <filesystem>
#include <random>

namespace capstan::sim {

std::string_view toString(Knowledge k) { return k == Knowledge::kPerfect ? "perfect" : "operator"; }

engine::CellKnowledge operatorKnowledge(const Scenario& sc, unsigned seed, Knowledge knowledge) {
  engine::CellKnowledge k;
  // The world as it is.
  engine::ToolParams tool;
  tool.mass_kg = sc.sensor.tool_mass_kg;
  tool.com_S_m = sc.sensor.tool_com_S_m;
  tool.force_bias_N = sc.sensor.force_bias_N;
  tool.torque_bias_Nm = sc.sensor.torque_bias_Nm;
  k.tool_right = k.tool_left = tool;
  k.safety.max_tension_N = sc.max_tension_N;
  k.safety.workspace_min_B_m = sc.workspace_min_B_m;
  k.safety.workspace_max_B_m = sc.workspace_max_B_m;
  // Where the simulated grippers hold the cable: the scenario's grasps
  // snapped to the chain's nodes (up to half a segment, 12.5 mm, each). The
  // engine was told the scenario's arc lengths until stop 26, up to 25 mm
  // off the simulated length between the grasps on generated cells; an
  // operator measures the cable as it is held.
  const GraspArcs grasp = simulatedGrasps(sc);
  k.between_grippers_m = grasp.left_s_m - grasp.right_s_m;
  k.diameter_m = sc.cable.diameter_m;
  k.mass_per_length_kg_per_m = sc.cable.mass_per_length_kg_per_m;
  k.bending_stiffness_Nm2 = sc.cable.bending_stiffness_Nm2;
  k.axial_stiffness_N = sc.cable.axial_stiffness_N;
  k.friction_mu = sc.cable.friction_mu;
  k.hanging_right_m = grasp.right_s_m;
  k.hanging_left_m = sc.cable.length_m - grasp.left_s_m;
  if (knowledge == Knowledge::kPerfect) {
    // As the engine was told before: no hanging cable where a fixture holds the end.
    for (const auto& o : sc.obstacles) {
      if (o.type != ObstacleSpec::Type::kFixture) continue;
      (o.clamps_start ? k.hanging_right_m : k.hanging_left_m) = 0.0;
    }
    return k;
  }
  // The operator's: drawn per seed, on a stream of its own.
  std::mt19937_64 rng(0x6b6e6f776c656467ULL ^ (static_cast<std::uint64_t>(seed) * 0x9e3779b97f4a7c15ULL));
  const KnowledgeSpec& e = sc.knowledge;
  auto within = [&](double half) { return half > 0.0 ? std::uniform_real_distribution<double>(-half, half)(rng) : 0.0; };
  auto factor = [&](double f) {
    return f > 1.0 ? std::exp(std::uniform_real_distribution<double>(-std::log(f), std::log(f))(rng)) : 1.0;
  };
  for (engine::ToolParams* t : {&k.tool_right, &k.tool_left}) {
    for (int a = 0; a < 3; ++a) t->force_bias_N[a] += within(e.force_bias_residual_N);
    for (int a = 0; a < 3; ++a) t->torque_bias_Nm[a] += within(e.torque_bias_residual_Nm);
    t->mass_kg *= 1.0 + within(e.tool_mass_rel);
    for (int a = 0; a < 3; ++a) t->com_S_m[a] += within(e.tool_com_m);
  }
  k.mass_per_length_kg_per_m *= factor(e.mass_per_length_factor);
  k.bending_stiffness_Nm2 *= factor(e.bending_stiffness_factor);
  k.axial_stiffness_N *= 1.0 + within(e.axial_stiffness_rel);
  k.friction_mu = e.friction_guess;
  k.between_grippers_m += within(e.length_m);
  k.hanging_right_m = std::max(0.0, k.hanging_right_m + within(e.length_m));
  k.hanging_left_m = std::max(0.0, k.hanging_left_m + within(e.length_m));
  return k;
}

engine::EngineConfig engineConfig(const Scenario& sc, const engine::Params& params, Knowledge knowledge) {
  return engine::engineConfig(operatorKnowledge(sc, sc.seed, knowledge), params);
}

std::optional<Knowledge> parseKnowledge(std::string_view name) {
  if (name == "operator") return Knowledge::kOperator;
  if (name == "perfect") return Knowledge::kPerfect;
  return std::nullopt;
}

engine::EngineConfig recordedEngineConfig(const engine::RunLogMeta& meta, const std::string& log_file, Scenario sc,
                                          const engine::Params& params) {
  const auto k = parseKnowledge(meta.knowledge);
  if (!k) throw engine::ConfigError(log_file, "knowledge", "'" + meta.knowledge + "' is not operator or perfect");
  sc.seed = meta.seed;
  return engineConfig(sc, params, *k);
}

engine::RunLogMeta runLogMeta(const Scenario& sc, engine::Backend& backend) {
  engine::RunLogMeta meta;
  meta.backend = "sim";
  meta.control_rate_hz = backend.capabilities().control_rate_hz;
  meta.scenario = sc.name;
  // Absolute: a replay from another directory finds it.
  meta.scenario_file = sc.file.empty() ? sc.file : std::filesystem::absolute(sc.file).lexically_normal().string();
  meta.seed = sc.seed;
  meta.knowledge = std::string(toString(Knowledge::kOperator));  // engineConfig's default
  for (const auto& ex : sc.expected) meta.expected_obstacles.push_back(ex.obstacle);
  meta.truth = backend.read().truth.contacts;
  for (const auto& ob : sc.obstacles) {
    if (ob.type == ObstacleSpec::Type::kFixture) {
      meta.obstacles.push_back({ob.name, true, ob.clamp_B_m, 0.0, 0.0});
      continue;
    }
    for (const auto& post : obstaclePosts(ob)) {
      meta.obstacles.push_back({ob.name + "/" + post.element, false, Eigen::Vector3d(post.xy_m.x(), post.xy_m.y(), 0.0),
                                ob.radius_m, ob.height_m});
    }
  }
  return meta;
}

}  // namespace capstan::sim
