// capstan-run: the headless runner. Above 400 lines: one command line
// (options, usage, parsing) and the pipeline, replay, demo and script
// commands' entries; eval, generate and merge are eval_commands.cpp, the
// work itself in runner/, sim/, eval/ and app/hw_*.
//   capstan-run demo [--scenario FILE] [--params FILE] [--out DIR]
#include "engine/estimation/contact_estimator.h"
#include "engine/record/graph_writer.h"
#include "engine/record/run_log_writer.h"
#include "eval/paper_figures.h"
#include "engine/run/run_driver.h"
#include "engine/pipeline/contact_geometry.h"
#include "engine/estimation/convergence_monitor.h"
#include "engine/io/config_error.h"
#include "engine/io/json.h"
#include "engine/config/params.h"
#include "engine/model/dlo_graph.h"
#include "engine/model/frames.h"
#include "engine/control/robot_model.h"
#include "engine/model/tool_compensation.h"
#include "sim/scenario.h"
#include "engine/io/session_script.h"
#include "sim/pipeline_run.h"
#include "sim/session_runner.h"
#include "app/run_options.h"
#include "app/cell_scene.h"
#ifdef CAPSTAN_WITH_PLOTS
#include "app/run_plots.h"
#include "ui/console_scene.h"
#include "ui/console_bridge.h"
#include "widgets/offscreen_renderer.h"
#endif
#include "sim/sim_backend.h"
#include "sim/taut_script.h"
#include "sim/scenario_generator.h"
#include "eval/campaign.h"
#include "app/hw_calibrate.h"
#include "app/hw_check.h"
#include "app/rt_check.h"
#include "engine/backend/replay_backend.h"
#include "engine/hardware/hardware_backend.h"
#include "sim/engine_setup.h"

#include <numbers>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <atomic>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <sstream>
#include <thread>
#include <optional>
#include <set>
#include <algorithm>
#include <map>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

using namespace capstan;

