#include "ui/console_bridge.h"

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

}  // namespace capstan::ui
