#pragma once

#include <Eigen/Core>

#include <map>
#include <string>
#include <vector>

namespace capstan::engine {

/// One step of a scripted demo session (resources/scripts/*.yaml).
struct ScriptStep {
  enum class Kind {
    kLoadScenario,  ///< load_scenario: NAME or FILE
    kKnowledge,     ///< knowledge: operator | perfect (what the engine is told of the next scenario's cell)
    kRunPipeline,   ///< run_pipeline: {} (optional estimator: two-sensor | one-sensor)
    kPrimitive,     ///< primitive: {type: A|B|C|D|E, ...params}
    kWaitEvent,     ///< wait: {event: converged|classified|fixed|done|..., timeout_s}
    kWaitTime,      ///< wait: {time_s}
    kCamera,        ///< camera: front | top | side
    kScreenshot,    ///< screenshot: FILE (relative to the output folder)
    kAssertClass,   ///< assert_classes: {U: n, B: n, F: n}
    kAssertPoints,  ///< assert_points: n (feature points besides the grippers)
  };
  Kind kind = Kind::kWaitTime;
  int line = 0;                          ///< 1-based line in the file, for messages.
  std::string text;                      ///< scenario, camera, screenshot, event or estimator.
  double number = 0.0;                   ///< time_s, timeout_s or a count.
  std::map<std::string, double> values;  ///< primitive parameters or class counts.
  std::string primitive;                 ///< A..E.
};

/// A scripted session: the steps in order.
struct SessionScript {
  std::string file;
  std::vector<ScriptStep> steps;
};

/// Parses a script file: a YAML list of one-key maps. A missing or unknown
/// step, field or value throws ConfigError naming the file, the step, its
/// line and the value.
SessionScript loadSessionScript(const std::string& file);
SessionScript parseSessionScript(const std::string& text, const std::string& name);

}  // namespace capstan::engine
