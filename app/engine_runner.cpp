#include "app/engine_runner.h"

#include "app/realtime.h"

#include "engine/hardware/hardware_backend.h"
#include "engine/pipeline/pipeline.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cmath>

namespace capstan::app {

EngineRunner::EngineRunner(engine::Engine& engine, engine::Backend& backend)
    : engine_(engine),
      backend_(backend),
      driver_(engine, backend),
      publisher_([this](const engine::Snapshot& s) { publish(s); }),
      replay_(dynamic_cast<engine::ReplayBackend*>(&backend)) {
  driver_.addObserver(scorer_);
  driver_.addObserver(publisher_);
}

bool EngineRunner::record(const std::string& base, const engine::RunLogMeta& meta, std::string& error) {
  const std::lock_guard<std::mutex> lock(mutex_);  // the engine thread writes under it too
  if (!log_.open(base, meta, error)) return false;
  log_base_ = base;
  return true;
}

void EngineRunner::seekTo(double t_s) {
  if (!replay_) return;
  const auto& ticks = replay_->recording().ticks;
  const double t0 = ticks.front().t_s;
  std::size_t target = 0;
  while (target < ticks.size() && ticks[target].t_s - t0 < t_s) ++target;
  if (target < replay_->position()) {
    // Backwards: the engine starts over and re-runs up to the target.
    replay_->seek(0);
    engine_.reset();
    scorer_.reset();
    if (replay_pipeline_) engine_.startPipeline(replay_estimator_);
  }
  // The skipped ticks are not news (their events included); the scorer
  // still sees them, so the truth of a contact converged meanwhile is known.
  while (replay_->position() < target) scorer_.onSnapshot(driver_.tickUnobserved());
  const std::lock_guard<std::mutex> lock(mutex_);
  ++epoch_;
  pending_events_.clear();
}

void EngineRunner::apply(const engine::EngineCommand& c) {
  using K = engine::EngineCommand::Kind;
  switch (c.kind) {
    case K::kSeek: seekTo(c.t_s); break;
    case K::kResetFault:
      if (auto* hw = dynamic_cast<hardware::HardwareBackend*>(&backend_)) hw->clearFault();
      break;
    case K::kBiasSensors:
      if (auto* hw = dynamic_cast<hardware::HardwareBackend*>(&backend_)) hw->biasSensors();
      break;
    default: engine::applyToEngine(c, engine_); break;
  }
}

EngineRunner::~EngineRunner() { stop(); }

void EngineRunner::start() {
  if (replay_ && replay_pipeline_ && replay_->position() == 0 && !engine_.pipeline()) {
    engine_.startPipeline(replay_estimator_);
  }
  const bool may_lock = !std::getenv("CAPSTAN_NO_MLOCK");
  running_ = true;
  released_ = false;
  thread_ = std::thread([this] {
    while (!released_) std::this_thread::sleep_for(std::chrono::milliseconds(1));  // until its priority is set
    loop();
  });
  // The control loop before the GUI and the renderer: real-time priority
  // when the process may have it (root, or CAP_SYS_NICE; RLIMIT_RTPRIO);
  // otherwise it runs at normal priority and the status bar counts the
  // deadlines it misses.
  realtime_ = makeRealtime(thread_.native_handle());
  // The software renderer's threads map and unmap all the time (ticks of 5
  // to 27 ms, 2 to 6 a run of configuration 1 in the console without the
  // lock). CAPSTAN_NO_MLOCK=1 turns it off.
  if (realtime_ && may_lock) memory_locked_ = lockMemory();
  released_ = true;
}

void EngineRunner::stop() {
  running_ = false;
  if (thread_.joinable()) thread_.join();
}

void EngineRunner::post(const engine::EngineCommand& command) {
  const std::lock_guard<std::mutex> lock(mutex_);
  commands_.push_back(command);
}

bool EngineRunner::take(ui::ConsoleState* out) {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (!fresh_) return false;
  *out = state_;
  out->events = std::move(pending_events_);
  pending_events_.clear();
  fresh_ = false;
  return true;
}

void EngineRunner::loop() {
  using clock = std::chrono::steady_clock;
  const engine::BackendCapabilities caps = backend_.capabilities();
  const double period = 1.0 / caps.control_rate_hz;
  auto next = clock::now();
  auto rate_t0 = clock::now();
  long rate_ticks = 0, misses = 0;
  double rate_sim0 = 0.0, tick_rate = 0.0, rtf = 0.0;
  while (running_) {
    if (paused_) {
      if (steps_.load() <= 0) {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        next = clock::now();
        continue;
      }
      steps_.fetch_sub(1);  // one tick, then paused again
      next = clock::now();
    } else {
      steps_.store(0);
    }
    std::vector<engine::EngineCommand> todo;
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      todo.swap(commands_);
    }
    for (const auto& c : todo) apply(c);
    const auto t_begin = clock::now();
    const engine::Snapshot& snap = driver_.tick();
    // A real-time backend (hardware) paces itself in read(); its speed is 1.
    const double wall_period = caps.realtime ? period : period / std::max(0.05, speed_.load());
    const double took = std::chrono::duration<double>(clock::now() - t_begin).count();
    if (took > wall_period) {
      ++misses;
      if (std::getenv("CAPSTAN_PROFILE")) {
        std::fprintf(stderr, "deadline miss: tick %ld took %.2f ms (t %.2f s, %s, %s, %zu commands before it)\n", snap.tick,
                     took * 1e3, snap.t_s, snap.pipeline_state.c_str(), snap.primitive.c_str(), todo.size());
      }
    }
    misses_ = misses;
    ++rate_ticks;
    const double since = std::chrono::duration<double>(clock::now() - rate_t0).count();
    if (since > 1.0) {
      tick_rate = rate_ticks / since;
      rtf = (snap.t_s - rate_sim0) / since;
      tick_rate_ = tick_rate;
      rtf_ = rtf;
      rate_t0 = clock::now();
      rate_ticks = 0;
      rate_sim0 = snap.t_s;
    }
    // Pace to the control rate times the speed factor (a simulator has no clock of its own).
    next += std::chrono::duration_cast<clock::duration>(std::chrono::duration<double>(wall_period));
    const auto now = clock::now();
    if (next > now) {
      std::this_thread::sleep_until(next);
    } else {
      if (now - next > std::chrono::milliseconds(100)) next = now;  // fell far behind: do not try to catch up
      // A simulator or a replay asked to run faster than it can is always
      // behind and would never sleep: a SCHED_FIFO thread that never sleeps
      // kept a core from Qt's painting threads and stalled the window for
      // seconds. It gives up 0.2 ms a tick (the real cell paces itself in
      // read() and is never here for long).
      if (!caps.realtime) std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  }
}

void EngineRunner::publish(const engine::Snapshot& snap) {
  const std::lock_guard<std::mutex> lock(mutex_);
  ui::fillConsoleState(snap, scorer_.activeTruthB(snap), tick_rate_, rtf_, misses_, &state_);
  pending_events_.insert(pending_events_.end(), snap.events.begin(), snap.events.end());
  state_.backend = backend_.capabilities().name;
  state_.recording = log_base_.empty() ? "" : log_base_ + ".mcap";
  if (replay_) {
    const auto& ticks = replay_->recording().ticks;
    state_.has_timeline = true;
    state_.timeline_duration_s = replay_->duration_s();
    const std::size_t i = std::min(replay_->position(), ticks.size() - 1);
    state_.timeline_s = ticks[i].t_s - ticks.front().t_s;
    state_.timeline_epoch = epoch_;
  }
  if (log_.isOpen()) log_.write(snap, scorer_.activeErrorMm(snap));
  fresh_ = true;
}

}  // namespace capstan::app
