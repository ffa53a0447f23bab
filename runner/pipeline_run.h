#pragma once

#include "engine/backend/backend.h"
#include "engine/engine.h"
#include "engine/config/params.h"
#include "engine/io/run_log.h"
#include "eval/contact_scorer.h"
#include "eval/strict_score.h"

#include <array>
#include <string>
#include <vector>

namespace capstan::runner {

using eval::ScoredContact;

/// The outcome of one pipeline run on any backend.
struct RunResult {
  std::string scenario;
  unsigned seed = 0;
  bool pipeline_ok = false;
  std::string failure;
  double sim_s = 0.0, wall_s = 0.0;
  bool timed_out = false;                 ///< the pipeline did not finish within RunSetup::max_s.
  /// One per expected truth element, in scenario order, each with the
  /// contact whose estimate was nearest it at convergence (the association
  /// before strict scoring; kept beside it for the Fig. 6 table).
  std::vector<ScoredContact> contacts;
  /// Strict scoring of the final graph (where the backend has a truth).
  bool judged = false;
  eval::RunVerdict verdict;
  std::vector<engine::PipelineEvent> events;
  std::string graph_json;
  /// Per tick: t [s] and the active estimate's error against the truth per
  /// axis [mm] (NaN while nothing is estimated) — the paper's Figs. 7 and 8.
  std::vector<std::array<double, 4>> error_mm;
  std::string log_base;                   ///< the per-run files' path without extension ("" none).
};

/// How to run and log a pipeline run on any backend.
struct RunSetup {
  engine::RunLogMeta meta;               ///< what the log says of itself (backend, scenario, truth, expected).
  engine::Params params;                 ///< as used (written to the summary).
  engine::EstimatorKind estimator = engine::EstimatorKind::kTwoSensor;
  std::string out_dir;                   ///< "" writes nothing.
  std::string suffix;                    ///< appended to the files' base name ("_replay").
  double max_s = 150.0;                  ///< backend time bound [s].
  double startup_s = 10.0;               ///< wall time a starting backend may take to deliver [s].
};

/// Runs the whole pipeline once on a backend (the simulated cell, the real
/// robot, a replay) with the one engine tick: writes the run log
/// (`<out_dir>/<scenario>_seed<seed><suffix>.mcap`) and
/// `..._summary.json`, and scores the contacts against the ground truth
/// when the backend has one.
RunResult runPipelineOn(engine::Backend& backend, const engine::EngineConfig& config, const RunSetup& setup);

/// The pipeline a recording ran (its meta's estimator and motion), for a
/// replay that is not told otherwise: sets params.pipeline.motion and
/// returns the estimator. Throws ConfigError naming the log for a value it
/// does not know.
engine::EstimatorKind recordedPipeline(const engine::RunLogMeta& meta, const std::string& log_file,
                                       engine::Params& params);

}  // namespace capstan::runner
