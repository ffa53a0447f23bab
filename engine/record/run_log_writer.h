#pragma once

#include "engine/io/run_log.h"
#include "engine/io/tick_block.h"
#include "engine/record/mcap_writer.h"
#include "engine/snapshot.h"

#include <Eigen/Core>

#include <fstream>
#include <map>
#include <string>

namespace capstan::engine {

/// The log of one run: `<base>.mcap` (docs/reference.md "Run logs"),
/// zstd-compressed chunks:
///
/// - /ticks: every tick, in protobuf blocks of 0.2 s (engine/io/tick_block.h,
///   chunks of their own): the measurement replay needs, the engine's
///   outputs export-csv writes, the truth; what readMcapRunLog reads;
/// - at 10 Hz, JSON with a JSON Schema each (units and frames in the
///   fields' descriptions), for a tool to plot:
///   /wrist/right/wrench, /wrist/left/wrench: the raw sensor wrench in {S}
///   and the compensated DLO force and torque on the gripper in {B};
///   /arm/right/joints, /arm/left/joints: positions and commanded
///   velocities; /arm/right/poses, /arm/left/poses: the TCP pose and twist
///   in {B}; /command; /estimate: the active estimate (p, P, eigenvalues,
///   the monitor's state, T_v, its error against the truth); /pipeline: the
///   pipeline's and the primitive's state, the end tensions; /truth
///   (simulation);
/// - /backend/status (on change); /events and /log (foxglove.Log);
/// - /graph: the semantic graph (graphJsonString) at 2 Hz and on events;
/// - /scene (foxglove.SceneUpdate, 10 Hz and on events): the table and the
///   obstacles (once a second), the cable, the feature points by class with
///   labels, their covariance ellipsoids, the edges coloured by tension;
///   /tf (foxglove.FrameTransforms, 10 Hz): base -> tcp_right, tcp_left,
///   sensor_right, sensor_left.
///
/// The run's meta data is the `capstan` metadata record (format
/// "capstan-run-log 3").
class RunLogWriter {
 public:
  /// Opens `<base>.mcap`. False with error set.
  bool open(const std::string& base, const RunLogMeta& meta, std::string& error);
  ~RunLogWriter() { close(); }
  bool isOpen() const { return mcap_.isOpen(); }
  /// One tick: the snapshot, and the active estimate's error against the
  /// truth [mm] (NaN none: what the evaluation's scorer says).
  void write(const Snapshot& snapshot, const Eigen::Vector3d& error_mm);
  /// Writes the last block, the summary and the footer. Idempotent.
  void close();
  const std::string& path() const { return path_; }
  std::uint64_t bytesWritten() const { return mcap_.bytesWritten(); }

 private:
  static constexpr double kBlocksPerSecond = 5.0;  // /ticks: 50 ticks a block at 250 Hz
  static constexpr double kDisplayHz = 10.0;       // the JSON channels a tool plots
  static constexpr double kChunkSeconds = 2.0;     // a run killed mid-way loses at most this much
  static constexpr int kZstdLevel = 6;             // on the writer's thread: 8 % smaller than 3, no tick waits
  void appendTick(const Snapshot& s, const Eigen::Vector3d& error_mm);
  void flushBlock();
  void writeScene(const Snapshot& s, std::uint64_t t_ns, bool with_cell);
  void writeFrames(const Snapshot& s, std::uint64_t t_ns);
  mcap::Writer mcap_;
  std::string path_;
  RunLogMeta meta_;
  std::map<std::string, std::uint16_t> ch_;
  long ticks_ = 0;
  tick_block::Block block_;
  std::uint16_t ticks_channel_ = 0;
  std::uint64_t block_t_ns_ = 0;
  long block_ticks_ = 50, display_every_ = 25;
  Eigen::Index joints_[2] = {7, 7};
  int last_status_ = -1;
  std::string last_status_text_;
  double max_tension_N_ = 6.0;
};

/// The CSV form of a run log (`capstan-run export-csv`): one row per tick,
/// time first, that PlotJuggler opens as it is, and its `.meta.json` beside
/// it (loadRunLog reads both back). Numbers with 12 significant digits.
class CsvRunLogWriter {
 public:
  /// Opens `<base>.csv` and writes `<base>.meta.json`. False with error set.
  bool open(const std::string& base, const RunLogMeta& meta, std::string& error);
  void writeRow(const RunLogRow& row);
  void close() { csv_.close(); }

 private:
  std::ofstream csv_;
  std::size_t truth_count_ = 0;
};

/// `capstan-run export-csv`: the MCAP run log `mcap_file` as `<csv_base>.csv`
/// and `.meta.json` (today's columns). False with error set (a damaged log:
/// the reader's message; a truncated one is exported up to its last whole
/// chunk and `error` says so, returning true).
bool exportRunLogCsv(const std::string& mcap_file, const std::string& csv_base, std::string& error);


}  // namespace capstan::engine
