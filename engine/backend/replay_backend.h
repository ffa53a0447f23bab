#pragma once

#include "engine/backend/backend.h"
#include "engine/io/run_log.h"

#include <atomic>
#include <cstddef>

namespace capstan::engine {

/// Plays a recorded run (a Capstan run log, engine/io/run_log.h) back
/// through the engine: read() returns the recorded measurement of the
/// current tick, write() moves to the next one (the command is counted, not
/// executed), so estimation, classification and the pipeline's decisions
/// are re-run offline, with the recording's params or others. After the
/// last row read() reports kStopped ("end of the recording").
class ReplayBackend : public Backend {
 public:
  explicit ReplayBackend(RecordedRun run);

  BackendCapabilities capabilities() const override;
  Measurement read() override;
  void write(const Command& command) override;
  void stop() override;

  /// The timeline: ticks in the recording, the current one, and a jump
  /// (the caller restarts the engine when it seeks backwards).
  std::size_t size() const { return run_.ticks.size(); }
  std::size_t position() const { return position_; }
  void seek(std::size_t tick);
  double duration_s() const { return run_.ticks.back().t_s - run_.ticks.front().t_s; }
  const RecordedRun& recording() const { return run_; }

 private:
  RecordedRun run_;
  std::atomic<std::size_t> position_{0};
  bool stopped_ = false;
};

}  // namespace capstan::engine
