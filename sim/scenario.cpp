#include "sim/scenario.h"

#include "engine/io/yaml_reader.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <fstream>
#include <set>
#include <sstream>

namespace capstan::sim {
namespace {

using engine::ConfigError;
using engine::YamlMap;
constexpr double kDeg = std::numbers::pi / 180.0;

std::string fmt(const Eigen::Vector3d& v) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "[%g, %g, %g]", v.x(), v.y(), v.z());
  return buf;
}

bool inside(const Scenario& s, const Eigen::Vector3d& p) {
  return (p.array() >= s.workspace_min_B_m.array()).all() && (p.array() <= s.workspace_max_B_m.array()).all();
}

CableSpec readCable(YamlMap m) {
  CableSpec c;
  c.length_m = m.positive("length_m");
  c.diameter_m = m.positive("diameter_m");
  c.mass_per_length_kg_per_m = m.positive("mass_per_length_kg_per_m");
  c.bending_stiffness_Nm2 = m.nonNegative("bending_stiffness_Nm2");
  c.axial_stiffness_N = m.positive("axial_stiffness_N");
  c.segment_length_m = m.positive("segment_length_m");
  c.friction_mu = m.nonNegative("friction_mu");
  m.done();
  if (c.segment_length_m > c.length_m / 4.0) {
    m.fail("segment_length_m", "value " + std::to_string(c.segment_length_m) +
                                   " leaves fewer than 4 segments on a cable of " + std::to_string(c.length_m) + " m");
  }
  if (c.diameter_m >= c.segment_length_m * 2.0) {
    m.fail("diameter_m", "value " + std::to_string(c.diameter_m) + " is more than twice the segment length");
  }
  return c;
}

SensorSpec readSensor(YamlMap m) {
  SensorSpec s;
  s.rate_hz = m.positive("rate_hz");
  s.force_noise_N = m.nonNegative("force_noise_N");
  s.torque_noise_Nm = m.nonNegative("torque_noise_Nm");
  s.force_bias_N = m.vec3("force_bias_N");
  s.torque_bias_Nm = m.vec3("torque_bias_Nm");
  s.tool_mass_kg = m.nonNegative("tool_mass_kg");
  s.tool_com_S_m = m.vec3("tool_com_m");
  if (m.has("force_drift_N_per_sqrt_s")) s.force_drift_N_per_sqrt_s = m.nonNegative("force_drift_N_per_sqrt_s");
  if (m.has("torque_drift_Nm_per_sqrt_s")) s.torque_drift_Nm_per_sqrt_s = m.nonNegative("torque_drift_Nm_per_sqrt_s");
  m.done();
  return s;
}

ArmResponseSpec readArms(YamlMap m) {
  ArmResponseSpec a;
  a.feedback_delay_cycles = m.integer("feedback_delay_cycles", 0);
  a.command_delay_cycles = m.integer("command_delay_cycles", 0);
  a.joint_lag_s = m.numberIn("joint_lag_s", 0.0, 1.0);
  m.done();
  if (a.feedback_delay_cycles > 10) m.fail("feedback_delay_cycles", "value " + std::to_string(a.feedback_delay_cycles) + " is above 10");
  if (a.command_delay_cycles > 10) m.fail("command_delay_cycles", "value " + std::to_string(a.command_delay_cycles) + " is above 10");
  return a;
}

KnowledgeSpec readKnowledge(YamlMap m) {
  KnowledgeSpec k;
  k.force_bias_residual_N = m.nonNegative("force_bias_residual_N");
  k.torque_bias_residual_Nm = m.nonNegative("torque_bias_residual_Nm");
  k.tool_mass_rel = m.numberIn("tool_mass_rel", 0.0, 0.5);
  k.tool_com_m = m.nonNegative("tool_com_m");
  k.mass_per_length_factor = m.numberIn("mass_per_length_factor", 1.0, 10.0);
  k.bending_stiffness_factor = m.numberIn("bending_stiffness_factor", 1.0, 10.0);
  k.axial_stiffness_rel = m.numberIn("axial_stiffness_rel", 0.0, 0.9);
  k.friction_guess = m.numberIn("friction_guess", 0.0, 2.0);
  k.length_m = m.nonNegative("length_m");
  m.done();
  return k;
}

SimSpec readSim(YamlMap m) {
  SimSpec s;
  s.physics_hz = m.positive("physics_hz");
  s.control_hz = m.positive("control_hz");
  s.exact_solver = m.choice("solver", {"exact", "quickstep"}) == "exact";
  s.iterations = m.integer("iterations", 1);
  s.inertia_scale = m.numberIn("inertia_scale", 1.0, 1000.0);
  m.done();
  const double ratio = s.physics_hz / s.control_hz;
  if (std::abs(ratio - std::round(ratio)) > 1e-9 || ratio < 1.0) {
    m.fail("physics_hz", "value " + std::to_string(s.physics_hz) + " is not a whole multiple of control_hz " +
                             std::to_string(s.control_hz));
  }
  return s;
}