namespace capstan::app::cli {

// The run's error plot next to its logs (GUI builds only).
void plotRun(const runner::RunResult& r) {
#ifdef CAPSTAN_WITH_PLOTS
  if (r.log_base.empty()) return;
  if (!app::writeErrorPlot(r, r.log_base + "_error.png")) {
    std::fprintf(stderr, "capstan-run: could not write %s_error.png\n", r.log_base.c_str());
  }
#else
  (void)r;
#endif
}


void printUsage(std::ostream& os) {
  os << "usage: capstan-run demo [--scenario FILE] [--params FILE] [--seed N] [--out DIR]\n"
            << "       capstan-run pipeline [--scenario FILE] [--params FILE] [--seed N] [--out DIR]\n"
            << "                        [--estimator two-sensor|one-sensor|two-sensor-length] [--motion search|route] [--perfect-knowledge] [--ideal-world]\n"
            << "       capstan-run pipeline --backend hardware --hw-config FILE [--params FILE] [--out DIR]\n"
            << "       capstan-run pipeline --backend replay --log FILE.mcap|FILE.csv [--params FILE] [--scenario FILE] [--out DIR]\n"
            << "                        [--estimator KIND] [--motion M]   (default: what the recording ran)\n"
            << "       capstan-run hw-check --hw-config FILE [--duration-s T]\n"
            << "       capstan-run rt-check [--duration-s T]   (can this machine keep 250 Hz deadlines?)\n"
            << "       capstan-run hw-calibrate --hw-config FILE [--poses N] [--duration-s TIMEOUT] [--out FILE.yaml]\n"
            << "       capstan-run script FILE [--out DIR] [--params FILE]\n"
            << "       capstan-run eval [--scenario FILE ...] [--experiments N] [--seed S]   (default: config1..config5)\n"
            << "                        [--out DIR] [--estimator two-sensor|one-sensor|two-sensor-length] [--jobs J] [--params FILE]\n"
            << "                        [--motion search|route] [--perfect-knowledge] [--ideal-world] [--shard i/N]\n"
            << "                        [--keep-logs failed|all]\n"
            << "                        (--scenario DIR: every *.yaml in it)\n"
            << "       capstan-run generate --family pegs|hook|two-slot|fixture|mixed --count N [--seed S] [--out DIR] [--jobs J]\n"
            << "       capstan-run merge SHARD_OUT_DIR ... [--out DIR]   (joins eval --shard results into one report)\n"
            << "       capstan-run export-csv FILE.mcap [--out FILE.csv]   (a run log as one CSV row per tick)\n"
            << "defaults: --scenario config1 (demo: config2); --out out/pipeline, out/replay, out/cell, out/eval,\n"
            << "          out/session (script), out/demo, out/calibration.yaml (hw-calibrate); --params default.yaml\n";
}

// One line for what was wrong and where the usage is (on stderr), exit 2.
[[noreturn]] void usage(const std::string& why) {
  std::cerr << "capstan-run: " << why << "\n(capstan-run --help for the usage)\n";
  std::exit(2);
}

// The options each command takes; anything else given to it is refused
// rather than ignored.
const std::map<std::string, std::set<std::string>>& commandOptions() {
  static const std::map<std::string, std::set<std::string>> m = {
      {"demo", {"--scenario", "--params", "--seed", "--out"}},
      {"pipeline", {"--scenario", "--params", "--seed", "--out", "--estimator", "--motion", "--backend", "--hw-config", "--log",
                    "--perfect-knowledge", "--ideal-world"}},
      {"eval", {"--scenario", "--params", "--seed", "--out", "--estimator", "--motion", "--experiments", "--jobs",
                "--perfect-knowledge", "--ideal-world", "--shard", "--keep-logs"}},
      {"generate", {"--family", "--count", "--seed", "--out", "--params", "--jobs", "--no-screen"}},
      {"merge", {"--out"}},
      {"export-csv", {"--out"}},
      {"script", {"--params", "--out"}},
      {"hw-check", {"--hw-config", "--duration-s"}},
      {"rt-check", {"--duration-s"}},
      {"hw-calibrate", {"--hw-config", "--poses", "--duration-s", "--out"}},
  };
  return m;
}

Options parse(int argc, char** argv) {
  Options o;
  if (argc < 2) usage("missing command");
  o.command = argv[1];
  if (o.command == "--help" || o.command == "-h" || o.command == "help") {
    printUsage(std::cout);
    std::exit(0);
  }
  const auto cmd = commandOptions().find(o.command);
  if (cmd == commandOptions().end()) usage("unknown command '" + o.command + "'");
  std::set<std::string> given;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.size() > 2 && a.rfind("--", 0) == 0 && a != "--help") {
      if (!cmd->second.count(a)) {
        const bool known = std::any_of(commandOptions().begin(), commandOptions().end(),
                                       [&](const auto& c) { return c.second.count(a) > 0; });
        usage(known ? o.command + " takes no " + a : "unknown option '" + a + "'");
      }
      if (!given.insert(a).second && !(a == "--scenario" && o.command == "eval")) usage(a + " is given twice");
    }
    if (a == "--perfect-knowledge") {
      o.perfect_knowledge = true;
      continue;
    }
    if (a == "--ideal-world") {
      o.ideal_world = true;
      continue;
    }
    if (a == "--no-screen") {
      o.no_screen = true;
      continue;
    }
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(a + " needs a value");
      return argv[++i];
    };
    if (a == "--params") o.params = value();
    else if (a == "--backend") {
      o.backend = value();
      if (o.backend != "sim" && o.backend != "hardware" && o.backend != "replay") {
        usage("--backend: '" + o.backend + "' is not sim, hardware or replay");
      }
    } else if (a == "--hw-config") o.hw_config = value();
    else if (a == "--log") o.log = value();
    else if (a == "--duration-s") {
      const std::string v = value();
      char* end = nullptr;
      o.duration_s = std::strtod(v.c_str(), &end);
      o.duration_s_given = true;
      if (v.empty() || *end != '\0' || !(o.duration_s > 0 && o.duration_s <= 3600)) {
        usage("--duration-s: '" + v + "' is not a number of seconds in (0, 3600]");
      }
    } else if (a == "--scenario") {
      o.scenario_given = true;
      o.scenario = value();
      o.scenarios.push_back(o.scenario);
    } else if (a == "--shard") {
      const std::string v = value();
      int shard = 0, shards = 0;
      char extra = 0;
      if (std::sscanf(v.c_str(), "%d/%d%c", &shard, &shards, &extra) != 2 || shards < 1 || shard < 1 || shard > shards) {
        usage("--shard: '" + v + "' is not i/N with 1 <= i <= N");
      }
      o.shard = shard;
      o.shards = shards;
    } else if (a == "--keep-logs") {
      o.keep_logs = value();
      if (o.keep_logs != "failed" && o.keep_logs != "all") usage("--keep-logs: '" + o.keep_logs + "' is not failed or all");
    } else if (a == "--family") {
      o.family = value();
      if (!sim::parseCellFamily(o.family)) usage("--family: '" + o.family + "' is not pegs, hook, two-slot, fixture or mixed");
    } else if (a == "--count") {
      const std::string v = value();
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0' || n < 1 || n > 100000) usage("--count: '" + v + "' is not a whole number from 1 to 100000");
      o.count = static_cast<int>(n);
    } else if (a == "--poses") {
      const std::string v = value();
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0' || n < 3 || n > 50) usage("--poses: '" + v + "' is not a whole number from 3 to 50");
      o.poses = static_cast<int>(n);
    } else if (a == "--experiments" || a == "--jobs") {
      const std::string v = value();
      char* end = nullptr;
      const long n = std::strtol(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0' || n < 1 || n > 1000) usage(a + ": '" + v + "' is not a whole number from 1 to 1000");
      (a == "--jobs" ? o.jobs : o.experiments) = static_cast<int>(n);
    } else if (a == "--motion") {
      o.motion = value();
      if (!engine::parseMotion(o.motion)) usage("--motion: '" + o.motion + "' is not search or route");
    } else if (a == "--estimator") {
      o.estimator = value();
      o.estimator_given = true;
      if (!engine::parseEstimatorKind(o.estimator)) {
        usage("--estimator: '" + o.estimator + "' is not two-sensor, one-sensor or two-sensor-length");
      }
    }
    else if (a == "--seed") {
      const std::string v = value();
      char* end = nullptr;
      const unsigned long s = std::strtoul(v.c_str(), &end, 10);
      if (v.empty() || *end != '\0' || v[0] == '-' || s > 4294967295UL) {
        usage("--seed: '" + v + "' is not a whole number from 0 to 4294967295");
      }
      o.seed = static_cast<unsigned>(s);
    } else if (a == "--out") o.out = value();
    else if (a == "--help" || a == "-h") {
      printUsage(std::cout);
      std::exit(0);
    } else if (!a.empty() && a[0] != '-' && o.positional.empty() && (o.command == "script" || o.command == "export-csv")) o.positional = a;
    else if (!a.empty() && a[0] != '-' && o.command == "merge") o.inputs.push_back(a);
    else if (!a.empty() && a[0] != '-') usage(o.command + ": unexpected argument '" + a + "'");
    else usage("unknown option '" + a + "'");
  }
  // Defaults per command: each writes to its own folder, so a pipeline run
  // or a replay does not mix with the demo's session (scripts/run).
  if (o.scenario.empty()) o.scenario = sim::scenarioPath(o.command == "demo" ? "config2" : "config1");
  // eval without --scenario: the paper's Fig. 6, all five configurations.
  if (o.command == "eval" && o.scenarios.empty()) {
    for (const char* c : {"config1", "config2", "config3", "config4", "config5"}) o.scenarios.push_back(sim::scenarioPath(c));
  }
  // eval --scenario DIR: every scenario file in it, in name order.
  if (o.command == "eval") {
    std::vector<std::string> files;
    for (const auto& f : o.scenarios) {
      if (!std::filesystem::is_directory(f)) {
        files.push_back(f);
        continue;
      }
      std::vector<std::string> in_dir;
      for (const auto& e : std::filesystem::directory_iterator(f)) {
        if (e.path().extension() == ".yaml") in_dir.push_back(e.path().string());
      }
      std::sort(in_dir.begin(), in_dir.end());
      if (in_dir.empty()) usage("--scenario: the folder '" + f + "' has no *.yaml scenario");
      files.insert(files.end(), in_dir.begin(), in_dir.end());
    }
    o.scenarios = files;
  }
  if (o.command == "generate" && o.family.empty()) usage("generate needs --family");
  if (o.command == "merge" && o.inputs.empty()) usage("merge needs the output folders of the eval shards");
  if (o.command == "export-csv") {
    if (o.positional.empty()) usage("export-csv needs a FILE.mcap");
    if (o.out.empty()) {
      o.out = o.positional.size() > 5 && o.positional.substr(o.positional.size() - 5) == ".mcap"
                  ? o.positional.substr(0, o.positional.size() - 5) + ".csv"
                  : o.positional + ".csv";
    }
    if (o.out.size() < 5 || o.out.substr(o.out.size() - 4) != ".csv") usage("export-csv: --out must name a FILE.csv");
    return o;
  }
  if (o.out.empty()) {
    o.out = o.command == "generate" ? "out/cells/" + o.family : o.command == "merge" ? "out/campaign" : o.command == "pipeline" ? (o.backend == "replay" ? "out/replay" : o.backend == "hardware" ? "out/cell" : "out/pipeline")
            : o.command == "eval"   ? "out/eval"
            : o.command == "script" ? "out/session"
            : o.command == "hw-calibrate" ? "out/calibration.yaml"
                                    : "out/demo";
  }
  if (o.command != "hw-calibrate" && std::filesystem::exists(o.out) && !std::filesystem::is_directory(o.out)) {
    usage("--out: '" + o.out + "' exists and is not a directory");
  }
  return o;
}

