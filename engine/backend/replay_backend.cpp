#include "engine/backend/replay_backend.h"

namespace capstan::engine {

ReplayBackend::ReplayBackend(RecordedRun run) : run_(std::move(run)) {}

BackendCapabilities ReplayBackend::capabilities() const {
  BackendCapabilities c;
  c.name = "replay";
  c.control_rate_hz = run_.meta.control_rate_hz;
  c.ground_truth = !run_.meta.truth.empty();
  c.joint_velocity = true;
  c.cartesian_twist = true;
  c.realtime = false;
  return c;
}

Measurement ReplayBackend::read() {
  const std::size_t i = position_;
  if (stopped_ || i >= run_.ticks.size()) {
    Measurement m = run_.ticks.back();
    m.status = BackendStatus::kStopped;
    m.status_text = stopped_ ? "stopped" : "end of the recording";
    return m;
  }
  return run_.ticks[i];
}

void ReplayBackend::write(const Command&) {
  if (position_ < run_.ticks.size()) ++position_;
}

void ReplayBackend::stop() { stopped_ = true; }

void ReplayBackend::seek(std::size_t tick) {
  position_ = tick < run_.ticks.size() ? tick : run_.ticks.size();
  stopped_ = false;
}

}  // namespace capstan::engine