ObstacleSpec readObstacle(YamlMap m) {
  ObstacleSpec o;
  const std::string type = m.choice("type", {"peg", "hook", "fixture"});
  o.name = m.text("name");
  if (type == "fixture") {
    o.type = ObstacleSpec::Type::kFixture;
    o.clamps_start = m.choice("cable_end", {"start", "end"}) == "start";
    o.clamp_B_m = m.vec3("position_m");
    o.xy_m = o.clamp_B_m.head<2>();
  } else {
    const auto xy = m.numbers("position_m", 2);
    o.xy_m = Eigen::Vector2d(xy[0], xy[1]);
    o.radius_m = m.positive("radius_m");
    o.height_m = m.positive("height_m");
    if (type == "peg") {
      o.type = ObstacleSpec::Type::kPeg;
    } else {
      o.type = ObstacleSpec::Type::kHook;
      o.posts = m.integer("posts", 2);
      if (o.posts != 2 && o.posts != 4) m.fail("posts", "value " + std::to_string(o.posts) + " must be 2 or 4");
      o.gap_m = m.positive("gap_m");
      o.slot_yaw_rad = m.number("slot_yaw_deg") * kDeg;
      o.width_m = o.posts == 4 ? m.positive("width_m") : 0.0;
      if (o.posts == 4 && o.width_m <= 2.0 * o.radius_m) {
        m.fail("width_m", "value " + std::to_string(o.width_m) + " must exceed the post diameter");
      }
    }
  }
  m.done();
  return o;
}

}  // namespace

void makeIdealWorld(Scenario& s) {
  s.sensor.force_drift_N_per_sqrt_s = 0.0;
  s.sensor.torque_drift_Nm_per_sqrt_s = 0.0;
  s.arms = ArmResponseSpec{0, 0, 0.0};
}

CableChain cableChain(const CableSpec& cable) {
  CableChain c;
  c.segments = std::max(4, static_cast<int>(std::lround(cable.length_m / cable.segment_length_m)));
  c.segment_m = cable.length_m / c.segments;
  return c;
}

int CableChain::node(double s_m) const {
  return std::clamp(static_cast<int>(std::lround(s_m / segment_m)), 0, segments);
}

GraspArcs simulatedGrasps(const Scenario& sc) {
  const CableChain chain = cableChain(sc.cable);
  GraspArcs g;
  g.right_s_m = chain.node(sc.grasp_right_s_m) * chain.segment_m;
  g.left_s_m = chain.node(sc.grasp_left_s_m) * chain.segment_m;
  return g;
}

std::vector<PostSpec> obstaclePosts(const ObstacleSpec& o) {
  std::vector<PostSpec> posts;
  if (o.type == ObstacleSpec::Type::kPeg) {
    posts.push_back({o.xy_m, "peg", 0});
  } else if (o.type == ObstacleSpec::Type::kHook) {
    const Eigen::Vector2d along(std::cos(o.slot_yaw_rad), std::sin(o.slot_yaw_rad));
    const Eigen::Vector2d across(-along.y(), along.x());
    const double half = 0.5 * o.gap_m + o.radius_m;
    const int n_slots = o.posts / 2;
    for (int k = 0; k < n_slots; ++k) {
      const double offset = n_slots == 2 ? (k == 0 ? -0.5 : 0.5) * o.width_m : 0.0;
      const Eigen::Vector2d c = o.xy_m + along * offset;
      posts.push_back({c + across * half, "post" + std::to_string(2 * k + 1), 2 * k + 1});
      posts.push_back({c - across * half, "post" + std::to_string(2 * k + 2), 2 * k + 2});
    }
  }
  return posts;
}

std::string resolveScenario(const std::string& name_or_file) {
  const bool is_file = name_or_file.find('/') != std::string::npos ||
                       (name_or_file.size() > 5 && name_or_file.substr(name_or_file.size() - 5) == ".yaml");
  return is_file ? name_or_file : scenarioPath(name_or_file);
}

std::string scenarioPath(const std::string& name) {
  return std::string(CAPSTAN_RESOURCE_DIR) + "/scenarios/" + name + ".yaml";
}

