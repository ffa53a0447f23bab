#pragma once

#include "engine/backend/backend.h"
#include "engine/backend/replay_backend.h"
#include "engine/record/run_log_writer.h"
#include "engine/engine.h"
#include "engine/run/run_driver.h"
#include "eval/contact_scorer.h"
#include "runner/run_observers.h"
#include "ui/console_bridge.h"

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

namespace capstan::app {

/// Runs the engine tick on its own thread against a backend (DESIGN.md
/// "Threads"): paced to the backend's control rate times the speed factor
/// for a simulator, publishing a ConsoleState per tick for the GUI to take,
/// applying posted commands at the start of the next tick. The e-stop is an
/// atomic read by the engine every tick.
class EngineRunner : public ui::ConsoleBridge {
 public:
  EngineRunner(engine::Engine& engine, engine::Backend& backend);
  ~EngineRunner() override;
  void start();
  void stop();

  bool take(ui::ConsoleState* out) override;
  void post(const engine::EngineCommand& command) override;
  void setEstop(bool on) override { engine_.setEstop(on); }
  void setSpeed(double factor) override { speed_.store(factor); }
  void setPaused(bool paused) override { paused_.store(paused); }
  void step() override { steps_.fetch_add(1); }

  /// Records every tick to `<base>.mcap` (the MCAP run log) from the next tick
  /// on: the run log that `--backend replay` plays. False with error set.
  bool record(const std::string& base, const engine::RunLogMeta& meta, std::string& error);
  /// The engine thread runs at real-time priority (SCHED_FIFO).
  bool realtime() const { return realtime_; }
  /// Whether the process's memory is locked (mlockall; with real-time priority).
  bool memoryLocked() const { return memory_locked_; }
  /// Replay: start the pipeline at tick 0 and after every seek.
  /// Replay: run the pipeline (of this estimator) on the recording, again after a seek back.
  void setReplayPipeline(bool on, engine::EstimatorKind kind = engine::EstimatorKind::kTwoSensor) {
    replay_pipeline_ = on;
    replay_estimator_ = kind;
  }

 private:
  void loop();
  /// Applies one queued command on the engine thread.
  void apply(const engine::EngineCommand& c);
  void seekTo(double t_s);
  /// The console's observer: the state the GUI takes, and the run log.
  void publish(const engine::Snapshot& snap);

  engine::Engine& engine_;
  engine::Backend& backend_;
  std::thread thread_;
  std::atomic<bool> running_{false}, paused_{false}, released_{false};
  std::atomic<int> steps_{0};  // ticks asked for while paused
  std::atomic<double> speed_{1.0};
  std::mutex mutex_;  // guards commands_, state_, fresh_
  std::vector<engine::EngineCommand> commands_;
  engine::RunDriver driver_;
  eval::ContactScorer scorer_;      // the active estimate's truth (sim, replay of a sim run)
  engine::CallbackObserver publisher_;
  // Measured by the loop, read by publish() on the same thread.
  double tick_rate_ = 0.0, rtf_ = 0.0;
  long misses_ = 0;
  ui::ConsoleState state_;
  std::vector<engine::PipelineEvent> pending_events_;
  bool fresh_ = false;
  engine::ReplayBackend* replay_ = nullptr;  // the backend, when it is a replay
  bool replay_pipeline_ = false;
  engine::EstimatorKind replay_estimator_ = engine::EstimatorKind::kTwoSensor;
  long epoch_ = 0;
  bool realtime_ = false;
  bool memory_locked_ = false;
  engine::RunLogWriter log_;
  std::string log_base_;
};

}  // namespace capstan::app
