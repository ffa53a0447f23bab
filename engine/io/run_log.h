#pragma once

#include "engine/core/types.h"

#include <Eigen/Core>

#include <limits>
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
  /// What the cell's 3D scene draws (the MCAP log's foxglove.SceneUpdate):
  /// its posts and fixtures. Empty on hardware.
  struct SceneObstacle {
    std::string name;
    bool fixture = false;
    Eigen::Vector3d position_B = Eigen::Vector3d::Zero();  ///< a post's axis at the table, a clamp point [m].
    double radius_m = 0.0, height_m = 0.0;
  };
  std::vector<SceneObstacle> obstacles;
  std::string params_yaml;              ///< the params the engine ran with ("" unknown).
  std::string version;                  ///< Capstan's version that wrote it.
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

/// One tick of a run log as its CSV has it (what `capstan-run export-csv`
/// writes from an MCAP log): the measurement and what the engine made of it.
struct RunLogRow {
  Measurement measurement;                                       ///< with its time t_s.
  double tension_R_N = 0.0, tension_L_N = 0.0;                   ///< the graph's end edges [N].
  Eigen::Vector3d p_hat_B = Eigen::Vector3d::Zero();             ///< the active estimate (0 none) [m].
  Eigen::Vector3d eigenvalues_m2 = Eigen::Vector3d::Zero();      ///< its P's eigenvalues [m^2].
  Eigen::Vector3d error_mm = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  std::string primitive, pipeline_state, events;                 ///< events: their kinds, "; " apart.
};

/// A recording read back: its meta data and the measurement of every tick.
struct RecordedRun {
  std::string file;
  RunLogMeta meta;
  std::vector<Measurement> ticks;
  /// False for an MCAP log that ends early (a run killed mid-way): the ticks
  /// are those of its whole chunks, and `recovery` says how much that is.
  bool complete = true;
  std::string recovery;
};

/// Reads a run log: `<base>.mcap` (readMcapRunLog) or `<base>.csv` with its
/// `.meta.json`. Throws ConfigError naming the file, the line and the column
/// for a missing column, a cell that is not a number, or a row of the wrong
/// width (CSV), or the byte offset of a damaged record (MCAP).
RecordedRun loadRunLog(const std::string& file);

/// An MCAP run log read back: its meta data (the `capstan` metadata record)
/// and every tick's row, joined from its channels by log time.
struct McapRunLog {
  RunLogMeta meta;
  std::vector<RunLogRow> rows;
  bool complete = true;
  std::string recovery;
};
McapRunLog readMcapRunLog(const std::string& file);

}  // namespace capstan::engine
