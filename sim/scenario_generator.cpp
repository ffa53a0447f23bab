#include "sim/scenario_generator.h"

#include "engine/config/params.h"
#include "engine/control/robot_model.h"
#include "engine/engine.h"
#include "engine/primitives/coordinated_move.h"
#include "engine/primitives/single_arm_move.h"
#include "sim/engine_setup.h"
#include "sim/sim_backend.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <numbers>
#include <random>
#include <sstream>

namespace capstan::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

class Draw {
 public:
  Draw(unsigned seed, int index, CellFamily f)
      : rng_(0x63656c6cULL ^ (static_cast<std::uint64_t>(seed) << 32) ^ (static_cast<std::uint64_t>(index) * 2654435761ULL) ^
             (static_cast<std::uint64_t>(f) * 0x9e3779b97f4a7c15ULL)) {}
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(rng_); }
  double logUniform(double lo, double hi) { return std::exp(uniform(std::log(lo), std::log(hi))); }
  int integer(int lo, int hi) { return std::uniform_int_distribution<int>(lo, hi)(rng_); }
  bool coin() { return integer(0, 1) == 1; }

 private:
  std::mt19937_64 rng_;
};

// The cell around the obstacles: a cable held taut between grippers above the
// table, everything else as the paper's configurations have it.
Scenario baseCell(Draw& d, double between_m, double extra_m, double x0) {
  Scenario s;
  s.cable.length_m = between_m + extra_m;
  s.cable.diameter_m = d.uniform(0.003, 0.008);
  s.cable.mass_per_length_kg_per_m = d.uniform(0.01, 0.04);
  s.cable.bending_stiffness_Nm2 = d.logUniform(1e-5, 2e-4);
  s.cable.axial_stiffness_N = d.uniform(500.0, 3000.0);
  s.cable.friction_mu = d.uniform(0.05, 0.4);
  s.cable.segment_length_m = std::clamp(s.cable.length_m / 20.0, 0.015, 0.025);
  const double right_hang = d.uniform(0.0, extra_m);
  s.grasp_right_s_m = right_hang;
  s.grasp_left_s_m = right_hang + between_m;
  const double half = 0.5 * (between_m - d.uniform(0.01, 0.03));  // 1 to 3 cm of slack before A tensions it
  s.start_right_tcp_B_m = Eigen::Vector3d(x0, -half, 0.15);
  s.start_left_tcp_B_m = Eigen::Vector3d(x0, half, 0.15);
  s.desired_tension_N = d.uniform(1.5, 2.5);
  s.max_tension_N = 6.0;
  s.pull_drop_m = 0.12;
  s.pull_push_m = 0.10;
  s.sensor.force_noise_N = d.uniform(0.005, 0.03);
  s.sensor.torque_noise_Nm = 0.05 * s.sensor.force_noise_N;
  s.sensor.force_bias_N = Eigen::Vector3d(0.05, -0.03, 0.02);
  s.sensor.torque_bias_Nm = Eigen::Vector3d(0.001, 0.0, -0.001);
  s.sensor.tool_mass_kg = 0.25;
  s.sensor.tool_com_S_m = Eigen::Vector3d(0.0, 0.0, 0.05);
  s.sim.exact_solver = true;
  return s;
}

void expect(Scenario& s, const ObstacleSpec& o, engine::FeatureClass cls, int points) {
  s.obstacles.push_back(o);
  s.expected.push_back({o.name, cls, points});
}

// Pegs on the cable's line, ahead of (+x) or behind it, spaced along it.
void addPegs(Draw& d, Scenario& s, int n, double x0, double half, std::vector<double>& taken_y) {
  for (int k = 0; k < n; ++k) {
    for (int tries = 0; tries < 200; ++tries) {
      const double r = d.uniform(0.003, 0.015);
      const double y = d.uniform(-half + 0.05, half - 0.05);
      bool free = true;
      for (double ty : taken_y) free = free && std::abs(ty - y) > 0.045 + r;
      if (!free) continue;
      const double side = d.uniform(0.0, 1.0) < 0.7 ? 1.0 : -1.0;  // mostly met moving forward
      ObstacleSpec o;
      o.type = ObstacleSpec::Type::kPeg;
      o.name = "peg" + std::to_string(s.obstacles.size() + 1);
      o.xy_m = Eigen::Vector2d(x0 + side * d.uniform(0.025 + r, 0.08), y);
      o.radius_m = r;
      o.height_m = 0.06;
      expect(s, o, engine::FeatureClass::kUnilateral, 1);
      taken_y.push_back(y);
      break;
    }
  }
}

