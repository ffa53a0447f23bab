#include "sim/pipeline_run.h"

#include "engine/control/robot_model.h"
#include "sim/engine_setup.h"
#include "sim/sim_backend.h"

namespace capstan::sim {
runner::RunResult runPipeline(const Scenario& scenario_in, const engine::Params& params, unsigned seed,
                      engine::EstimatorKind estimator, const std::string& out_dir, double max_sim_s,
                      Knowledge knowledge) {
  Scenario sc = scenario_in;
  sc.seed = seed;
  SimBackend backend(sc, engine::RobotModel::defaultModel());
  runner::RunSetup setup;
  setup.meta = runLogMeta(sc, backend);
  setup.params = params;
  setup.estimator = estimator;
  setup.out_dir = out_dir;
  setup.max_s = max_sim_s;
  setup.meta.knowledge = std::string(toString(knowledge));
  return runner::runPipelineOn(backend, engineConfig(sc, params, knowledge), setup);
}

}  // namespace capstan::sim