// The demo on the simulated cell: the scripted pull lays the cable in the
// scenario's obstacles and holds it taut (ScriptedArms); meanwhile the
// engine ticks on it through the run driver as in every run (compensation,
// graph, eq. 1) and an observer runs estimator (5) on the first contact with
// the pipeline's own span lines (engine/pipeline/contact_geometry.h), which
// it compares with the simulator's ground truth.
int demo(const Options& o) {
  const engine::Params params = engine::loadParams(o.params);
  sim::Scenario sc = sim::loadScenario(o.scenario);
  if (o.seed) sc.seed = *o.seed;
  const auto robot = engine::RobotModel::loadUrdf(engine::RobotModel::defaultUrdfPath());
  sim::SimBackend sim_backend(sc, robot);
  sim::ScriptedArms backend(sim_backend);
  const engine::EngineConfig config = sim::engineConfig(sc, params);
  engine::Engine eng(robot, config);
  engine::RunDriver driver(eng, backend);
  engine::ContactEstimator est(params.estimator);
  engine::ConvergenceMonitor mon(params.estimator);
  std::filesystem::create_directories(o.out);
  const std::string csv_path = o.out + "/demo.csv";
  std::ofstream csv(csv_path);
  csv << "t_s,f_R_x,f_R_y,f_R_z,f_L_x,f_L_y,f_L_z,tension_N,p_hat_x,p_hat_y,p_hat_z,lambda_max_m2,"
         "truth_x,truth_y,truth_z,err_x_mm,err_y_mm,err_z_mm,converged\n";
  std::printf("capstan demo: %s (%s) on the simulated cell, %d cable segments\n", sc.name.c_str(),
              sc.description.c_str(), sim_backend.cell().segments());
  const double estimate_from_s = 5.0, end_s = 12.0;
  bool converged_once = false;
  engine::FeaturePoint contact;
  Eigen::Vector3d err_sum = Eigen::Vector3d::Zero();
  long err_n = 0;
  Eigen::Vector3d truth = Eigen::Vector3d::Zero();
  // What the error plot draws, as for a pipeline run (demo_error.png).
  runner::RunResult plotted;
  plotted.scenario = sc.name;
  plotted.seed = sc.seed;
  plotted.log_base = o.out + "/demo";
  const engine::ModelParams& model = config.params.model;
  const double rho_g = model.mass_per_length_kg_per_m * model.gravity_m_per_s2;
  engine::CallbackObserver estimator([&](const engine::Snapshot& s) {
    const engine::Measurement& m = s.measurement;
    // The first post the cable touches, as the simulator sees it.
    for (const auto& c : m.truth.contacts) {
      if (c.contact_ticks > 0) {
        truth = c.contact_mean_B;
        break;
      }
    }
    if (m.t_s >= estimate_from_s) {
      // The pipeline's lines of eq. (5): weight-compensated chords through
      // where the wrists' torques put them, moved by the elastica's offset.
      const Eigen::Vector3d p_R = m.right.X_BT.translation(), p_L = m.left.X_BT.translation();
      const Eigen::Vector3d p_mid = converged_once ? est.estimate() : Eigen::Vector3d(0.5 * (p_R + p_L));
      // Each wrist's pull as its span's (less the end beyond its grasp), as the engine's.
      const bool end_off = config.params.estimator.hanging_end_off;
      const engine::SpanLines lines = engine::spanLines(
          p_R, p_L, engine::spanPull(s.f_R_B, &s.graph, engine::Arm::kRight, end_off),
          engine::spanPull(s.f_L_B, &s.graph, engine::Arm::kLeft, end_off), s.tau_R_B, s.tau_L_B, p_mid, rho_g,
          model.bending_stiffness_Nm2, engine::lineOrigin(config.params.estimator));
      est.updateTwoForces(lines.f_L, lines.o_L, lines.f_R, lines.o_R);
      const auto ev = mon.step(m.t_s, est.estimate(), est.covariance(), p_L, p_R);
      if (ev == engine::EstimateEvent::kConverged && !converged_once) {
        converged_once = true;
        plotted.events.push_back({engine::PipelineEvent::Kind::kConverged, m.t_s, 0, "converged"});
        std::printf("t=%6.3f s  contact converged at [%.1f %.1f %.1f] mm (truth [%.1f %.1f %.1f] mm)\n", m.t_s,
                    est.estimate().x() * 1e3, est.estimate().y() * 1e3, est.estimate().z() * 1e3, truth.x() * 1e3,
                    truth.y() * 1e3, truth.z() * 1e3);
      }
      if (converged_once) {
        contact.p_B = est.estimate();
        contact.covariance_m2 = est.covariance();
        contact.converged = mon.converged();
        err_sum += (est.estimate() - truth).cwiseAbs();
        ++err_n;
        const Eigen::Vector3d e_mm = (est.estimate() - truth) * 1e3;
        plotted.error_mm.push_back({m.t_s, e_mm.x(), e_mm.y(), e_mm.z()});
      }
    }
    const Eigen::Vector3d e = (est.estimate() - truth) * 1e3;
    csv << m.t_s << ',' << s.f_R_B.x() << ',' << s.f_R_B.y() << ',' << s.f_R_B.z() << ',' << s.f_L_B.x() << ','
        << s.f_L_B.y() << ',' << s.f_L_B.z() << ',' << s.graph.edges().front().tension_N << ',' << est.estimate().x()
        << ',' << est.estimate().y() << ',' << est.estimate().z() << ',' << est.eigenvalues().maxCoeff() << ','
        << truth.x() << ',' << truth.y() << ',' << truth.z() << ',' << e.x() << ',' << e.y() << ',' << e.z() << ','
        << (mon.converged() ? 1 : 0) << '\n';
  });
  driver.addObserver(estimator);
  while (backend.read().t_s < end_s) {
    const engine::Snapshot& s = driver.tick();
    if (s.status == engine::EngineStatus::kFault) {
      std::fprintf(stderr, "capstan-run: %s\n", s.status_text.c_str());
      return 1;
    }
  }
  engine::DloGraph graph = eng.snapshot().graph;
  std::printf("tension %.2f N (f_d %.2f N); capstan ratio %.3f\n", graph.edges().front().tension_N,
              sc.desired_tension_N, graph.capstanRatio());
  if (err_n > 0) {
    const Eigen::Vector3d mean = err_sum / static_cast<double>(err_n) * 1e3;
    std::printf("mean |error| after convergence: [%.2f %.2f %.2f] mm over %.2f s\n", mean.x(), mean.y(), mean.z(),
                err_n / sc.sim.control_hz);
  }
  if (converged_once) {
    contact.cls = engine::FeatureClass::kUnilateral;
    graph.insertBetween(graph.points().front().id, graph.points().back().id, contact);
  }
  const std::string path = o.out + "/graph.json";
  std::ofstream(path) << engine::graphJsonString(graph) << "\n";
  std::printf("log: %s\ngraph: %s\n", csv_path.c_str(), path.c_str());
#ifdef CAPSTAN_WITH_PLOTS
  if (!plotted.error_mm.empty()) {
    plotRun(plotted);
    std::printf("error plot: %s_error.png\n", plotted.log_base.c_str());
  }
#endif
  return mon.converged() ? 0 : 1;
}