ObstacleSpec hook(Draw& d, int posts, double x0, double y, int n) {
  ObstacleSpec o;
  o.type = ObstacleSpec::Type::kHook;
  o.name = "hook" + std::to_string(n);
  o.xy_m = Eigen::Vector2d(x0, y);
  o.radius_m = d.uniform(0.003, 0.008);
  o.height_m = 0.06;
  o.posts = posts;
  if (posts == 2) {
    o.gap_m = d.uniform(0.008, 0.020);
    o.slot_yaw_rad = d.uniform(60.0, 120.0) * kDeg;
  } else {
    o.gap_m = d.uniform(0.016, 0.026);
    o.width_m = d.uniform(0.04, 0.08);
    o.slot_yaw_rad = d.uniform(80.0, 100.0) * kDeg;
  }
  return o;
}

}  // namespace

std::string_view toString(CellFamily f) {
  switch (f) {
    case CellFamily::kPegs: return "pegs";
    case CellFamily::kHook: return "hook";
    case CellFamily::kTwoSlot: return "two-slot";
    case CellFamily::kFixture: return "fixture";
    case CellFamily::kMixed: return "mixed";
  }
  return "?";
}

std::optional<CellFamily> parseCellFamily(std::string_view name) {
  for (CellFamily f : kCellFamilies) {
    if (toString(f) == name) return f;
  }
  return std::nullopt;
}

Scenario generateCell(CellFamily family, unsigned seed, int index) {
  Draw d(seed, index, family);
  Scenario s;
  const double x0 = 0.42;
  switch (family) {
    case CellFamily::kPegs: {
      s = baseCell(d, d.uniform(0.25, 0.40), d.uniform(0.0, 0.2), x0);
      std::vector<double> ys;
      addPegs(d, s, d.integer(1, 4), x0, s.start_left_tcp_B_m.y(), ys);
      break;
    }
    case CellFamily::kHook: {
      s = baseCell(d, d.uniform(0.25, 0.40), d.uniform(0.0, 0.2), x0);
      expect(s, hook(d, 2, x0, d.uniform(-0.05, 0.05), 1), engine::FeatureClass::kBilateral, 2);
      break;
    }
    case CellFamily::kTwoSlot: {
      s = baseCell(d, d.uniform(0.28, 0.40), d.uniform(0.0, 0.2), x0);
      expect(s, hook(d, 4, x0, d.uniform(-0.02, 0.02), 1), engine::FeatureClass::kBilateral, 4);
      break;
    }
    case CellFamily::kMixed: {
      s = baseCell(d, d.uniform(0.30, 0.40), d.uniform(0.0, 0.2), x0);
      const double hy = d.uniform(-0.04, 0.04);
      expect(s, hook(d, 2, x0, hy, 1), engine::FeatureClass::kBilateral, 2);
      std::vector<double> ys = {hy, hy + 0.02, hy - 0.02};
      addPegs(d, s, d.integer(1, 2), x0, s.start_left_tcp_B_m.y(), ys);
      break;
    }
    case CellFamily::kFixture: {
      const double between = d.uniform(0.25, 0.35), span = d.uniform(0.15, 0.30), other = d.uniform(0.0, 0.1);
      s = baseCell(d, between, 0.0, 0.40);
      const bool at_start = d.coin();
      s.cable.length_m = between + span + other;
      s.cable.segment_length_m = std::clamp(s.cable.length_m / 24.0, 0.015, 0.025);
      s.grasp_right_s_m = at_start ? span : other;
      s.grasp_left_s_m = s.grasp_right_s_m + between;
      for (Eigen::Vector3d* p : {&s.start_right_tcp_B_m, &s.start_left_tcp_B_m}) p->z() = 0.25;
      s.pull_drop_m = s.pull_push_m = 0.0;
      const Eigen::Vector3d& tcp = at_start ? s.start_right_tcp_B_m : s.start_left_tcp_B_m;
      const double out = at_start ? -1.0 : 1.0;  // away from the other gripper along y
      ObstacleSpec o;
      o.type = ObstacleSpec::Type::kFixture;
      o.name = "fixture1";
      o.clamps_start = at_start;
      for (int tries = 0; tries < 200; ++tries) {
        const double elev = d.uniform(-45.0, 20.0) * kDeg, az = d.uniform(-30.0, 30.0) * kDeg;
        const double reach = span - d.uniform(0.01, 0.10);  // 1 to 10 cm of slack
        const Eigen::Vector3d dir(std::sin(az) * std::cos(elev), out * std::cos(az) * std::cos(elev), std::sin(elev));
        o.clamp_B_m = tcp + reach * dir;
        if (o.clamp_B_m.z() > 0.02 && std::abs(o.clamp_B_m.y()) < 0.44 && o.clamp_B_m.x() > 0.16 &&
            o.clamp_B_m.x() < 0.69) {
          break;
        }
      }
      expect(s, o, engine::FeatureClass::kFullyConstrained, 1);
      break;
    }
  }
  s.name = std::string(toString(family)) + "_" + std::to_string(seed) + "_" + std::to_string(index);
  s.description = "generated: " + std::string(toString(family)) + ", seed " + std::to_string(seed) + ", cell " +
                  std::to_string(index);
  s.seed = seed * 1000u + static_cast<unsigned>(index);
  s.file.clear();
  return s;
}

