#include "engine/primitives/primitive_factory.h"

#include "engine/primitives/align_to_point.h"
#include "engine/primitives/circle_around.h"
#include "engine/primitives/circle_fixture.h"
#include "engine/primitives/coordinated_move.h"
#include "engine/primitives/single_arm_move.h"

#include <cmath>
#include <cstdio>
#include <numbers>
#include <optional>

namespace capstan::engine {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// The last contact (or the fixture) of the graph.
std::optional<Eigen::Vector3d> lastPoint(const DloGraph& g, bool fixture) {
  std::optional<Eigen::Vector3d> out;
  for (const auto& p : g.points()) {
    if (fixture ? p.cls == FeatureClass::kFullyConstrained
                : (p.isContact() && p.cls != FeatureClass::kFullyConstrained)) {
      out = p.p_B;
    }
  }
  return out;
}

}  // namespace

std::unique_ptr<Primitive> makePrimitive(char type, const std::map<std::string, double>& values,
                                         const DloGraph& graph, double default_tension_N, double max_tension_N,
                                         std::string* why) {
  auto get = [&](const std::string& k, double def) {
    const auto it = values.find(k);
    return it == values.end() ? def : it->second;
  };
  const Arm arm = get("arm_left", 1.0) > 0.5 ? Arm::kLeft : Arm::kRight;
  const Eigen::Vector3d dir(get("direction0", 0.0), get("direction1", 0.0), get("direction2", -1.0));
  const double f_d = get("tension_N", default_tension_N);
  auto refuse = [&](const std::string& reason) {
    *why = reason;
    return nullptr;
  };
  if (f_d > max_tension_N) {
    return refuse("tension " + std::to_string(f_d) + " N is above the safety limit " + std::to_string(max_tension_N) + " N");
  }
  if (!(f_d > 0.0)) return refuse("tension " + std::to_string(f_d) + " N: it must be above 0");
  // Operator and script values: refused, never clamped.
  const double distance = get("distance_m", 0.03), speed = get("speed_m_s", 0.01);
  const double angle_deg = get("angle_deg", type == 'D' ? 30.0 : -30.0), speed_deg = get("speed_deg_s", 12.0);
  if ((type == 'A' || type == 'B') && (!(dir.norm() > 1e-9) || !dir.allFinite())) return refuse("the direction is zero");
  if ((type == 'A' || type == 'B') && !(distance > 0.0 && distance <= 0.3)) {
    return refuse("distance " + std::to_string(distance * 1e3) + " mm is not in (0, 300] mm");
  }
  if ((type == 'A' || type == 'B') && !(speed > 0.0 && speed <= 0.1)) {
    return refuse("speed " + std::to_string(speed * 1e3) + " mm/s is not in (0, 100] mm/s");
  }
  if ((type == 'C' || type == 'D') && !(std::abs(angle_deg) > 0.0 && std::abs(angle_deg) <= 180.0)) {
    return refuse("angle " + std::to_string(angle_deg) + " deg is not in [-180, 0) or (0, 180]");
  }
  if ((type == 'C' || type == 'D') && !(speed_deg > 0.0 && speed_deg <= 45.0)) {
    return refuse("angular speed " + std::to_string(speed_deg) + " deg/s is not in (0, 45]");
  }
  // The target feature point: its index in the graph (the console's table);
  // without one, the last contact (C, E) or the fixture (D).
  std::optional<Eigen::Vector3d> target;
  if (values.count("target")) {
    const double t = values.at("target");
    const int n = static_cast<int>(graph.points().size());
    if (t != std::floor(t) || t < 0 || t >= n) {
      char shown[32];
      std::snprintf(shown, sizeof shown, "%g", t);
      return refuse(std::string("target feature point ") + shown + " does not exist (the graph has points 0 to " +
                    std::to_string(n - 1) + ")");
    }
    const FeaturePoint& fp = graph.points()[static_cast<std::size_t>(t)];
    const bool want_fixture = type == 'D';
    if (type == 'C' || type == 'D' || type == 'E') {
      if (want_fixture ? fp.cls != FeatureClass::kFullyConstrained
                       : (!fp.isContact() || fp.cls == FeatureClass::kFullyConstrained)) {
        return refuse("target feature point " + std::to_string(static_cast<int>(t)) + " is " +
                      std::string(toString(fp.cls)) + ", primitive " + std::string(1, type) + " needs " +
                      (want_fixture ? "a fixture (F)" : "a contact (U or B)"));
      }
    }
    target = fp.p_B;
  }
  switch (type) {
    case 'A': {
      CoordinatedMoveParams a;
      a.direction_B = dir;
      a.distance_m = distance;
      a.speed_m_s = speed;
      a.back_and_forth = static_cast<int>(get("back_and_forth", 0));
      a.tension_N = f_d;
      return std::make_unique<CoordinatedMove>(a);
    }
    case 'B': {
      SingleArmMoveParams b;
      b.mover = arm;
      b.direction_B = dir;
      b.distance_m = distance;
      b.speed_m_s = speed;
      b.back_and_forth = static_cast<int>(get("back_and_forth", 0));
      b.tension_N = f_d;
      b.stop_on_extra_force = false;
      return std::make_unique<SingleArmMove>(b);
    }
    case 'C':
    case 'E': {
      const auto c = target ? target : lastPoint(graph, false);
      if (!c) {
        *why = std::string("primitive ") + type + " needs a contact in the graph";
        return nullptr;
      }
      if (type == 'E') {
        AlignToPointParams e;
        e.arm = arm;
        e.target_B = *c;
        return std::make_unique<AlignToPoint>(e);
      }
      CircleAroundParams cp;
      cp.mover = arm;
      cp.center_B = *c;
      cp.angle_rad = angle_deg * kDeg;
      cp.angular_speed_rad_s = speed_deg * kDeg;
      cp.tension_N = f_d;
      return std::make_unique<CircleAround>(cp);
    }
    case 'D': {
      const auto c = target ? target : lastPoint(graph, true);
      if (!c) {
        *why = "primitive D needs a fixture in the graph";
        return nullptr;
      }
      CircleFixtureParams dp;
      dp.leader = arm;
      dp.center_B = *c;
      dp.angle_rad = angle_deg * kDeg;
      dp.angular_speed_rad_s = speed_deg * kDeg;
      dp.tension_leader_N = dp.tension_follower_N = f_d;
      return std::make_unique<CircleFixture>(dp);
    }
    default:
      *why = std::string("unknown primitive '") + type + "'";
      return nullptr;
  }
}

}  // namespace capstan::engine
