#include "ui/console_bridge.h"

#include <cstdio>

namespace capstan::ui {

void fillConsoleState(const engine::Snapshot& snap, const std::optional<Eigen::Vector3d>& truth_B,
                      double tick_rate_hz, double rtf, long misses, ConsoleState* out) {
  out->snapshot = snap;
  out->graph = snap.graph;
  out->tick_rate_hz = tick_rate_hz;
  out->real_time_factor = rtf;
  out->deadline_misses = misses;
  out->has_estimate = false;
  out->estimate_point_id = -1;
  out->has_truth = false;
  out->pipeline_state = snap.pipeline_running ? snap.pipeline_state : "";
  if (snap.pipeline_running && snap.estimate.valid) {
    out->has_estimate = true;
    out->estimate_point_id = snap.estimate.point_id;
    out->estimate = snap.estimate.p_B;
    out->covariance = snap.estimate.P_m2;
    out->eigenvalues = snap.estimate.eigenvalues_m2;
    if (truth_B) {
      out->has_truth = true;
      out->truth = *truth_B;
    }
  }
}

std::string describePipeline(const engine::Snapshot& s) {
  if (!s.pipeline_running) return "no pipeline";
  const engine::PipelineProgress& g = s.pipeline_progress;
  std::string out = engine::toString(g.phase);
  if (g.legs > 0) out += ", leg " + std::to_string(g.leg) + " of " + std::to_string(g.legs);
  if (!s.pipeline_state.empty() && s.pipeline_state != out) out += ": " + s.pipeline_state;
  if (s.estimate.valid) {
    int number = 0;  // the contact's place among those the pipeline keeps, 1-based
    for (std::size_t k = 0; k < s.contacts.size(); ++k) {
      if (s.contacts[k].key == s.estimate.key) number = static_cast<int>(k) + 1;
    }
    if (number == 0) number = static_cast<int>(s.contacts.size()) + 1;
    const char* what = s.estimate.held ? "holding at" : s.estimate.converged ? "converged on" : "estimating";
    char buf[160];
    std::snprintf(buf, sizeof buf, "; %s contact %d: largest eigenvalue %.2g mm^2, bound %.2g mm^2", what, number,
                  s.estimate.eigenvalues_m2.maxCoeff() * 1e6, s.estimate.bound_m2 * 1e6);
    out += buf;
  }
  return out;
}

}  // namespace capstan::ui