std::string scenarioYaml(const Scenario& s) {
  std::ostringstream o;
  o.precision(10);
  auto v3 = [&](const Eigen::Vector3d& v) {
    std::ostringstream t;
    t.precision(10);
    t << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
    return t.str();
  };
  const char* cls[] = {"G", "U", "B", "F"};
  o << "# " << s.description << "\n";
  o << "name: " << s.name << "\ndescription: \"" << s.description << "\"\nseed: " << s.seed << "\n";
  o << "cable:\n  length_m: " << s.cable.length_m << "\n  diameter_m: " << s.cable.diameter_m
    << "\n  mass_per_length_kg_per_m: " << s.cable.mass_per_length_kg_per_m
    << "\n  bending_stiffness_Nm2: " << s.cable.bending_stiffness_Nm2 << "\n  axial_stiffness_N: " << s.cable.axial_stiffness_N
    << "\n  segment_length_m: " << s.cable.segment_length_m << "\n  friction_mu: " << s.cable.friction_mu << "\n";
  o << "grasp:\n  right_s_m: " << s.grasp_right_s_m << "\n  left_s_m: " << s.grasp_left_s_m << "\n";
  o << "start:\n  right_tcp_m: " << v3(s.start_right_tcp_B_m) << "\n  left_tcp_m: " << v3(s.start_left_tcp_B_m) << "\n";
  o << "workspace:\n  min_m: " << v3(s.workspace_min_B_m) << "\n  max_m: " << v3(s.workspace_max_B_m) << "\n";
  o << "limits:\n  desired_tension_N: " << s.desired_tension_N << "\n  max_tension_N: " << s.max_tension_N << "\n";
  o << "pull:\n  drop_m: " << s.pull_drop_m << "\n  push_m: " << s.pull_push_m << "\n";
  o << "sensor:\n  rate_hz: " << s.sensor.rate_hz << "\n  force_noise_N: " << s.sensor.force_noise_N
    << "\n  torque_noise_Nm: " << s.sensor.torque_noise_Nm << "\n  force_bias_N: " << v3(s.sensor.force_bias_N)
    << "\n  torque_bias_Nm: " << v3(s.sensor.torque_bias_Nm) << "\n  tool_mass_kg: " << s.sensor.tool_mass_kg
    << "\n  tool_com_m: " << v3(s.sensor.tool_com_S_m) << "\n  force_drift_N_per_sqrt_s: " << s.sensor.force_drift_N_per_sqrt_s
    << "\n  torque_drift_Nm_per_sqrt_s: " << s.sensor.torque_drift_Nm_per_sqrt_s << "\n";
  o << "arms:                       # how the arms answer (EGM): not told to the engine\n  feedback_delay_cycles: "
    << s.arms.feedback_delay_cycles << "\n  command_delay_cycles: " << s.arms.command_delay_cycles
    << "\n  joint_lag_s: " << s.arms.joint_lag_s << "\n";
  const KnowledgeSpec& k = s.knowledge;
  o << "knowledge:                  # how far what the engine is told is off this world (drawn per seed)\n"
    << "  force_bias_residual_N: " << k.force_bias_residual_N << "\n  torque_bias_residual_Nm: " << k.torque_bias_residual_Nm
    << "\n  tool_mass_rel: " << k.tool_mass_rel << "\n  tool_com_m: " << k.tool_com_m
    << "\n  mass_per_length_factor: " << k.mass_per_length_factor << "\n  bending_stiffness_factor: " << k.bending_stiffness_factor
    << "\n  axial_stiffness_rel: " << k.axial_stiffness_rel << "\n  friction_guess: " << k.friction_guess
    << "\n  length_m: " << k.length_m << "\n";
  o << "sim:\n  physics_hz: " << s.sim.physics_hz << "\n  control_hz: " << s.sim.control_hz
    << "\n  solver: " << (s.sim.exact_solver ? "exact" : "quickstep") << "\n  iterations: " << s.sim.iterations
    << "\n  inertia_scale: " << s.sim.inertia_scale << "\n";
  o << "obstacles:\n";
  for (const auto& ob : s.obstacles) {
    if (ob.type == ObstacleSpec::Type::kFixture) {
      o << "  - {type: fixture, name: " << ob.name << ", cable_end: " << (ob.clamps_start ? "start" : "end")
        << ", position_m: " << v3(ob.clamp_B_m) << "}\n";
      continue;
    }
    o << "  - {type: " << (ob.type == ObstacleSpec::Type::kPeg ? "peg" : "hook") << ", name: " << ob.name
      << ", position_m: [" << ob.xy_m.x() << ", " << ob.xy_m.y() << "], radius_m: " << ob.radius_m
      << ", height_m: " << ob.height_m;
    if (ob.type == ObstacleSpec::Type::kHook) {
      o << ", posts: " << ob.posts << ", gap_m: " << ob.gap_m << ", slot_yaw_deg: " << ob.slot_yaw_rad / kDeg;
      if (ob.posts == 4) o << ", width_m: " << ob.width_m;
    }
    o << "}\n";
  }
  o << "expected:\n";
  for (const auto& e : s.expected) {
    o << "  - {obstacle: " << e.obstacle << ", class: " << cls[static_cast<int>(e.cls)] << ", points: " << e.points << "}\n";
  }
  return o.str();
}

