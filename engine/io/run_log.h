#pragma once

#include "engine/backend/backend.h"

#include <Eigen/Core>

#include <fstream>
#include <string>
#include <vector>

namespace capstan::engine {

struct Snapshot;

/// What a recording says about itself, in `<base>.meta.json` beside the CSV.
struct RunLogMeta {
  std::string backend = "sim";          ///< the backend that ran: sim, hardware, replay.
  double control_rate_hz = 250.0;
  std::string scenario;                 ///< scenario name ("" on hardware).
  std::string scenario_file;            ///< the file it came from, for replay ("" none).
  std::string hw_config_file;           ///< hardware runs: the cell's YAML.
  unsigned seed = 0;
  /// The pipeline that ran (what a replay re-runs unless told otherwise);
  /// logs written before these were recorded ran two-sensor and search.
  std::string estimator = "two-sensor";
  std::string motion = "search";
  std::vector<std::string> expected_obstacles;  ///< scored obstacles (scenario's `expected`).
  /// The static part of each ground-truth element (name, class, geometry);
  /// its per-tick part is in the CSV. Empty without truth.
  std::vector<ContactTruth> truth;
};

/// The log of one run: one CSV row per engine tick, time first, that
/// PlotJuggler opens as it is, carrying everything the engine read (the
/// Measurement: wrenches, poses, joints, twists, sensor frames, status and,
/// in sim, the ground truth), so `--backend replay` can run the engine on
/// it again. Numbers are written with 12 significant digits.
class RunLogWriter {
 public:
  /// Opens `<base>.csv` and writes `<base>.meta.json`. False with error set.
  bool open(const std::string& base, const RunLogMeta& meta, std::string& error);
  bool isOpen() const { return csv_.is_open(); }
  /// One row after a tick: the snapshot's measurement and outputs, its
  /// graph's end tensions, its active estimate and its events; the error
  /// against the truth [mm] (NaN none: what the evaluation's scorer says).
  void write(const Snapshot& snapshot, const Eigen::Vector3d& error_mm);
  void close() { csv_.close(); }

 private:
  std::ofstream csv_;
  std::size_t truth_count_ = 0;
};

/// A recording read back: its meta data and the measurement of every tick.
struct RecordedRun {
  std::string file;
  RunLogMeta meta;
  std::vector<Measurement> ticks;
};

/// Reads `<base>.csv` (and its `.meta.json`). Throws ConfigError naming the
/// file, the line and the column for a missing column, a cell that is not a
/// number, or a row of the wrong width.
RecordedRun loadRunLog(const std::string& csv_file);

}  // namespace capstan::engine
