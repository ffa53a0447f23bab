#include "sim/session_runner.h"
#include "engine/record/graph_writer.h"

#include "engine/control/robot_model.h"
#include "engine/engine.h"
#include "engine/io/config_error.h"
#include "engine/config/params.h"
#include "engine/record/run_log_writer.h"
#include "engine/run/run_driver.h"
#include "eval/contact_scorer.h"
#include "runner/run_observers.h"
#include "engine/primitives/primitive_factory.h"
#include "sim/engine_setup.h"
#include "sim/sim_backend.h"

#include <filesystem>
#include <fstream>
#include <memory>
#include <numbers>
#include <sstream>

namespace capstan::sim {
namespace {

struct Session {
  std::unique_ptr<Scenario> scenario;
  std::unique_ptr<SimBackend> backend;
  std::unique_ptr<engine::Engine> engine;
  std::vector<engine::PipelineEvent> seen;
  engine::RunLogWriter run_log;  // <out>/<scenario>_session.mcap: what replay plays
  std::unique_ptr<engine::RunDriver> driver;
};

}  // namespace

SessionResult runSession(const engine::SessionScript& script, const std::string& params_file,
                         const std::string& out_dir, const SessionHooks& hooks) {
  const engine::RobotModel& robot = engine::RobotModel::defaultModel();
  const engine::Params params = engine::loadParams(params_file);
  SessionResult res;
  std::ostringstream log;
  Session s;
  std::filesystem::create_directories(out_dir);
  auto failAt = [&](const engine::ScriptStep& st, const std::string& why) {
    res.ok = false;
    res.failure = script.file + ":" + std::to_string(st.line) + ": " + why;
    log << "FAILED " << res.failure << "\n";
  };
  // The observers of the one run loop, in order: the scorer, the session
  // log's event printer, the window, the run log (with the scorer's error).
  eval::ContactScorer scorer;
  engine::CallbackObserver printer([&](const engine::Snapshot& snap) {
    for (const auto& e : snap.events) {
      log << "  t=" << e.t_s << " s  " << engine::toString(e.kind) << "  " << e.text << "\n";
      s.seen.push_back(e);
    }
    if (hooks.on_tick) hooks.on_tick(snap, scorer.activeTruthB(snap));
  });
  runner::RunLogObserver logger(s.run_log, scorer);
  auto tick = [&] {
    if (hooks.commands) {
      for (const auto& c : hooks.commands()) engine::applyToEngine(c, *s.engine);
    }
    if (hooks.estop) s.engine->setEstop(hooks.estop());
    s.driver->tick();
  };
  Knowledge knowledge = Knowledge::kOperator;  // what the engine is told of the cell
  for (const auto& st : script.steps) {
    if (!res.ok) break;
    using K = engine::ScriptStep::Kind;
    if (st.kind != K::kLoadScenario && st.kind != K::kKnowledge && !s.engine) {
      failAt(st, "no scenario loaded yet (load_scenario first)");
      break;
    }
    switch (st.kind) {
      case K::kKnowledge:
        knowledge = st.text == "perfect" ? Knowledge::kPerfect : Knowledge::kOperator;
        log << "knowledge " << st.text << "\n";
        break;
      case K::kLoadScenario: {
        try {
          s.driver.reset();
          s.engine.reset();
          s.backend.reset();
          scorer.reset();
          s.scenario = std::make_unique<Scenario>(loadScenario(resolveScenario(st.text)));
          s.backend = std::make_unique<SimBackend>(*s.scenario, robot);
          s.engine = std::make_unique<engine::Engine>(robot, engineConfig(*s.scenario, params, knowledge));
          s.driver = std::make_unique<engine::RunDriver>(*s.engine, *s.backend);
          s.driver->addObserver(scorer);
          s.driver->addObserver(printer);
          s.driver->addObserver(logger);
          s.seen.clear();
          log << "load_scenario " << s.scenario->name << "\n";
          if (hooks.scenario_loaded) hooks.scenario_loaded(*s.scenario);
          std::string error;
          const std::string base = out_dir + "/" + s.scenario->name + "_session";
          engine::RunLogMeta meta = runLogMeta(*s.scenario, *s.backend);
          meta.knowledge = std::string(toString(knowledge));
          if (s.run_log.open(base, meta, error)) {
            log << "run log " << base << ".mcap\n";
          } else {
            log << "no run log: " << error << "\n";
          }
        } catch (const engine::ConfigError& e) {
          failAt(st, e.what());
        }
        break;
      }
      case K::kRunPipeline:
        s.engine->startPipeline(st.text == "one-sensor" ? engine::EstimatorKind::kOneSensor
                                                        : engine::EstimatorKind::kTwoSensor);
        log << "run_pipeline (" << st.text << ")\n";
        break;
      case K::kPrimitive: {
        std::string why;
        std::unique_ptr<engine::Primitive> p =
            engine::makePrimitive(st.primitive[0], st.values, s.engine->graph(), s.scenario->desired_tension_N,
                                  s.scenario->max_tension_N, &why);
        if (!p) {
          failAt(st, why);
          break;
        }
        s.engine->run(std::move(p));
        log << "primitive " << st.primitive << "\n";
        // Run it to its end (bounded).
        const double t_end = s.backend->read().t_s + 120.0;
        tick();
        while (s.engine->active() && s.engine->active()->running() && s.backend->read().t_s < t_end) tick();
        const auto& status = s.engine->active()->status();
        log << "  " << engine::toString(status.state) << ": " << status.reason << "\n";
        if (status.state == engine::PrimitiveState::kFailed) failAt(st, "primitive failed: " + status.reason);
        break;
      }
      case K::kWaitEvent: {
        const double t_end = s.backend->read().t_s + st.number;
        auto found = [&] {
          for (const auto& e : s.seen) {
            if (engine::toString(e.kind) == st.text) return true;
          }
          return false;
        };
        while (!found() && s.backend->read().t_s < t_end) tick();
        if (!found()) failAt(st, "no '" + st.text + "' event within " + std::to_string(st.number) + " s");
        break;
      }
      case K::kWaitTime: {
        const double t_end = s.backend->read().t_s + st.number;
        while (s.backend->read().t_s < t_end) tick();
        break;
      }
      case K::kCamera:
        if (hooks.camera) hooks.camera(st.text);
        else log << "camera " << st.text << " (headless: no view)\n";
        break;
      case K::kScreenshot:
        if (hooks.screenshot) {
          if (!hooks.screenshot(out_dir + "/" + st.text)) failAt(st, "could not write " + st.text);
          else log << "screenshot " << out_dir << "/" << st.text << "\n";
        } else {
          log << "screenshot " << st.text << " skipped (headless: run the script in capstan-console for pictures)\n";
        }
        break;
      case K::kAssertClass: {
        std::map<std::string, int> n;
        for (const auto& p : s.engine->graph().points()) {
          if (p.isContact()) ++n[std::string(engine::toString(p.cls))];
        }
        for (const auto& [cls, want] : st.values) {
          if (n[cls] != static_cast<int>(want)) {
            failAt(st, "expected " + std::to_string(static_cast<int>(want)) + " " + cls + " points, found " +
                           std::to_string(n[cls]));
          }
        }
        if (res.ok) log << "assert_classes ok\n";
        break;
      }
      case K::kAssertPoints: {
        int n = 0;
        for (const auto& p : s.engine->graph().points()) n += p.isContact() ? 1 : 0;
        if (n != static_cast<int>(st.number)) {
          failAt(st, "expected " + std::to_string(static_cast<int>(st.number)) + " feature points, found " + std::to_string(n));
        } else {
          log << "assert_points ok\n";
        }
        break;
      }
    }
  }
  // No stale graph of an earlier session left beside this one's log.
  std::error_code ignored;
  if (s.engine) {
    std::ofstream(out_dir + "/graph.json") << engine::graphJsonString(s.engine->graph()) << "\n";
    res.wrote_graph = true;
  } else {
    std::filesystem::remove(out_dir + "/graph.json", ignored);
  }
  res.log = log.str();
  std::ofstream(out_dir + "/session.log") << res.log;
  return res;
}

}  // namespace capstan::sim
