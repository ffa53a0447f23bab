#pragma once

#include "engine/run/engine_command.h"
#include "engine/snapshot.h"

#include <optional>

#include <functional>
#include <vector>

namespace capstan::ui {

/// What the console shows of one engine tick: a copy, owned by the GUI.
struct ConsoleState {
  engine::Snapshot snapshot;
  engine::DloGraph graph;
  std::vector<engine::PipelineEvent> events;      ///< new since the last state taken.
  std::string pipeline_state;                     ///< "" when no pipeline runs.
  bool has_estimate = false;                      ///< a contact is being estimated.
  int estimate_point_id = -1;                     ///< the graph point it estimates (-1 none).
  Eigen::Vector3d estimate = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  Eigen::Vector3d eigenvalues = Eigen::Vector3d::Zero();
  bool has_truth = false;
  Eigen::Vector3d truth = Eigen::Vector3d::Zero(); ///< ground truth of the active contact (sim).
  double tick_rate_hz = 0.0;                      ///< engine ticks per wall second.
  double real_time_factor = 0.0;                  ///< simulated seconds per wall second.
  long deadline_misses = 0;                       ///< ticks that took longer than their period.
  std::string backend;                            ///< "sim", "hardware", "replay".
  bool has_timeline = false;                      ///< replay: the timeline below is valid.
  double timeline_s = 0.0;                        ///< replay: where the playback is [s from the start].
  double timeline_duration_s = 0.0;               ///< replay: the recording's length [s].
  long timeline_epoch = 0;                        ///< bumped at every seek: the plots start over.
  std::string recording;                          ///< the run log being written ("" none).
};

/// Copies what the console shows of a tick's snapshot into `out` (events
/// apart), with the active estimate's truth element where the evaluation's
/// scorer has one, and the rates the caller measured.
void fillConsoleState(const engine::Snapshot& snapshot, const std::optional<Eigen::Vector3d>& truth_B,
                      double tick_rate_hz, double rtf, long misses, ConsoleState* out);

/// What the pipeline is doing now, in words: its phase (and search leg), the
/// state's own words, and the contact being estimated with the filter's
/// largest eigenvalue against T_v, e.g. "search, leg 2 of 3: search back and
/// forth (A); estimating contact 2: largest eigenvalue 6.1 mm^2, bound 4 mm^2".
std::string describePipeline(const engine::Snapshot& snapshot);

/// How the GUI talks to the engine running on its own thread (DESIGN.md):
/// it takes snapshots and posts commands, applied at the start of the next
/// tick; the e-stop is an atomic checked every tick.
class ConsoleBridge {
 public:
  virtual ~ConsoleBridge() = default;
  /// The latest state, if a new one was published since the last call.
  virtual bool take(ConsoleState* out) = 0;
  /// Queues a command, applied on the engine thread before the next tick.
  virtual void post(const engine::EngineCommand& command) = 0;
  virtual void setEstop(bool on) = 0;
  virtual void setSpeed(double factor) = 0;
  virtual void setPaused(bool paused) = 0;
  /// While paused: one tick (and the commands posted before it).
  virtual void step() {}
  /// Replay: jump to a time of the recording (the engine re-runs up to it).
  void seek(double t_s) {
    engine::EngineCommand c;
    c.kind = engine::EngineCommand::Kind::kSeek;
    c.t_s = t_s;
    post(c);
  }
  /// Hardware: release a latched backend fault (watchdog, force limit).
  void resetFault() {
    engine::EngineCommand c;
    c.kind = engine::EngineCommand::Kind::kResetFault;
    post(c);
  }
  /// Hardware: ask both Net F/T boxes to zero their reading.
  void biasSensors() {
    engine::EngineCommand c;
    c.kind = engine::EngineCommand::Kind::kBiasSensors;
    post(c);
  }
};

}  // namespace capstan::ui