// The params file, with --motion over its pipeline.motion.
engine::Params loadRunParams(const Options& o) {
  engine::Params params = engine::loadParams(o.params);
  if (!o.motion.empty()) params.pipeline.motion = *engine::parseMotion(o.motion);
  return params;
}

sim::Knowledge knowledgeOf(const Options& o) {
  return o.perfect_knowledge ? sim::Knowledge::kPerfect : sim::Knowledge::kOperator;
}

engine::EstimatorKind estimatorKind(const Options& o) {
  return engine::parseEstimatorKind(o.estimator).value_or(engine::EstimatorKind::kTwoSensor);
}

// The pipeline on a recorded run: the engine re-run on its measurements,
// with the recording's scenario (or --scenario) and --params.
runner::RunResult replayRun(const Options& o, const engine::Params& given) {
  if (o.log.empty()) usage("--backend replay needs --log FILE.mcap");
  engine::RecordedRun rec = engine::loadRunLog(o.log);
  if (!rec.complete) std::fprintf(stderr, "replay: %s: %s\n", o.log.c_str(), rec.recovery.c_str());
  std::fprintf(stderr, "replay: %zu ticks (%.1f s) of a %s run of '%s'\n", rec.ticks.size(),
               rec.ticks.back().t_s - rec.ticks.front().t_s, rec.meta.backend.c_str(), rec.meta.scenario.c_str());
  // The pipeline the recording ran, unless --estimator / --motion say otherwise.
  engine::Params params = given;
  engine::EstimatorKind kind = runner::recordedPipeline(rec.meta, o.log, params);
  if (!o.motion.empty()) params.pipeline.motion = given.pipeline.motion;
  if (o.estimator_given) kind = estimatorKind(o);
  std::fprintf(stderr, "replay: estimator %s, motion %s\n", std::string(engine::toString(kind)).c_str(),
               std::string(engine::toString(params.pipeline.motion)).c_str());
  engine::EngineConfig config;
  if (o.scenario_given || !rec.meta.scenario_file.empty()) {
    const sim::Scenario sc = sim::loadScenario(o.scenario_given ? o.scenario : rec.meta.scenario_file);
    config = sim::recordedEngineConfig(rec.meta, o.log, sc, params);
  } else if (!rec.meta.hw_config_file.empty()) {
    config = hardware::hardwareEngineConfig(hardware::loadHardwareConfig(rec.meta.hw_config_file), params);
  } else {
    usage("the recording names no scenario or hardware file: give --scenario FILE");
  }
  runner::RunSetup setup;
  setup.meta = rec.meta;
  setup.meta.backend = "replay";
  setup.params = params;
  setup.estimator = kind;
  setup.out_dir = o.out;
  setup.suffix = "_replay";
  setup.max_s = 1e9;
  engine::ReplayBackend backend(std::move(rec));
  return runner::runPipelineOn(backend, config, setup);
}

