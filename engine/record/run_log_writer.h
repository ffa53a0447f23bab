#pragma once

#include "engine/io/run_log.h"
#include "engine/snapshot.h"

#include <Eigen/Core>

#include <fstream>
#include <string>

namespace capstan::engine {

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

}  // namespace capstan::engine
