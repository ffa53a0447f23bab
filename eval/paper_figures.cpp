#include "eval/paper_figures.h"

namespace capstan::eval {

std::optional<Eigen::Vector3d> paperSimulatedErrorMm(const std::string& config, int contact) {
  struct Row { const char* config; int contact; double x, y, z; };
  static constexpr Row kRows[] = {
      {"config1", 1, 0.6, 1.0, 0.4}, {"config1", 2, 2.1, 2.3, 0.2}, {"config2", 1, 1.1, 2.0, 0.9},
      {"config2", 2, 2.4, 2.7, 2.4}, {"config3", 1, 1.8, 3.1, 0.4}, {"config3", 2, 0.9, 2.9, 0.4},
      {"config3", 3, 2.0, 1.8, 0.3}, {"config3", 4, 1.6, 1.9, 0.2}, {"config4", 1, 5.1, 3.1, 2.0},
      {"config4", 2, 4.8, 2.9, 2.3}, {"config5", 1, 4.9, 4.2, 3.2}, {"config5", 2, 3.8, 3.2, 2.9},
  };
  for (const auto& r : kRows) {
    if (config == r.config && contact == r.contact) return Eigen::Vector3d(r.x, r.y, r.z);
  }
  return std::nullopt;
}

}  // namespace capstan::eval
