#include "app/cell_scene.h"

namespace capstan::app {

widgets::SceneData cellScene(const sim::Scenario& sc) {
  widgets::SceneData d;
  for (const auto& o : sc.obstacles) {
    for (const sim::PostSpec& p : sim::obstaclePosts(o)) {
      d.posts.push_back({Eigen::Vector3d(p.xy_m.x(), p.xy_m.y(), 0.0), o.radius_m, o.height_m});
    }
    if (o.type == sim::ObstacleSpec::Type::kFixture) {
      d.fixtures.push_back({o.clamp_B_m - Eigen::Vector3d(0, 0, 0.01), Eigen::Vector3d(0.03, 0.03, 0.02)});
    }
  }
  return d;
}

}  // namespace capstan::app
