#pragma once

#include "engine/config/params.h"
#include "engine/pipeline/contact_record.h"
#include "runner/pipeline_run.h"
#include "sim/engine_setup.h"
#include "sim/scenario.h"

#include <string>

namespace capstan::sim {

/// Runs the whole pipeline once on a scenario (its noise seeded with `seed`),
/// writing `<out_dir>/<scenario>_seed<seed>.mcap` (the MCAP run log, time
/// first: PlotJuggler opens it) and `..._summary.json` when out_dir is not
/// empty. max_sim_s bounds the run. The engine is told `knowledge` of the
/// cell (operatorKnowledge with the run's seed).
runner::RunResult runPipeline(const Scenario& scenario, const engine::Params& params, unsigned seed,
                      engine::EstimatorKind estimator, const std::string& out_dir, double max_sim_s = 150.0,
                      Knowledge knowledge = Knowledge::kOperator);

}  // namespace capstan::sim