// The pipeline on the real cell.
runner::RunResult hardwareRun(const Options& o, const engine::Params& params) {
  if (o.hw_config.empty()) usage("--backend hardware needs --hw-config FILE");
  const hardware::HardwareConfig hw = hardware::loadHardwareConfig(o.hw_config);
  const engine::RobotModel& robot = engine::RobotModel::defaultModel();
  hardware::HardwareBackend backend(hw, robot);
  std::string error;
  if (!backend.connect(error)) {
    runner::RunResult r;
    r.failure = error;
    return r;
  }
  runner::RunSetup setup;
  setup.meta.backend = "hardware";
  setup.meta.control_rate_hz = hw.control_rate_hz;
  setup.meta.scenario = "hardware";
  setup.meta.hw_config_file = o.hw_config;
  setup.params = params;
  setup.out_dir = o.out;
  setup.max_s = 600.0;
  runner::RunResult r = runner::runPipelineOn(backend, hardware::hardwareEngineConfig(hw, params), setup);
  backend.stop();
  return r;
}

// One pipeline run, events printed as they come (capstan-run pipeline).
int pipeline(const Options& o) {
  const engine::Params params = loadRunParams(o);
  runner::RunResult r;
  if (o.backend == "replay") {
    r = replayRun(o, params);
  } else if (o.backend == "hardware") {
    r = hardwareRun(o, params);
  } else {
    sim::Scenario sc = sim::loadScenario(o.scenario);
    if (o.ideal_world) sim::makeIdealWorld(sc);
    r = sim::runPipeline(sc, params, o.seed.value_or(sc.seed), estimatorKind(o), o.out, 150.0, knowledgeOf(o));
  }
  plotRun(r);
  for (const auto& e : r.events) std::printf("t=%7.3f s  %-16s %s\n", e.t_s, std::string(engine::toString(e.kind)).c_str(), e.text.c_str());
  bool ok = r.pipeline_ok;
  for (const auto& c : r.contacts) {
    const bool right = c.classified == std::string(engine::toString(c.true_class));
    ok = ok && right && c.converged;
    if (c.converged && c.mean_abs_error_m.minCoeff() >= 0.0) {
      std::printf("%s/%s: true %s, classified %s, error [%.2f %.2f %.2f] mm\n", c.obstacle.c_str(), c.element.c_str(),
                  std::string(engine::toString(c.true_class)).c_str(), c.classified.c_str(), c.mean_abs_error_m.x() * 1e3,
                  c.mean_abs_error_m.y() * 1e3, c.mean_abs_error_m.z() * 1e3);
    } else {
      std::printf("%s/%s: true %s, classified %s, not estimated (no estimate of it converged)\n", c.obstacle.c_str(),
                  c.element.c_str(), std::string(engine::toString(c.true_class)).c_str(),
                  c.classified.empty() ? "none" : c.classified.c_str());
    }
  }
  if (!r.failure.empty()) std::printf("failure: %s\n", r.failure.c_str());
  std::printf("simulated %.1f s in %.1f s wall; logs in %s\n", r.sim_s, r.wall_s, o.out.c_str());
  return ok ? 0 : 1;
}

}  // namespace capstan::app::cli