Scenario parseScenario(const std::string& text, const std::string& name) {
  YamlMap root = YamlMap::loadString(text, name);
  Scenario s;
  s.file = name;
  s.name = root.text("name");
  s.description = root.text("description");
  s.seed = static_cast<unsigned>(root.integer("seed", 0));
  s.cable = readCable(root.map("cable"));
  {
    YamlMap g = root.map("grasp");
    s.grasp_right_s_m = g.nonNegative("right_s_m");
    s.grasp_left_s_m = g.nonNegative("left_s_m");
    g.done();
    for (const char* key : {"right_s_m", "left_s_m"}) {
      const double v = std::string(key) == "right_s_m" ? s.grasp_right_s_m : s.grasp_left_s_m;
      if (v > s.cable.length_m + 1e-12) {
        g.fail(key, "value " + std::to_string(v) + " lies beyond the cable's length " + std::to_string(s.cable.length_m));
      }
    }
    if (s.grasp_left_s_m - s.grasp_right_s_m < 4.0 * s.cable.segment_length_m) {
      g.fail("left_s_m", "the left grasp must lie at least 4 segments beyond the right grasp (right_s_m " +
                             std::to_string(s.grasp_right_s_m) + ")");
    }
  }
  {
    YamlMap w = root.map("workspace");
    s.workspace_min_B_m = w.vec3("min_m");
    s.workspace_max_B_m = w.vec3("max_m");
    w.done();
    if (!(s.workspace_min_B_m.array() < s.workspace_max_B_m.array()).all()) {
      w.fail("max_m", "value " + fmt(s.workspace_max_B_m) + " is not above min_m " + fmt(s.workspace_min_B_m));
    }
  }
  {
    YamlMap st = root.map("start");
    s.start_right_tcp_B_m = st.vec3("right_tcp_m");
    s.start_left_tcp_B_m = st.vec3("left_tcp_m");
    st.done();
    for (const char* key : {"right_tcp_m", "left_tcp_m"}) {
      const Eigen::Vector3d& p = std::string(key) == "right_tcp_m" ? s.start_right_tcp_B_m : s.start_left_tcp_B_m;
      if (!inside(s, p)) st.fail(key, "value " + fmt(p) + " is outside the workspace");
    }
    const double chord = (s.start_left_tcp_B_m - s.start_right_tcp_B_m).norm();
    const double between = s.grasp_left_s_m - s.grasp_right_s_m;
    if (chord > between) {
      st.fail("left_tcp_m", "the grippers are " + std::to_string(chord) + " m apart but hold only " +
                                std::to_string(between) + " m of cable between them");
    }
  }
  {
    YamlMap l = root.map("limits");
    s.desired_tension_N = l.positive("desired_tension_N");
    s.max_tension_N = l.positive("max_tension_N");
    l.done();
    if (s.desired_tension_N >= s.max_tension_N) {
      l.fail("desired_tension_N", "value " + std::to_string(s.desired_tension_N) + " is not below max_tension_N");
    }
  }
  {
    YamlMap p = root.map("pull");
    s.pull_drop_m = p.nonNegative("drop_m");
    s.pull_push_m = p.number("push_m");
    p.done();
  }
  {
    YamlMap sm = root.map("sensor");
    s.sensor = readSensor(sm);
    if (root.has("knowledge")) s.knowledge = readKnowledge(root.map("knowledge"));
    if (root.has("arms")) s.arms = readArms(root.map("arms"));
    YamlMap simm = root.map("sim");
    s.sim = readSim(simm);
    if (s.sensor.rate_hz > s.sim.physics_hz) {
      throw ConfigError(name, "sensor.rate_hz",
                        "value " + std::to_string(s.sensor.rate_hz) + " is above the physics rate sim.physics_hz " +
                            std::to_string(s.sim.physics_hz) + " (the cell samples at most once per step)");
    }
  }

  std::set<std::string> names;
  int fixtures_start = 0, fixtures_end = 0;
  for (auto& om : root.list("obstacles")) {
    ObstacleSpec o = readObstacle(om);
    if (!names.insert(o.name).second) om.fail("name", "value '" + o.name + "' is used twice");
    const Eigen::Vector3d p = o.type == ObstacleSpec::Type::kFixture
                                  ? o.clamp_B_m
                                  : Eigen::Vector3d(o.xy_m.x(), o.xy_m.y(), 0.0);
    if (!inside(s, p)) om.fail("position_m", "value " + fmt(p) + " is outside the workspace");
    // The whole obstacle must fit: its footprint (posts and gaps) and height.
    const double reach = o.type == ObstacleSpec::Type::kPeg    ? o.radius_m
                         : o.type == ObstacleSpec::Type::kHook ? 0.5 * o.gap_m + 2.0 * o.radius_m + 0.5 * o.width_m
                                                               : 0.0;
    for (const Eigen::Vector3d& corner : {Eigen::Vector3d(p.x() - reach, p.y() - reach, 0.0),
                                         Eigen::Vector3d(p.x() + reach, p.y() + reach, o.type == ObstacleSpec::Type::kFixture ? p.z() : o.height_m)}) {
      if (!inside(s, corner)) {
        om.fail(o.type == ObstacleSpec::Type::kPeg ? "radius_m" : "position_m",
                "the obstacle reaches " + fmt(corner) + ", outside the workspace");
      }
    }
    if (o.type == ObstacleSpec::Type::kFixture) {
      (o.clamps_start ? fixtures_start : fixtures_end)++;
      const double s_clamp = o.clamps_start ? 0.0 : s.cable.length_m;
      const double s_grasp = o.clamps_start ? s.grasp_right_s_m : s.grasp_left_s_m;
      const Eigen::Vector3d& tcp = o.clamps_start ? s.start_right_tcp_B_m : s.start_left_tcp_B_m;
      if ((tcp - o.clamp_B_m).norm() > std::abs(s_grasp - s_clamp)) {
        om.fail("position_m", "value " + fmt(o.clamp_B_m) + " is farther from its gripper than the " +
                                  std::to_string(std::abs(s_grasp - s_clamp)) + " m of cable between them");
      }
      if (std::abs(s_grasp - s_clamp) < 4.0 * s.cable.segment_length_m) {
        om.fail("cable_end", "the clamped end is less than 4 segments from a grasp");
      }
    }
    s.obstacles.push_back(o);
  }
  if (fixtures_start > 1 || fixtures_end > 1) {
    throw ConfigError(name, "obstacles", "more than one fixture clamps the same cable end");
  }
  // The free cable ends must start inside the workspace too: they are laid
  // out straight beyond the grasps (see SimCell), so check where they reach.
  {
    const Eigen::Vector3d u = (s.start_left_tcp_B_m - s.start_right_tcp_B_m).normalized();
    const bool start_free = fixtures_start == 0, end_free = fixtures_end == 0;
    const Eigen::Vector3d start_end = s.start_right_tcp_B_m - u * s.grasp_right_s_m;
    const Eigen::Vector3d end_end = s.start_left_tcp_B_m + u * (s.cable.length_m - s.grasp_left_s_m);
    if (start_free && !inside(s, Eigen::Vector3d(start_end.x(), start_end.y(), s.workspace_min_B_m.z()))) {
      throw ConfigError(name, "grasp.right_s_m", "the free cable start would lie at " + fmt(start_end) +
                                                     ", outside the workspace");
    }
    if (end_free && !inside(s, Eigen::Vector3d(end_end.x(), end_end.y(), s.workspace_min_B_m.z()))) {
      throw ConfigError(name, "grasp.left_s_m", "the free cable end would lie at " + fmt(end_end) +
                                                    ", outside the workspace");
    }
  }
  for (auto& em : root.list("expected")) {
    ExpectedContact e;
    e.obstacle = em.text("obstacle");
    const std::string cls_text = em.text("class");
    if (!engine::parseFeatureClass(cls_text, &e.cls) || e.cls == engine::FeatureClass::kGripper) {
      em.fail("class", "value '" + cls_text + "' is not one of U, B, F");
    }
    e.points = em.integer("points", 1);
    em.done();
    if (!names.count(e.obstacle)) em.fail("obstacle", "value '" + e.obstacle + "' names no obstacle");
    for (const auto& prev : s.expected) {
      if (prev.obstacle == e.obstacle) em.fail("obstacle", "value '" + e.obstacle + "' is expected twice");
    }
    // The class and the number of feature points follow from the obstacle.
    for (const auto& o : s.obstacles) {
      if (o.name != e.obstacle) continue;
      const engine::FeatureClass cls = o.type == ObstacleSpec::Type::kPeg    ? engine::FeatureClass::kUnilateral
                                       : o.type == ObstacleSpec::Type::kHook ? engine::FeatureClass::kBilateral
                                                                             : engine::FeatureClass::kFullyConstrained;
      const int points = o.type == ObstacleSpec::Type::kHook ? o.posts : 1;
      if (e.cls != cls) {
        em.fail("class", "value '" + cls_text + "' does not match obstacle '" + o.name + "', which gives class " +
                             std::string(engine::toString(cls)));
      }
      if (e.points != points) {
        em.fail("points", "value " + std::to_string(e.points) + " does not match obstacle '" + o.name +
                              "', which gives " + std::to_string(points));
      }
    }
    s.expected.push_back(e);
  }
  root.done();
  return s;
}

Scenario loadScenario(const std::string& file) { return parseScenario(engine::readConfigText(file), file); }

}  // namespace capstan::sim
