// capstan-console: the operator console, on the simulated cell (default),
// the real cell or a recording.
//   capstan-console [--scenario FILE] [--params FILE] [--run-pipeline] [--edit-cell] [--record DIR]
//                   [--backend sim | hardware --hw-config FILE | replay --log FILE.mcap]
//                   [--quit-after SECONDS [--screenshot FILE]]
#include "app/engine_runner.h"
#include "app/qt_env.h"
#include "engine/backend/replay_backend.h"
#include "engine/hardware/hardware_backend.h"
#include "engine/io/run_log.h"
#include "engine/control/robot_model.h"
#include "engine/io/config_error.h"
#include "engine/config/params.h"
#include "engine/pipeline/pipeline.h"
#include "sim/engine_setup.h"
#include "sim/pipeline_run.h"
#include "sim/scenario.h"
#include "engine/io/session_script.h"
#include "sim/session_runner.h"
#include "sim/sim_backend.h"
#include "app/cell_editor.h"
#include "app/cell_scene.h"
#include "ui/console_scene.h"
#include "ui/main_window.h"
#include "widgets/scene_view.h"

#include <QApplication>
#include <QDockWidget>
#include <QMenuBar>
#include <QScrollArea>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <QElapsedTimer>
#include <QImageWriter>
#include <QTimer>

#include <cmath>
#include <cstdio>
#include <atomic>
#include <iostream>
#include <mutex>
#include <thread>

namespace {

using namespace capstan;

// The bridge of a scripted session: the session ticks the engine on a worker
// thread (sim::runSession); each tick publishes a state here and applies the
// operator's commands.
class SessionBridge : public ui::ConsoleBridge {
 public:
  void onTick(const engine::Snapshot& snap, const std::optional<Eigen::Vector3d>& truth_B) {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (const auto& ev : snap.events) events_.push_back(ev);
    if (++ticks_ % 8 != 0 && snap.events.empty()) return;  // the window refreshes at 30 Hz anyway
    ui::fillConsoleState(snap, truth_B, 0.0, 0.0, 0, &state_);
    fresh_ = true;
  }
  /// The operator's commands since the last tick (the session applies them).
  std::vector<engine::EngineCommand> takeCommands() {
    const std::lock_guard<std::mutex> lock(mutex_);
    std::vector<engine::EngineCommand> out;
    out.swap(commands_);
    return out;
  }
  bool estop() const { return estop_.load(); }
  bool take(ui::ConsoleState* out) override {
    const std::lock_guard<std::mutex> lock(mutex_);
    if (!fresh_) return false;
    *out = state_;
    out->events = std::move(events_);
    events_.clear();
    fresh_ = false;
    return true;
  }
  void post(const engine::EngineCommand& c) override {
    const std::lock_guard<std::mutex> lock(mutex_);
    commands_.push_back(c);
  }
  void setEstop(bool on) override { estop_.store(on); }
  void setSpeed(double) override {}
  void setPaused(bool) override {}

