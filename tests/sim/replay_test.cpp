// Record and replay: a recorded sim run played back through the engine
// reproduces its classification and estimates; a damaged log is refused
// with the file, the line and the column.
#include "engine/backend/replay_backend.h"
#include "engine/io/config_error.h"
#include "engine/config/params.h"
#include "engine/io/run_log.h"
#include "sim/engine_setup.h"
#include "sim/pipeline_run.h"
#include "sim/scenario.h"

#include "engine/record/run_log_writer.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace capstan::sim {
namespace {

std::string tempDir(const std::string& name) {
  const auto d = std::filesystem::temp_directory_path() / ("capstan_" + name);
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d.string();
}

runner::RunResult replay(const std::string& csv, const engine::Params& params, const std::string& out) {
  engine::RecordedRun rec = engine::loadRunLog(csv);
  const Scenario sc = loadScenario(rec.meta.scenario_file);
  runner::RunSetup setup;
  setup.meta = rec.meta;
  setup.meta.backend = "replay";
  setup.params = params;
  setup.out_dir = out;
  setup.suffix = "_replay";
  setup.max_s = 1e9;
  const engine::EngineConfig config = recordedEngineConfig(rec.meta, csv, sc, params);
  engine::ReplayBackend backend(std::move(rec));
  return runner::runPipelineOn(backend, config, setup);
}

TEST(Replay, ARecordedSimRunReproducesItsClassificationAndEstimates) {
  const engine::Params params = engine::loadParams(engine::defaultParamsPath());
  const Scenario sc = loadScenario(scenarioPath("config1"));
  const std::string dir = tempDir("replay");
  const runner::RunResult original = runPipeline(sc, params, 11, engine::EstimatorKind::kTwoSensor, dir);
  ASSERT_TRUE(original.pipeline_ok) << original.failure;
  const runner::RunResult again = replay(original.log_base + ".mcap", params, dir);
  ASSERT_TRUE(again.pipeline_ok) << again.failure;
  ASSERT_EQ(again.contacts.size(), original.contacts.size());
  for (std::size_t i = 0; i < original.contacts.size(); ++i) {
    const auto& a = original.contacts[i];
    const auto& b = again.contacts[i];
    EXPECT_EQ(b.classified, a.classified) << a.element;
    EXPECT_EQ(b.converged, a.converged);
    EXPECT_LT((b.estimate_B - a.estimate_B).norm(), 1e-6) << a.element;       // 1 micrometre
    EXPECT_LT((b.mean_abs_error_m - a.mean_abs_error_m).norm(), 1e-6) << a.element;
    EXPECT_NEAR(b.convergence_s, a.convergence_s, 1e-9);
  }
  ASSERT_EQ(again.events.size(), original.events.size());
  for (std::size_t i = 0; i < original.events.size(); ++i) {
    EXPECT_EQ(again.events[i].kind, original.events[i].kind);
    EXPECT_NEAR(again.events[i].t_s, original.events[i].t_s, 1e-9);
  }
  EXPECT_TRUE(std::filesystem::exists(original.log_base + "_replay.mcap"));
}

// The log says which pipeline ran (estimator, motion) and where its scenario
// is (an absolute path): a route run replayed with the default params and
// recordedPipeline() routes again, with the same events at the same times,
// from any working directory.
TEST(Replay, ARouteRunReplaysAsARouteRunFromItsLog) {
  engine::Params params = engine::loadParams(engine::defaultParamsPath());
  params.pipeline.motion = engine::PipelineParams::Motion::kRoute;
  const Scenario sc = loadScenario(scenarioPath("config1"));
  const std::string dir = tempDir("replay_route");
  const runner::RunResult original = runPipeline(sc, params, 13, engine::EstimatorKind::kTwoSensorLength, dir);
  ASSERT_TRUE(original.pipeline_ok) << original.failure;
  EXPECT_NE(original.log_base.find("_two-sensor-length_route"), std::string::npos) << original.log_base;
  engine::RecordedRun rec = engine::loadRunLog(original.log_base + ".mcap");
  EXPECT_EQ(rec.meta.motion, "route");
  EXPECT_EQ(rec.meta.estimator, "two-sensor-length");
  EXPECT_TRUE(std::filesystem::path(rec.meta.scenario_file).is_absolute()) << rec.meta.scenario_file;
  engine::Params replay_params = engine::loadParams(engine::defaultParamsPath());  // search
  const engine::EstimatorKind kind = runner::recordedPipeline(rec.meta, original.log_base + ".mcap", replay_params);
  EXPECT_EQ(kind, engine::EstimatorKind::kTwoSensorLength);
  EXPECT_EQ(replay_params.pipeline.motion, engine::PipelineParams::Motion::kRoute);
  runner::RunSetup setup;
  setup.meta = rec.meta;
  setup.meta.backend = "replay";
  setup.params = replay_params;
  setup.estimator = kind;
  setup.max_s = 1e9;
  const engine::EngineConfig config = recordedEngineConfig(rec.meta, original.log_base + ".mcap", sc, replay_params);
  engine::ReplayBackend backend(std::move(rec));
  const runner::RunResult again = runner::runPipelineOn(backend, config, setup);
  ASSERT_TRUE(again.pipeline_ok) << again.failure;
  ASSERT_EQ(again.events.size(), original.events.size());
  for (std::size_t i = 0; i < original.events.size(); ++i) {
    EXPECT_EQ(again.events[i].kind, original.events[i].kind);
    EXPECT_NEAR(again.events[i].t_s, original.events[i].t_s, 1e-9);
  }
  // An unknown motion in a log is refused, naming the log.
  engine::RunLogMeta bad;
  bad.motion = "wander";
  EXPECT_THROW(runner::recordedPipeline(bad, "x.csv", replay_params), engine::ConfigError);
}

TEST(Replay, OtherParamsReRunTheEstimationOffline) {
  // A much stricter convergence bound on the same recording: the estimates
  // converge later (or not at all), which is the point of replaying.
  engine::Params params = engine::loadParams(engine::defaultParamsPath());
  const Scenario sc = loadScenario(scenarioPath("config1"));
  const std::string dir = tempDir("replay_params");
  const runner::RunResult original = runPipeline(sc, params, 12, engine::EstimatorKind::kTwoSensor, dir, 60.0);
  engine::Params strict = params;
  strict.estimator.T_n = params.estimator.T_n * 20;
  const runner::RunResult again = replay(original.log_base + ".mcap", strict, dir);
  double first_a = 1e9, first_b = 1e9;
  for (const auto& e : original.events) {
    if (e.kind == engine::PipelineEvent::Kind::kConverged) first_a = std::min(first_a, e.t_s);
  }
  for (const auto& e : again.events) {
    if (e.kind == engine::PipelineEvent::Kind::kConverged) first_b = std::min(first_b, e.t_s);
  }
  ASSERT_LT(first_a, 1e9) << "the original run converged within 60 s";
  EXPECT_GT(first_b, first_a);
}

std::string errorLoading(const std::string& csv) {
  try {
    engine::loadRunLog(csv);
  } catch (const engine::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Replay, ADamagedLogNamesTheFileLineAndColumn) {
  const engine::Params params = engine::loadParams(engine::defaultParamsPath());
  const Scenario sc = loadScenario(scenarioPath("config1"));
  const std::string dir = tempDir("replay_bad");
  const runner::RunResult r = runPipeline(sc, params, 3, engine::EstimatorKind::kTwoSensor, dir, 1.0);
  // The CSV form of the log (export-csv), whose reader is tested here.
  std::string error;
  ASSERT_TRUE(engine::exportRunLogCsv(r.log_base + ".mcap", r.log_base, error)) << error;
  const std::string csv = r.log_base + ".csv";
  std::ifstream in(csv);
  std::string header, row1, row2;
  std::getline(in, header);
  std::getline(in, row1);
  std::getline(in, row2);
  auto writeCase = [&](const std::string& name, const std::string& h, const std::string& a, const std::string& b) {
    const std::string base = dir + "/" + name;
    std::ofstream(base + ".csv") << h << "\n" << a << "\n" << b << "\n";
    std::filesystem::copy_file(r.log_base + ".meta.json", base + ".meta.json",
                               std::filesystem::copy_options::overwrite_existing);
    return base + ".csv";
  };
  // A number that is not one, on the second data row (line 3).
  std::string bad = row2;
  bad.replace(0, bad.find(','), "12x");
  std::string msg = errorLoading(writeCase("bad_number", header, row1, bad));
  EXPECT_NE(msg.find("bad_number.csv"), std::string::npos) << msg;
  EXPECT_NE(msg.find("line 3, column t_s"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'12x' is not a number"), std::string::npos) << msg;
  // A missing column.
  std::string h = header;
  h.replace(h.find("q_R_3_rad"), 9, "q_R_3_deg");
  msg = errorLoading(writeCase("missing_col", h, row1, row2));
  EXPECT_NE(msg.find("q_R_3_rad"), std::string::npos) << msg;
  EXPECT_NE(msg.find("missing column"), std::string::npos) << msg;
  // A truncated row.
  msg = errorLoading(writeCase("short_row", header, row1, row2.substr(0, row2.size() / 2)));
  EXPECT_NE(msg.find("line 3"), std::string::npos) << msg;
  EXPECT_NE(msg.find("cells, the header has"), std::string::npos) << msg;
  // No meta data.
  std::filesystem::remove(dir + "/short_row.meta.json");
  msg = errorLoading(dir + "/short_row.csv");
  EXPECT_NE(msg.find("short_row.meta.json"), std::string::npos) << msg;
}

}  // namespace
}  // namespace capstan::sim
