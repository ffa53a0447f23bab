#pragma once

#include "engine/pipeline/contact_record.h"

#include <map>
#include <string>

namespace capstan::engine {

class Engine;

/// A command for the engine from the operator (the console) or a script,
/// queued and applied at the start of the next tick (DESIGN.md "Threads").
/// Pause, step, speed and the e-stop are the run loop's (ConsoleBridge).
struct EngineCommand {
  enum class Kind {
    kRunPipeline,    ///< start the Section VI pipeline with `estimator`.
    kStopPipeline,   ///< stop it and the primitive, with `reason`.
    kPrimitive,      ///< start primitive `primitive` (A-E) with `values` (stops the pipeline).
    kSeek,           ///< replay: jump to `t_s` from the recording's start.
    kResetFault,     ///< hardware: release a latched backend fault.
    kBiasSensors,    ///< hardware: zero both Net F/T readings.
  };
  Kind kind = Kind::kStopPipeline;
  EstimatorKind estimator = EstimatorKind::kTwoSensor;
  std::string reason;                       ///< kStopPipeline.
  char primitive = 'A';                     ///< kPrimitive: 'A'..'E'.
  std::map<std::string, double> values;     ///< kPrimitive: its panel's fields (primitive_factory.h).
  double tension_N = 2.0;                   ///< kPrimitive: f_d [N].
  double max_tension_N = 6.0;               ///< kPrimitive: the safety limit it is checked against [N].
  double t_s = 0.0;                         ///< kSeek.

  static EngineCommand runPipeline(EstimatorKind k = EstimatorKind::kTwoSensor) {
    EngineCommand c;
    c.kind = Kind::kRunPipeline;
    c.estimator = k;
    return c;
  }
  static EngineCommand stopPipeline(std::string why) {
    EngineCommand c;
    c.kind = Kind::kStopPipeline;
    c.reason = std::move(why);
    return c;
  }
};

/// Applies the engine's part of a command (run or stop the pipeline, start a
/// primitive); the backend's kinds (seek, fault, bias) are the run loop's
/// and return false here. Never throws; `why` says what went wrong.
bool applyToEngine(const EngineCommand& command, Engine& engine, std::string* why = nullptr);

}  // namespace capstan::engine