using namespace capstan::app::cli;

int main(int argc, char** argv) {
  const Options o = parse(argc, argv);
  try {
    if (o.command == "demo") return demo(o);
    if (o.command == "pipeline") return pipeline(o);
    if (o.command == "eval") return evaluate(o);
    if (o.command == "generate") return generate(o);
    if (o.command == "merge") return merge(o);
    if (o.command == "export-csv") {
      std::string error;
      const std::string base = o.out.substr(0, o.out.size() - 4);
      if (!engine::exportRunLogCsv(o.positional, base, error)) {
        std::fprintf(stderr, "capstan-run: %s\n", error.c_str());
        return 2;
      }
      if (!error.empty()) std::fprintf(stderr, "capstan-run: %s: %s\n", o.positional.c_str(), error.c_str());
      std::printf("%s.csv and %s.meta.json written from %s\n", base.c_str(), base.c_str(), o.positional.c_str());
      return 0;
    }
    if (o.command == "hw-calibrate") {
      if (o.hw_config.empty()) usage("hw-calibrate needs --hw-config FILE");
      return app::hwCalibrate(o.hw_config, o.poses, o.duration_s > 5.0 ? o.duration_s : 300.0,
                              o.out);
    }
    if (o.command == "rt-check") return app::rtCheck(o.duration_s_given ? o.duration_s : 60.0, 250.0);
    if (o.command == "hw-check") {
      if (o.hw_config.empty()) usage("hw-check needs --hw-config FILE");
      return app::hwCheck(o.hw_config, o.duration_s);
    }
    if (o.command == "script") {
      if (o.positional.empty()) usage("script needs a FILE");
      const engine::SessionScript script = engine::loadSessionScript(o.positional);
      sim::SessionHooks hooks;
#ifdef CAPSTAN_WITH_PLOTS
      // Screenshots of the 3D view without a display: Mesa EGL surfaceless.
      widgets::OffscreenRenderer renderer;
      std::string render_error;
      const auto robot = engine::RobotModel::loadUrdf(engine::RobotModel::defaultUrdfPath());
      widgets::SceneData cell;
      std::optional<ui::ConsoleState> current;
      if (renderer.init(1280, 800, render_error)) {
        app::ensureOffscreenApp();  // the overlay's labels are painted by Qt: fonts need a QGuiApplication
        hooks.scenario_loaded = [&](const sim::Scenario& loaded) {
          cell = app::cellScene(loaded);  // each scenario's own obstacles in its screenshots
          current.reset();
        };
        hooks.on_tick = [&](const engine::Snapshot& snap, const std::optional<Eigen::Vector3d>& truth_B) {
          // What a screenshot draws: the last tick's state.
          if (!current) current.emplace();
          ui::fillConsoleState(snap, truth_B, 0.0, 0.0, 0, &*current);
        };
        hooks.camera = [&](const std::string& preset) {
          renderer.setPreset(preset == "top" ? widgets::SceneGraph::kTop
                             : preset == "side" ? widgets::SceneGraph::kSide
                                                : widgets::SceneGraph::kFront);
          return true;
        };
        hooks.screenshot = [&](const std::string& path) {
          if (!current) return false;
          std::string error;
          if (renderer.render(ui::sceneOf(*current, robot, cell), path, error)) return true;
          std::fprintf(stderr, "capstan-run: %s\n", error.c_str());
          return false;
        };
      } else {
        std::fprintf(stderr, "capstan-run: no offscreen rendering (%s): screenshots are skipped\n", render_error.c_str());
      }
#endif
      const sim::SessionResult r = sim::runSession(script, o.params, o.out, hooks);
      std::printf("%s", r.log.c_str());
      std::printf("%s; %s in %s\n", r.ok ? "session passed" : ("session FAILED: " + r.failure).c_str(),
                  r.wrote_graph ? "session.log, graph.json and the run log" : "session.log", o.out.c_str());
      return r.ok ? 0 : 1;
    }
    usage("unknown command '" + o.command + "'");
  } catch (const engine::ConfigError& e) {
    std::cerr << "capstan-run: " << e.what() << "\n";
    return 2;
  } catch (const std::filesystem::filesystem_error& e) {
    // An output folder that cannot be made or written (--out).
    std::cerr << "capstan-run: cannot create or write " << e.path1().string() << ": " << e.code().message() << "\n";
    return 2;
  }
}
