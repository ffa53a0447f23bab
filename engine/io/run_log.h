#pragma once

#include "engine/core/types.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace capstan::engine {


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
  /// What the engine was told of a simulated cell: "operator" (drawn with
  /// the seed) or "perfect"; logs written before it were "perfect".
  std::string knowledge = "perfect";
  std::vector<std::string> expected_obstacles;  ///< scored obstacles (scenario's `expected`).
  /// The static part of each ground-truth element (name, class, geometry);
  /// its per-tick part is in the CSV. Empty without truth.
  std::vector<ContactTruth> truth;
};

/// The run log's column names, shared by its writer and its reader.
namespace run_log_columns {
extern const char* const kArms[2];     ///< "R", "L".
extern const char* const kWrench[6];
extern const char* const kPose[7];
extern const char* const kTwist[6];
constexpr int kJoints = 7;
/// A CSV field quoted as the writer quotes it (inner quotes become ').
std::string quoted(const std::string& s);
}  // namespace run_log_columns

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
