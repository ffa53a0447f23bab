#include "eval/strict_score.h"

#include <algorithm>
#include <map>
#include <set>
#include <tuple>

namespace capstan::eval {

std::string_view toString(FailureMode m) {
  switch (m) {
    case FailureMode::kMissed: return "missed";
    case FailureMode::kExtra: return "extra";
    case FailureMode::kMisclassified: return "misclassified";
    case FailureMode::kNotConverged: return "not_converged";
    case FailureMode::kPipelineFailed: return "pipeline_failed";
    case FailureMode::kTimedOut: return "timed_out";
  }
  return "?";
}

bool RunVerdict::has(FailureMode m) const {
  return std::any_of(failures.begin(), failures.end(), [m](const Failure& f) { return f.mode == m; });
}

double distanceToElement(const Eigen::Vector3d& p, const engine::ContactTruth& e) {
  if (e.surface_radius_m > 0.0) {
    return std::abs((p.head<2>() - e.surface_axis_point_B.head<2>()).norm() - e.surface_radius_m);
  }
  return (p - e.surface_axis_point_B).norm();
}

RunVerdict judgeRun(bool pipeline_ok, bool timed_out, const std::string& failure,
                    const std::vector<std::string>& expected_obstacles, const engine::GroundTruth& truth,
                    const engine::DloGraph& graph, const std::vector<engine::ContactRecord>& records,
                    const ContactScorer& scorer, const StrictOptions& options) {
  RunVerdict v;
  using F = FailureMode;
  if (timed_out) v.failures.push_back({F::kTimedOut, failure});
  else if (!pipeline_ok) v.failures.push_back({F::kPipelineFailed, failure.empty() ? "pipeline not done" : failure});
  // The expected elements, in truth order.
  std::vector<std::size_t> elements;
  for (std::size_t i = 0; i < truth.contacts.size(); ++i) {
    if (std::find(expected_obstacles.begin(), expected_obstacles.end(), truth.contacts[i].obstacle) !=
        expected_obstacles.end()) {
      elements.push_back(i);
    }
  }
  std::vector<const engine::FeaturePoint*> points;
  for (const auto& p : graph.points()) {
    if (p.isContact()) points.push_back(&p);
  }
  // Nearest pairs first, one to one, within the gate.
  const double gate = options.gate_m + truth.cable_radius_m;
  std::vector<std::tuple<double, std::size_t, std::size_t>> pairs;  // distance, element k, point m
  for (std::size_t k = 0; k < elements.size(); ++k) {
    for (std::size_t m = 0; m < points.size(); ++m) {
      const double d = distanceToElement(points[m]->p_B, truth.contacts[elements[k]]);
      if (d <= gate) pairs.emplace_back(d, k, m);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<int> point_of(elements.size(), -1), element_of(points.size(), -1);
  std::vector<double> dist(elements.size(), -1.0);
  for (const auto& [d, k, m] : pairs) {
    if (point_of[k] >= 0 || element_of[m] >= 0) continue;
    point_of[k] = static_cast<int>(m);
    element_of[m] = static_cast<int>(k);
    dist[k] = d;
  }
  // Per element: the match, its class, its errors.
  std::map<std::string, std::vector<int>> hook_js;  // obstacle -> matched B points' j
  std::map<std::string, int> hook_posts;
  for (std::size_t k = 0; k < elements.size(); ++k) {
    const engine::ContactTruth& t = truth.contacts[elements[k]];
    ElementResult r;
    r.obstacle = t.obstacle;
    r.element = t.element;
    r.true_class = t.cls;
    r.true_j = t.bilateral_index;
    if (t.cls == engine::FeatureClass::kBilateral) ++hook_posts[t.obstacle];
    const std::string who = t.obstacle + "/" + t.element;
    if (point_of[k] < 0) {
      v.failures.push_back({F::kMissed, who + ": no point within " + std::to_string(gate * 1e3).substr(0, 4) + " mm"});
      v.elements.push_back(r);
      continue;
    }
    const engine::FeaturePoint& p = *points[point_of[k]];
    r.matched = true;
    r.point_id = p.id;
    r.cls = p.cls;
    r.j = p.bilateral_index;
    r.converged = p.converged;
    r.distance_m = dist[k];
    r.estimate_B = p.p_B;
    if (!p.converged) v.failures.push_back({F::kNotConverged, who + ": point " + std::to_string(p.id) + " never converged"});
    if (p.cls != t.cls) {
      v.failures.push_back({F::kMisclassified, who + ": " + std::string(engine::toString(p.cls)) + ", is " +
                                                   std::string(engine::toString(t.cls))});
    } else if (p.cls == engine::FeatureClass::kBilateral) {
      hook_js[t.obstacle].push_back(p.bilateral_index);
    }
    for (const auto& rec : records) {
      if (rec.point_id != p.id) continue;
      if (const ContactScore* s = scorer.find(rec.key)) {
        using T = ContactScore::Truth;
        r.error_surface_m = s->meanAbsErrorM(elements[k], T::kSurface, truth);
        r.error_centre_m = s->meanAbsErrorM(elements[k], T::kCentreLine, truth);
        r.error_axis_m = s->meanAbsErrorM(elements[k], T::kAxis, truth);
        r.error_running_m = s->meanAbsErrorM(elements[k], T::kRunningCentre, truth);
      }
      break;
    }
    v.elements.push_back(r);
  }
  // A hook's points are j = 1..n, each once.
  for (const auto& [obstacle, js] : hook_js) {
    std::set<int> seen(js.begin(), js.end());
    const int n = hook_posts[obstacle];
    const bool ok = static_cast<int>(seen.size()) == static_cast<int>(js.size()) && *seen.begin() >= 1 &&
                    *seen.rbegin() <= n;
    if (!ok) v.failures.push_back({F::kMisclassified, obstacle + ": its points' j are not 1.." + std::to_string(n)});
  }
  for (std::size_t m = 0; m < points.size(); ++m) {
    if (element_of[m] >= 0) continue;
    ++v.extra_points;
    const Eigen::Vector3d& p = points[m]->p_B;
    char buf[160];
    std::snprintf(buf, sizeof buf, "point %d (%s) at [%.1f %.1f %.1f] mm matches no expected contact", points[m]->id,
                  std::string(engine::toString(points[m]->cls)).c_str(), p.x() * 1e3, p.y() * 1e3, p.z() * 1e3);
    v.failures.push_back({F::kExtra, buf});
  }
  v.success = v.failures.empty();
  return v;
}

}  // namespace capstan::eval