 private:
  std::mutex mutex_;
  std::vector<engine::EngineCommand> commands_;
  std::vector<engine::PipelineEvent> events_;
  ui::ConsoleState state_;
  bool fresh_ = false;
  long ticks_ = 0;
  std::atomic<bool> estop_{false};
};

// capstan-console --script FILE: the session in the window, with pictures.
int runScript(QApplication& app, const std::string& script_file, const std::string& params_file, const std::string& out) {
  const engine::SessionScript script = engine::loadSessionScript(script_file);
  std::string first = "config1";
  for (const auto& st : script.steps) {
    if (st.kind == engine::ScriptStep::Kind::kLoadScenario) {
      first = st.text;
      break;
    }
  }
  const sim::Scenario sc = sim::loadScenario(sim::resolveScenario(first));
  const auto robot = engine::RobotModel::loadUrdf(engine::RobotModel::defaultUrdfPath());
  SessionBridge bridge;
  ui::MainWindow window(bridge, robot, app::cellScene(sc), sc.max_tension_N);
  window.resize(1400, 900);
  window.show();
  sim::SessionHooks hooks;
  hooks.scenario_loaded = [&](const sim::Scenario& loaded) {
    widgets::SceneData cell = app::cellScene(loaded);
    QMetaObject::invokeMethod(&window, [&] { window.startCell(cell); }, Qt::BlockingQueuedConnection);
  };
  hooks.on_tick = [&](const engine::Snapshot& snap, const std::optional<Eigen::Vector3d>& truth_B) {
    bridge.onTick(snap, truth_B);
  };
  hooks.commands = [&] { return bridge.takeCommands(); };
  hooks.estop = [&] { return bridge.estop(); };
  hooks.camera = [&](const std::string& preset) {
    QMetaObject::invokeMethod(&window, [&] {
      using P = widgets::SceneView::Preset;
      window.sceneView()->setPreset(preset == "top" ? P::kTop : preset == "side" ? P::kSide : P::kFront);
    }, Qt::BlockingQueuedConnection);
    return true;
  };
  hooks.screenshot = [&](const std::string& path) {
    bool ok = false;
    QMetaObject::invokeMethod(&window, [&] {
      window.refresh();
      window.sceneView()->repaint();
      QApplication::processEvents();
      ok = widgets::SceneView::grabWithScene(window, window.sceneView()).save(QString::fromStdString(path), "PNG");
    }, Qt::BlockingQueuedConnection);
    return ok;
  };
  sim::SessionResult result;
  std::thread worker([&] {
    result = sim::runSession(script, params_file, out, hooks);
    QMetaObject::invokeMethod(&app, [&] { app.quit(); }, Qt::QueuedConnection);
  });
  app.exec();
  worker.join();
  std::printf("%s", result.log.c_str());
  std::printf("%s; %s in %s\n", result.ok ? "session passed" : ("session FAILED: " + result.failure).c_str(),
              result.wrote_graph ? "screenshots, session.log, graph.json and the run log" : "session.log",
              out.c_str());
  return result.ok ? 0 : 1;
}

}  // namespace

const char* const kUsage =
    "usage: capstan-console [--scenario FILE] [--params FILE] [--run-pipeline] [--edit-cell] [--record DIR]\n"
    "                       [--backend sim | --backend hardware --hw-config FILE | --backend replay --log FILE.mcap]\n"
    "                       [--script FILE [--out DIR]]\n"
    "                       [--quit-after SECONDS [--screenshot FILE]]   (quit after SECONDS, printing the rates;\n"
    "                                                                    the screenshot is taken then)\n";