ScreenResult screenCell(const Scenario& sc, const std::string& params_file) {
  // A slot the cable cannot be lowered into is not a hook (stop 49): its two
  // posts' axes (obstaclePosts: posts 2k+1 and 2k+2 make slot k) lie this
  // far apart across the straight cable's path at the start; less a post's
  // radius on either side, the room must exceed the cable's diameter.
  // Narrower, the cable lies on the posts' tops (for example generator seed
  // 29's mixed cells 65 and 67: 6.8 and 5.2 mm for 7.5 and 6.7 mm of
  // cable), a contact from below, not a slot.
  Eigen::Vector2d line = (sc.start_left_tcp_B_m - sc.start_right_tcp_B_m).head<2>();
  line = line.norm() > 1e-9 ? Eigen::Vector2d(line.normalized()) : Eigen::Vector2d::UnitY();
  const Eigen::Vector2d across_line(-line.y(), line.x());
  for (const auto& o : sc.obstacles) {
    if (o.type != ObstacleSpec::Type::kHook) continue;
    const std::vector<PostSpec> posts = obstaclePosts(o);
    for (std::size_t k = 0; k + 1 < posts.size(); k += 2) {
      const double room_m = std::abs((posts[k].xy_m - posts[k + 1].xy_m).dot(across_line)) - 2.0 * o.radius_m;
      if (room_m <= sc.cable.diameter_m) {
        char buf[224];
        std::snprintf(buf, sizeof buf, "%s: its slot is %.1f mm wide across the cable's path, the cable %.1f mm thick",
                      o.name.c_str(), 1e3 * room_m, 1e3 * sc.cable.diameter_m);
        return {false, buf};
      }
    }
  }
  const engine::RobotModel& robot = engine::RobotModel::defaultModel();
  const engine::Params params = engine::loadParams(params_file);
  SimBackend backend(sc, robot);
  engine::Engine eng(robot, engineConfig(sc, params, Knowledge::kPerfect));
  const engine::PipelineParams& pp = params.pipeline;
  // Runs a primitive to its end (or limit_s); `each_tick` sees it after every tick.
  auto runUntilDone = [&](std::unique_ptr<engine::Primitive> p, double limit_s,
                          const std::function<void(const engine::Primitive&)>& each_tick = {}) {
    const engine::Primitive* raw = p.get();
    eng.run(std::move(p));
    const double t_end = backend.read().t_s + limit_s;
    do {
      const engine::Snapshot& s = eng.tick(backend);
      if (s.status == engine::EngineStatus::kFault) return false;
      if (each_tick) each_tick(*raw);
    } while (raw == eng.active() && eng.active()->running() && backend.read().t_s < t_end);
    return true;
  };
  ScreenResult r;
  // Take up the slack, as the pipeline does.
  engine::CoordinatedMoveParams a;
  a.distance_m = 0.01;
  a.speed_m_s = 0.002;
  a.tension_N = sc.desired_tension_N;
  if (!runUntilDone(std::make_unique<engine::CoordinatedMove>(a), 10.0)) return {false, "engine fault taking up the slack"};
  bool fixture = false;
  for (const auto& o : sc.obstacles) fixture = fixture || o.type == ObstacleSpec::Type::kFixture;
  if (fixture) {
    for (const auto& o : sc.obstacles) {
      if (o.type != ObstacleSpec::Type::kFixture) continue;
      engine::SingleArmMoveParams b;
      // As the fixture check: the mover moves away from the holder, which
      // follows it, so both move away from a fixture beyond the holder.
      b.mover = o.clamps_start ? engine::Arm::kLeft : engine::Arm::kRight;
      const engine::Arm other = b.mover == engine::Arm::kLeft ? engine::Arm::kRight : engine::Arm::kLeft;
      const auto& m = backend.read();
      const Eigen::Vector3d p_m = (b.mover == engine::Arm::kLeft ? m.left : m.right).X_BT.translation();
      const Eigen::Vector3d p_o = (other == engine::Arm::kLeft ? m.left : m.right).X_BT.translation();
      b.direction_B = (p_m - p_o).normalized();
      b.distance_m = pp.fixture_check_m;
      b.speed_m_s = 0.02;
      b.back_and_forth = 1;
      b.tension_N = sc.desired_tension_N;
      b.extra_force_threshold_N = pp.extra_force_N;
      bool pulled = false;
      runUntilDone(std::make_unique<engine::SingleArmMove>(b), 30.0, [&](const engine::Primitive& p) {
        pulled = pulled || static_cast<const engine::SingleArmMove&>(p).extraForceDetected();
      });
      if (!pulled) return {false, o.name + ": the fixture check's motion never felt it pull"};
    }
    return {true, ""};
  }
  // Lower to the search height, then forward, back and forward again.
  {
    const auto& m = backend.read();
    const double z = 0.5 * (m.right.X_BT.translation().z() + m.left.X_BT.translation().z());
    engine::CoordinatedMoveParams lower;
    lower.distance_m = std::max(0.0, z - pp.search_height_m);
    lower.speed_m_s = 0.02;
    lower.tension_N = sc.desired_tension_N;
    if (!runUntilDone(std::make_unique<engine::CoordinatedMove>(lower), 30.0)) return {false, "engine fault lowering"};
  }
  for (double dx : {pp.sweep_distance_m, -2.0 * pp.sweep_distance_m, pp.sweep_distance_m}) {
    engine::CoordinatedMoveParams leg;
    leg.direction_B = Eigen::Vector3d::UnitX() * (dx > 0 ? 1.0 : -1.0);
    leg.distance_m = std::abs(dx);
    leg.speed_m_s = 2.0 * pp.sweep_speed_m_s;
    leg.tension_N = sc.desired_tension_N;
    if (!runUntilDone(std::make_unique<engine::CoordinatedMove>(leg), 60.0)) return {false, "engine fault on a search leg"};
  }
  const engine::GroundTruth truth = backend.read().truth;
  for (const auto& e : sc.expected) {
    for (const auto& t : truth.contacts) {
      if (t.obstacle == e.obstacle && t.contact_ticks == 0) return {false, t.obstacle + "/" + t.element + " never touched"};
    }
  }
  r.passed = true;
  return r;
}

}  // namespace capstan::sim
