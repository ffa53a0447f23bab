#include "engine/model/slack_span.h"

#include <algorithm>
#include <cmath>

namespace capstan::engine {

std::optional<Eigen::Vector3d> slackSpanPull(const Eigen::Vector3d& p_gripper, const Eigen::Vector3d& p_end,
                                             double length_m, double rho_g_N_per_m) {
  if (!p_gripper.allFinite() || !p_end.allFinite() || !(length_m > 0.0) || !(rho_g_N_per_m > 0.0) ||
      !std::isfinite(length_m) || !std::isfinite(rho_g_N_per_m)) {
    return std::nullopt;
  }
  const Eigen::Vector3d d = p_end - p_gripper;
  const double h = std::hypot(d.x(), d.y()), v = d.z();
  if (d.norm() >= length_m) return std::nullopt;
  constexpr double kVertical_m = 1e-4;
  if (h < kVertical_m) {
    const double carried_m = std::clamp(0.5 * (length_m - v), 0.0, length_m);
    return Eigen::Vector3d(0.0, 0.0, -rho_g_N_per_m * carried_m);
  }
  // The catenary z = a cosh((x - x0) / a) + c through (0, 0) and (h, v)
  // with arc length L: sqrt(L^2 - v^2) = 2 a sinh(h / 2a), so with
  // s = h / 2a, sinh(s) / s = sqrt(L^2 - v^2) / h (> 1: slack). Bisection:
  // sinh(s) / s rises from 1 at s = 0; at s = 40 it is 3e15, beyond any
  // DLO a gripper holds.
  const double ratio = std::sqrt(length_m * length_m - v * v) / h;
  double lo = 1e-9, hi = 40.0;
  for (int k = 0; k < 200 && hi - lo > 1e-13 * hi; ++k) {
    const double mid = 0.5 * (lo + hi);
    (std::sinh(mid) / mid < ratio ? lo : hi) = mid;
  }
  const double s = 0.5 * (lo + hi), a = h / (2.0 * s);
  // The vertex at x0 = h / 2 - a atanh(v / L); the slope at the gripper is
  // sinh(-x0 / a), the tension's horizontal part H = rho g a.
  const double x0 = 0.5 * h - a * std::atanh(v / length_m);
  const double H = rho_g_N_per_m * a;
  const Eigen::Vector3d toward(d.x() / h, d.y() / h, 0.0);
  return H * toward + Eigen::Vector3d(0.0, 0.0, H * std::sinh(-x0 / a));
}

}  // namespace capstan::engine
