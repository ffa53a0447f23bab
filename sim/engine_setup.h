#pragma once

#include "engine/cell_knowledge.h"
#include "engine/engine.h"
#include "engine/io/run_log.h"
#include "sim/scenario.h"

#include <optional>
#include <string>
#include <string_view>

namespace capstan::sim {

/// What the engine is told of a scenario's cell.
enum class Knowledge {
  /// What an operator of the real cell would know: the world's values off by
  /// errors drawn per seed from the scenario's `knowledge:` ranges, the
  /// cable beyond each grasp as measured whether or not a fixture holds it
  /// (finding that is the fixture check's job). The default.
  kOperator,
  /// The world exactly, as before (an ablation, never a result): the tool
  /// calibration and biases, mass per length, friction, EA and EI of the
  /// scenario, and no hanging cable on a side a fixture clamps.
  kPerfect,
};
/// "operator", "perfect".
std::string_view toString(Knowledge k);

/// What the operator knows of a scenario's cell: drawn from the world with
/// `seed` (its own stream, apart from the sensors' noise) unless perfect.
engine::CellKnowledge operatorKnowledge(const Scenario& scenario, unsigned seed, Knowledge knowledge);

/// The engine configuration for running on a scenario's simulated cell:
/// engine::engineConfig of operatorKnowledge(scenario, scenario.seed, knowledge).
engine::EngineConfig engineConfig(const Scenario& scenario, const engine::Params& params,
                                  Knowledge knowledge = Knowledge::kOperator);

/// "operator", "perfect" -> Knowledge; nullopt otherwise.
std::optional<Knowledge> parseKnowledge(std::string_view name);

/// The engine configuration a recorded simulated run had: the scenario's
/// cell with the recording's seed and knowledge (a replay's engine is told
/// what the recorded one was). Throws ConfigError naming the log for an
/// unknown knowledge.
engine::EngineConfig recordedEngineConfig(const engine::RunLogMeta& meta, const std::string& log_file,
                                          Scenario scenario, const engine::Params& params);

/// What a run log on a scenario's simulated cell says of itself: backend
/// "sim", its rate, the scenario (name, file, seed, expected obstacles) and
/// the truth elements as the backend reports them now.
engine::RunLogMeta runLogMeta(const Scenario& scenario, engine::Backend& backend);

}  // namespace capstan::sim