int main(int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--help" || std::string(argv[i]) == "-h") {
      std::cout << kUsage;
      return 0;
    }
  }
  // Qt aborts without a display; say what to do instead.
  if (std::getenv("DISPLAY") == nullptr && std::getenv("WAYLAND_DISPLAY") == nullptr &&
      std::getenv("QT_QPA_PLATFORM") == nullptr) {
    std::cerr << "capstan-console: no display (DISPLAY is not set). Run it under `xvfb-run -a`, or headless with\n"
                 "  build/bin/capstan-run script resources/scripts/demo.yaml --out out/demo   (screenshots rendered offscreen)\n";
    return 2;
  }
  app::ensureXdgRuntimeDir();
  QApplication app(argc, argv);
  std::string scenario_file = sim::scenarioPath("config1");
  std::string params_file = engine::defaultParamsPath();
  std::string screenshot;
  double quit_after = -1.0;
  bool run_pipeline = false;
  bool edit_cell = false;  // open the cell editor at start
  bool scenario_given = false;
  std::string script_file, out_dir = "out/session";
  std::string backend_name = "sim", hw_config, log_file, record_dir;
  const QStringList args = app.arguments();
  for (int i = 1; i < args.size(); ++i) {
    const std::string a = args[i].toStdString();
    auto value = [&]() -> std::string {
      if (i + 1 >= args.size()) {
        std::cerr << "capstan-console: " << a << " needs a value\n";
        std::exit(2);
      }
      return args[++i].toStdString();
    };
    if (a == "--scenario") {
      scenario_file = value();
      scenario_given = true;
    }
    else if (a == "--params") params_file = value();
    else if (a == "--screenshot") screenshot = value();
    else if (a == "--quit-after") {
      const std::string v = value();
      char* end = nullptr;
      quit_after = std::strtod(v.c_str(), &end);
      if (v.empty() || *end != '\0' || !(quit_after > 0.0 && quit_after <= 86400.0)) {
        std::cerr << "capstan-console: --quit-after: '" << v << "' is not a number of seconds in (0, 86400]\n";
        return 2;
      }
    }
    else if (a == "--run-pipeline") run_pipeline = true;
    else if (a == "--edit-cell") edit_cell = true;
    else if (a == "--script") script_file = value();
    else if (a == "--out") out_dir = value();
    else if (a == "--backend") {
      backend_name = value();
      if (backend_name != "sim" && backend_name != "hardware" && backend_name != "replay") {
        std::cerr << "capstan-console: --backend '" << backend_name << "' is not sim, hardware or replay\n";
        return 2;
      }
    } else if (a == "--hw-config") hw_config = value();
    else if (a == "--log") log_file = value();
    else if (a == "--record") record_dir = value();
    else {
      std::cerr << "capstan-console: unknown option '" << a << "'\n" << kUsage;
      return 2;
    }
  }
  if (!screenshot.empty()) {
    // Checked now, not after the whole run: the folder must exist.
    const std::filesystem::path dir = std::filesystem::absolute(screenshot).parent_path();
    if (!std::filesystem::is_directory(dir)) {
      std::cerr << "capstan-console: --screenshot: the folder " << dir.string() << " does not exist\n";
      return 2;
    }
  }
  if (!screenshot.empty() && quit_after <= 0.0) {
    std::cerr << "capstan-console: --screenshot is taken when --quit-after ends the run: give --quit-after SECONDS\n";
    return 2;
  }
  try {
    if (!script_file.empty()) return runScript(app, script_file, params_file, out_dir);
    const engine::Params params = engine::loadParams(params_file);
    const auto robot = engine::RobotModel::loadUrdf(engine::RobotModel::defaultUrdfPath());
    // The backend: the simulated cell, the real one, or a recording.
    std::unique_ptr<engine::Backend> backend;
    engine::EstimatorKind replay_estimator = engine::EstimatorKind::kTwoSensor;
    engine::EngineConfig config;
    widgets::SceneData cell;
    double max_tension_N = 6.0;
    engine::RunLogMeta meta;
    meta.backend = backend_name;
    if (backend_name == "hardware") {
      if (hw_config.empty()) throw engine::ConfigError("(command line)", "--hw-config", "--backend hardware needs it");
      const hardware::HardwareConfig hw = hardware::loadHardwareConfig(hw_config);
      auto b = std::make_unique<hardware::HardwareBackend>(hw, robot);
      std::string error;
      if (!b->connect(error)) {
        std::cerr << "capstan-console: " << error << "\n";
        return 2;
      }
      config = hardware::hardwareEngineConfig(hw, params);
      max_tension_N = hw.cell.safety.max_tension_N;
      meta.control_rate_hz = hw.control_rate_hz;
      meta.scenario = "hardware";
      meta.hw_config_file = hw_config;
      backend = std::move(b);
    } else if (backend_name == "replay") {
      if (log_file.empty()) throw engine::ConfigError("(command line)", "--log", "--backend replay needs a run log");
      engine::RecordedRun rec = engine::loadRunLog(log_file);
      meta = rec.meta;
      meta.backend = "replay";
      if (!rec.meta.scenario_file.empty() || scenario_given) {
        const sim::Scenario sc = sim::loadScenario(scenario_given ? scenario_file : rec.meta.scenario_file);
        config = sim::recordedEngineConfig(rec.meta, log_file, sc, params);
        cell = app::cellScene(sc);
        max_tension_N = sc.max_tension_N;
      } else {
        config = hardware::hardwareEngineConfig(hardware::loadHardwareConfig(rec.meta.hw_config_file), params);
      }
      replay_estimator = runner::recordedPipeline(meta, log_file, config.params);  // the pipeline the recording ran
      backend = std::make_unique<engine::ReplayBackend>(std::move(rec));
    } else {
      const sim::Scenario sc = sim::loadScenario(scenario_file);
      backend = std::make_unique<sim::SimBackend>(sc, robot);
      config = sim::engineConfig(sc, params);
      cell = app::cellScene(sc);
      max_tension_N = sc.max_tension_N;
      meta = sim::runLogMeta(sc, *backend);
    }
    engine::Engine eng(robot, config);
    app::EngineRunner runner(eng, *backend);
    runner.setReplayPipeline(backend_name == "replay", replay_estimator);
    if (!record_dir.empty()) {
      std::filesystem::create_directories(record_dir);
      const std::string base = record_dir + "/" + (meta.scenario.empty() ? backend_name : meta.scenario) + "_console";
      std::string error;
      if (!runner.record(base, meta, error)) {
        std::cerr << "capstan-console: " << error << "\n";
        return 2;
      }
      std::printf("recording every tick to %s.mcap (replay it: capstan-console --backend replay --log %s.mcap)\n",
                  base.c_str(), base.c_str());
    }
    ui::MainWindow window(runner, robot, cell, max_tension_N);
    // What the operator is looking at: the scenario (or the recording, or the cell).
    const std::string what = backend_name == "hardware" ? "the real cell (" + hw_config + ")"
                             : backend_name == "replay" ? "replay of " + log_file
                                                        : (meta.scenario.empty() ? scenario_file : meta.scenario) + " (simulated cell)";
    window.setWindowTitle(QString::fromStdString("Capstan operator console: " + what));
    // The cell editor (simulated cell): hidden until Cell > Cell editor.
    if (backend_name == "sim") {
      auto* editor = new app::CellEditor(sim::loadScenario(scenario_file));
      auto* dock = new QDockWidget("Cell editor", &window);
      dock->setObjectName("cellEditorDock");
      auto* scroll = new QScrollArea;
      scroll->setWidget(editor);
      scroll->setWidgetResizable(true);
      dock->setWidget(scroll);
      window.addDockWidget(Qt::LeftDockWidgetArea, dock);
      dock->setVisible(edit_cell);
      window.menuBar()->addMenu("Cell")->addAction(dock->toggleViewAction());
      QObject::connect(window.sceneView(), &widgets::SceneView::tableClicked, editor, [editor, dock](double x, double y) {
        if (dock->isVisible()) editor->placeAt(x, y);
      });
      QObject::connect(editor, &app::CellEditor::cellChanged, &window, [&window, editor] { window.setCell(editor->cellScene()); });
    }
    window.resize(1400, 900);
    window.show();
    runner.start();
    if (run_pipeline) window.runPipeline();
    // The rates over the session, for the README's bars.
    QElapsedTimer clock;
    clock.start();
    bool screenshot_failed = false;
    if (quit_after > 0.0) {
      QTimer::singleShot(static_cast<int>(quit_after * 1000), &window, [&] {
        const double s = clock.elapsed() / 1000.0;
        std::printf("over %.1f s: 3D view %.1f frames/s, plots %.1f refreshes/s, engine %.0f ticks/s, %ld deadline misses"
                    " (engine thread %s)\n",
                    s, window.sceneView()->frames() / s, window.plotRefreshes() / s, window.state().tick_rate_hz,
                    window.state().deadline_misses, runner.realtime() ? (runner.memoryLocked() ? "SCHED_FIFO, memory locked" : "SCHED_FIFO") : "normal priority");
        if (!screenshot.empty()) {
          QImageWriter writer(QString::fromStdString(screenshot), "PNG");
          const bool ok = writer.write(widgets::SceneView::grabWithScene(window, window.sceneView()));
          if (ok) {
            std::printf("screenshot %s: written (refreshes %ld)\n", screenshot.c_str(), window.refreshes());
          } else {
            std::fprintf(stderr, "capstan-console: screenshot %s not written: %s\n", screenshot.c_str(),
                         writer.errorString().toStdString().c_str());
            screenshot_failed = true;
          }
        }
        app.quit();
      });
    }
    const int rc = app.exec();
    runner.stop();
    backend->stop();
    return rc != 0 ? rc : screenshot_failed ? 1 : 0;
  } catch (const engine::ConfigError& e) {
    std::cerr << "capstan-console: " << e.what() << "\n";
    return 2;
  }
}
