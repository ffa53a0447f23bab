#pragma once

#include "engine/backend/backend.h"
#include "engine/engine.h"

#include <functional>
#include <vector>

namespace capstan::engine {

/// Something that reads each tick's Snapshot: the run log, the evaluation's
/// scorer, the console bridge, the terminal's event printer. An observer
/// reads only the snapshot, never the engine.
class RunObserver {
 public:
  virtual ~RunObserver() = default;
  virtual void onSnapshot(const Snapshot& snapshot) = 0;
};

/// An observer that calls a function (a printer, a window's hook).
class CallbackObserver : public RunObserver {
 public:
  explicit CallbackObserver(std::function<void(const Snapshot&)> f) : f_(std::move(f)) {}
  void onSnapshot(const Snapshot& snapshot) override {
    if (f_) f_(snapshot);
  }

 private:
  std::function<void(const Snapshot&)> f_;
};

/// The one run loop's step, used by every executable (the console's engine
/// thread, capstan-run pipeline / eval / replay / script / demo, the
/// hardware and replay runs) and the tests: one engine tick against the
/// backend, then its Snapshot handed to each observer in the order they
/// were added (an observer that reads another's result, as the log reads
/// the scorer's error, is added after it).
class RunDriver {
 public:
  RunDriver(Engine& engine, Backend& backend) : engine_(engine), backend_(backend) {}
  /// Observers are not owned and must outlive the driver's ticks.
  void addObserver(RunObserver& observer) { observers_.push_back(&observer); }
  void removeObserver(RunObserver& observer);
  /// One tick; the observers see its snapshot. Never throws (Engine::tick
  /// does not; an observer that throws is the caller's bug).
  const Snapshot& tick();
  /// One tick the observers do not see (a replay seeking forward).
  const Snapshot& tickUnobserved() { return engine_.tick(backend_); }
  Engine& engine() { return engine_; }
  Backend& backend() { return backend_; }

 private:
  Engine& engine_;
  Backend& backend_;
  std::vector<RunObserver*> observers_;
};

}  // namespace capstan::engine
