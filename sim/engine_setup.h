#pragma once

#include "engine/engine.h"
#include "engine/io/run_log.h"
#include "sim/scenario.h"

namespace capstan::sim {

/// The engine configuration for running on a scenario's simulated cell: the
/// params, the wrists' tool calibration and bias as the scenario's sensors
/// have them (a calibrated cell), the scenario's tension and workspace limits,
/// and the cable's mass per length in the model.
engine::EngineConfig engineConfig(const Scenario& scenario, const engine::Params& params);

/// What a run log on a scenario's simulated cell says of itself: backend
/// "sim", its rate, the scenario (name, file, seed, expected obstacles) and
/// the truth elements as the backend reports them now.
engine::RunLogMeta runLogMeta(const Scenario& scenario, engine::Backend& backend);

}  // namespace capstan::sim
