#pragma once

// capstan-run's command line: its options and the helpers its commands
// share (capstan_run.cpp parses; eval_commands.cpp runs eval, generate and
// merge).

#include "engine/config/params.h"
#include "engine/pipeline/contact_record.h"
#include "runner/pipeline_run.h"
#include "sim/engine_setup.h"

#include <optional>
#include <string>
#include <vector>

namespace capstan::app::cli {

struct Options {
  std::string command;
  std::string params = engine::defaultParamsPath();
  std::string scenario;  // per command when not given (parse)
  std::vector<std::string> scenarios;  // eval: every --scenario given
  int experiments = 5;
  int jobs = 2;
  std::string estimator = "two-sensor";
  bool estimator_given = false;
  std::string motion;  // --motion search|route: overrides the params file's pipeline.motion
  std::string positional;  // script FILE
  std::optional<unsigned> seed;  // overrides the scenario seed
  std::string out;  // per command when not given (parse)
  bool scenario_given = false;
  std::string backend = "sim";   // sim | hardware | replay
  std::string hw_config;         // --hw-config FILE
  std::string log;               // --log FILE (replay)
  double duration_s = 5.0;       // hw-check; hw-calibrate: its timeout; rt-check (default 60)
  bool duration_s_given = false;
  int poses = 6;                 // hw-calibrate
  bool perfect_knowledge = false;  // --perfect-knowledge: the engine told the simulated world exactly (ablation)
  bool ideal_world = false;        // --ideal-world: no sensor drift, no EGM delays or joint lag (ablation)
  int shard = 1, shards = 1;       // eval --shard i/N
  std::string keep_logs = "failed";  // eval --keep-logs failed|all
  std::string family;              // generate --family
  int count = 40;                  // generate --count
  bool no_screen = false;          // generate --no-screen: keep every cell (to look at what the screen drops)
  std::vector<std::string> inputs;  // merge: shard folders
};

/// One line for what was wrong and where the usage is (on stderr), exit 2.
[[noreturn]] void usage(const std::string& why);
/// The run's error plot next to its logs (GUI builds only).
void plotRun(const runner::RunResult& r);
/// The params file, with --motion over its pipeline.motion.
engine::Params loadRunParams(const Options& o);
sim::Knowledge knowledgeOf(const Options& o);
engine::EstimatorKind estimatorKind(const Options& o);

/// capstan-run eval: the Fig. 6 table, strict scoring, shards, the report.
int evaluate(const Options& o);
/// capstan-run generate: N screened cells of a family.
int generate(const Options& o);
/// capstan-run merge: shard results as one report.
int merge(const Options& o);

}  // namespace capstan::app::cli
