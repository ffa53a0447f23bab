#include "engine/record/run_log_writer.h"
#include "runner/pipeline_run.h"
#include "engine/record/graph_writer.h"

#include "engine/control/robot_model.h"
#include "engine/io/config_error.h"
#include "engine/io/json.h"
#include "engine/run/run_driver.h"
#include "runner/run_observers.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>

namespace capstan::runner {
engine::EstimatorKind recordedPipeline(const engine::RunLogMeta& meta, const std::string& log_file,
                                       engine::Params& params) {
  const auto motion = engine::parseMotion(meta.motion);
  if (!motion) throw engine::ConfigError(log_file, "motion", "'" + meta.motion + "' is not search or route");
  const auto kind = engine::parseEstimatorKind(meta.estimator);
  if (!kind) {
    throw engine::ConfigError(log_file, "estimator",
                              "'" + meta.estimator + "' is not two-sensor, one-sensor or two-sensor-length");
  }
  params.pipeline.motion = *motion;
  return *kind;
}

RunResult runPipelineOn(engine::Backend& backend, const engine::EngineConfig& config, const RunSetup& setup) {
  const auto wall0 = std::chrono::steady_clock::now();
  const engine::Params& params = setup.params;
  const engine::EstimatorKind estimator = setup.estimator;
  const double max_sim_s = setup.max_s;
  RunResult res;
  res.scenario = setup.meta.scenario.empty() ? setup.meta.backend : setup.meta.scenario;
  res.seed = setup.meta.seed;
  engine::Engine eng(engine::RobotModel::defaultModel(), config);
  eng.startPipeline(estimator);

  engine::RunLogWriter log;
  std::string base;
  if (!setup.out_dir.empty()) {
    std::filesystem::create_directories(setup.out_dir);
    // Runs of another estimator or motion into the same folder do not
    // overwrite each other: config1_seed1[_one-sensor|_two-sensor-length][_route].
    const bool route = setup.params.pipeline.motion == engine::PipelineParams::Motion::kRoute;
    base = setup.out_dir + "/" + res.scenario + "_seed" + std::to_string(res.seed) +
           (estimator == engine::EstimatorKind::kTwoSensor ? "" : "_" + std::string(engine::toString(estimator))) +
           (route ? "_route" : "") + setup.suffix;
    engine::RunLogMeta meta = setup.meta;
    meta.estimator = engine::toString(estimator);
    meta.motion = engine::toString(setup.params.pipeline.motion);
    meta.params_yaml = engine::toYamlString(setup.params);
    std::string error;
    if (!log.open(base, meta, error)) res.failure = error;
  }
  // The observers of the one run loop: the scorer (where the backend has a
  // truth), then what reads its error: the per-tick error trace and the log.
  eval::ContactScorer scorer;
  ErrorTrace trace(scorer, res.error_mm);
  RunLogObserver logger(log, scorer);
  engine::RunDriver driver(eng, backend);
  driver.addObserver(scorer);
  driver.addObserver(trace);
  driver.addObserver(logger);
  while (backend.read().t_s < max_sim_s) {
    const engine::Snapshot& s = driver.tick();
    // A backend that is still connecting (hardware) gets setup.startup_s.
    if (s.measurement.status == engine::BackendStatus::kStarting &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count() < setup.startup_s) {
      continue;
    }
    if (s.status == engine::EngineStatus::kFault) {
      res.failure = "engine fault: " + s.status_text;
      break;
    }
    if (s.pipeline_done) break;
  }
  const engine::Snapshot& last = eng.snapshot();
  const engine::Pipeline* pl = eng.pipeline();
  res.sim_s = last.t_s;
  res.events = pl->events();
  res.pipeline_ok = pl->done() && !pl->failed() && res.failure.empty();
  if (!pl->done() && res.failure.empty()) {
    res.failure = "pipeline did not finish within " + std::to_string(max_sim_s) + " s";
    res.timed_out = true;
  }
  if (pl->failed()) res.failure = pl->events().back().text;

  // Score per expected truth element.
  res.contacts = eval::scoreContacts(setup.meta.expected_obstacles, last.measurement.truth, last.contacts, scorer);
  if (last.measurement.truth.valid) {
    res.judged = true;
    res.verdict = eval::judgeRun(res.pipeline_ok, res.timed_out, res.failure, setup.meta.expected_obstacles,
                                 last.measurement.truth, last.graph, last.contacts, scorer);
  }
  res.graph_json = engine::graphJsonString(eng.graph());
  res.log_base = base;
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  if (!base.empty()) {
    YAML::Node n;
    n["scenario"] = res.scenario;
    n["backend"] = setup.meta.backend;
    n["seed"] = res.seed;
    n["knowledge"] = setup.meta.knowledge;
    n["estimator"] = std::string(engine::toString(estimator));
    n["motion"] = std::string(engine::toString(setup.params.pipeline.motion));
    n["pipeline_ok"] = res.pipeline_ok;
    n["failure"] = res.failure;
    n["sim_s"] = res.sim_s;
    for (const auto& c : res.contacts) {
      YAML::Node cn;
      cn["obstacle"] = c.obstacle;
      cn["element"] = c.element;
      cn["true_class"] = std::string(engine::toString(c.true_class));
      cn["classified"] = c.classified;
      cn["converged"] = c.converged;
      for (int k = 0; k < 3; ++k) cn["mean_abs_error_mm"].push_back(c.mean_abs_error_m[k] * 1e3);
      for (int k = 0; k < 3; ++k) cn["mean_abs_error_running_truth_mm"].push_back(c.running_truth_error_m[k] * 1e3);
      for (int k = 0; k < 3; ++k) cn["estimate_m"].push_back(c.estimate_B[k]);
      for (int k = 0; k < 3; ++k) cn["truth_m"].push_back(c.truth_B[k]);
      n["contacts"].push_back(cn);
    }
    if (res.judged) {
      YAML::Node v;
      v["success"] = res.verdict.success;
      v["failures"] = YAML::Node(YAML::NodeType::Sequence);
      for (const auto& f : res.verdict.failures) {
        YAML::Node fn;
        fn["mode"] = std::string(eval::toString(f.mode));
        fn["detail"] = f.detail;
        v["failures"].push_back(fn);
      }
      for (const auto& e : res.verdict.elements) {
        YAML::Node en;
        en["element"] = e.obstacle + "/" + e.element;
        en["true_class"] = std::string(engine::toString(e.true_class));
        en["matched"] = e.matched;
        if (e.matched) {
          en["class"] = std::string(engine::toString(e.cls));
          en["j"] = e.j;
          en["converged"] = e.converged;
          en["distance_mm"] = e.distance_m * 1e3;
          for (int k = 0; k < 3; ++k) en["error_surface_mm"].push_back(e.error_surface_m[k] * 1e3);
          for (int k = 0; k < 3; ++k) en["error_centre_mm"].push_back(e.error_centre_m[k] * 1e3);
          for (int k = 0; k < 3; ++k) en["error_axis_mm"].push_back(e.error_axis_m[k] * 1e3);
        }
        v["elements"].push_back(en);
      }
      n["verdict"] = v;
    }
    for (const auto& e : res.events) {
      YAML::Node en;
      en["t_s"] = e.t_s;
      en["kind"] = std::string(engine::toString(e.kind));
      en["point"] = e.point_id;
      en["text"] = e.text;
      n["events"].push_back(en);
    }
    n["graph"] = YAML::Load(res.graph_json);
    n["params"] = YAML::Load(engine::toYamlString(params));
    std::ofstream(base + "_summary.json") << engine::toJson(n) << "\n";
  }
  return res;
}

}  // namespace capstan::runner
