#include "ui/console_bridge.h"

namespace capstan::ui {

void fillConsoleState(engine::Engine& engine, double tick_rate_hz, double rtf, long misses, ConsoleState* out) {
  const engine::Snapshot& snap = engine.snapshot();
  out->snapshot = snap;
  out->graph = engine.graph();
  out->tick_rate_hz = tick_rate_hz;
  out->real_time_factor = rtf;
  out->deadline_misses = misses;
  out->has_estimate = false;
  out->estimate_point_id = -1;
  out->has_truth = false;
  out->pipeline_state.clear();
  if (engine::Pipeline* p = engine.pipeline()) {
    out->pipeline_state = p->stateName();
    if (const engine::ContactRecord* a = p->active()) {
      out->has_estimate = true;
      out->estimate_point_id = a->point_id;
      out->estimate = a->estimate_B;
      out->covariance = a->covariance_m2;
      out->eigenvalues = p->estimator().eigenvalues();
      const auto& contacts = snap.measurement.truth.contacts;
      if (a->truth_index >= 0 && a->truth_index < static_cast<int>(contacts.size())) {
        out->has_truth = true;
        out->truth = contacts[a->truth_index].contact_mean_B;
      }
    }
  }
}

}  // namespace capstan::ui
