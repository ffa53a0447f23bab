// What the MCAP run log costs the engine thread per tick (issue 17's bar:
// under 5 % of the 4 ms tick, 200 us): RunLogWriter::write on the snapshots
// of a simulated configuration-1 run (its graph, estimate and truth). The
// chunks are compressed on the writer's own thread (mcap::Writer's
// `background`), so no tick waits for zstd: longest_tick_us is the longest
// write the caller saw.
#include "engine/config/params.h"
#include "engine/engine.h"
#include "engine/record/run_log_writer.h"
#include "engine/control/robot_model.h"
#include "sim/engine_setup.h"
#include "sim/scenario.h"
#include "sim/sim_backend.h"

#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <vector>

namespace capstan {
namespace {

// 2000 ticks of configuration 1 held taut with the pipeline running.
const std::vector<engine::Snapshot>& snapshots() {
  static const std::vector<engine::Snapshot> shots = [] {
    const sim::Scenario sc = sim::loadScenario(sim::scenarioPath("config1"));
    const auto& robot = engine::RobotModel::defaultModel();
    sim::SimBackend backend(sc, robot);
    engine::Engine eng(robot, sim::engineConfig(sc, engine::loadParams(engine::defaultParamsPath())));
    eng.startPipeline(engine::EstimatorKind::kTwoSensor);
    std::vector<engine::Snapshot> out;
    for (int k = 0; k < 2000; ++k) out.push_back(eng.tick(backend));
    return out;
  }();
  return shots;
}

void BM_RunLogWriteTick(benchmark::State& state) {
  const auto& shots = snapshots();
  const std::string base = (std::filesystem::temp_directory_path() / "capstan_bench_log").string();
  engine::RunLogWriter log;
  std::string error;
  engine::RunLogMeta meta;
  meta.scenario = "config1";
  meta.truth = shots.front().measurement.truth.contacts;
  if (!log.open(base, meta, error)) state.SkipWithError(error.c_str());
  const Eigen::Vector3d err(0.1, 0.2, 0.3);
  std::size_t i = 0;
  double longest_s = 0.0;
  long over_1ms = 0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    log.write(shots[i++ % shots.size()], err);
    const double dt = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    longest_s = std::max(longest_s, dt);
    over_1ms += dt > 1e-3 ? 1 : 0;
  }
  log.close();  // the chunks still queued or open counted
  state.counters["bytes_per_tick"] = benchmark::Counter(static_cast<double>(log.bytesWritten()) / static_cast<double>(i));
  state.counters["longest_tick_us"] = benchmark::Counter(1e6 * longest_s);
  state.counters["ticks_over_1ms"] = benchmark::Counter(static_cast<double>(over_1ms));
}
BENCHMARK(BM_RunLogWriteTick)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace capstan
