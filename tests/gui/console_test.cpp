// The console under Xvfb (ctest runs this file through xvfb-run): the window
// on configuration 1, "Run pipeline" clicked, the run to its end; the 3D view
// is not blank and shows the class colours; the e-stop halts the arms.
#include "app/engine_runner.h"
#include "engine/control/robot_model.h"
#include "engine/config/params.h"
#include "../hardware/cell_fakes.h"
#include "engine/backend/replay_backend.h"
#include "engine/hardware/hardware_backend.h"
#include "engine/io/run_log.h"
#include "sim/engine_setup.h"
#include "sim/pipeline_run.h"
#include "sim/scenario.h"
#include "sim/sim_backend.h"
#include "app/cell_scene.h"
#include "ui/console_scene.h"
#include "ui/main_window.h"
#include "widgets/offscreen_renderer.h"
#include "widgets/time_series_plot.h"
#include "widgets/scene_view.h"

#include <cmath>
#include <filesystem>

#include <QApplication>
#include <QChartView>
#include <QImage>
#include <QPushButton>
#include <QDoubleSpinBox>
#include <QSpinBox>
#include <QListWidget>
#include <QDockWidget>
#include <QSettings>
#include <QStandardPaths>
#include <QTest>
#include <QToolBar>
#include <QWheelEvent>
#include <QAction>

#include "engine/run/run_driver.h"
#include "fixed_bridge.h"
#include "eval/contact_scorer.h"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

namespace capstan {
namespace {

// Processes GUI events until pred() or the timeout [s].
bool waitFor(const std::function<bool()>& pred, double timeout_s) {
  QElapsedTimer t;
  t.start();
  while (t.elapsed() < timeout_s * 1000) {
    QApplication::processEvents(QEventLoop::AllEvents, 50);
    if (pred()) return true;
    QTest::qWait(20);
  }
  return pred();
}

struct Console {
  Console()
      : scenario(sim::loadScenario(sim::scenarioPath("config1"))),
        robot(engine::RobotModel::loadUrdf(engine::RobotModel::defaultUrdfPath())),
        backend(scenario, robot),
        eng(robot, sim::engineConfig(scenario, engine::loadParams(engine::defaultParamsPath()), sim::Knowledge::kPerfect)),
        runner(eng, backend),
        window(runner, robot, {}, scenario.max_tension_N) {
    window.resize(1280, 800);
    window.show();
    runner.setSpeed(40.0);  // as fast as the cell allows
    runner.start();
  }
  ~Console() { runner.stop(); }
  bool waitFor(const std::function<bool()>& pred, double timeout_s) { return capstan::waitFor(pred, timeout_s); }
  sim::Scenario scenario;
  engine::RobotModel robot;
  sim::SimBackend backend;
  engine::Engine eng;
  app::EngineRunner runner;
  ui::MainWindow window;
};

TEST(Console, RunPipelineOnConfiguration1EndsWithTwoUnilateralPoints) {
  Console c;
  auto* run = c.window.findChild<QPushButton*>("runPipeline");
  ASSERT_NE(run, nullptr);
  QTest::mouseClick(run, Qt::LeftButton);
  ASSERT_TRUE(c.waitFor([&] { return c.window.tableCount('U') >= 2; }, 60.0))
      << "U points in the table: " << c.window.tableCount('U');
  EXPECT_EQ(c.window.tableCount('B'), 0);
  EXPECT_EQ(c.window.tableCount('F'), 0);
  // The 3D view shows something, including the blue of U points.
  c.waitFor([] { return false; }, 0.5);
  const QImage img = c.window.sceneView()->grabFramebuffer();
  ASSERT_FALSE(img.isNull());
  int blue = 0, distinct = 0;
  QRgb first = img.pixel(0, 0);
  for (int y = 0; y < img.height(); y += 2) {
    for (int x = 0; x < img.width(); x += 2) {
      const QColor col(img.pixel(x, y));
      if (col.blue() > 180 && col.red() < 110 && col.green() < 160) ++blue;
      if (img.pixel(x, y) != first) ++distinct;
    }
  }
  EXPECT_GT(distinct, img.width() * img.height() / 40) << "the view is blank";
  EXPECT_GT(blue, 3) << "no unilateral (blue) feature point drawn";
  // File menu: the graph as JSON with its two U points, the window as a PNG
  // of its size; a file that cannot be written is refused.
  const auto dir = std::filesystem::temp_directory_path() / "capstan_console_save";
  std::filesystem::create_directories(dir);
  const QString graph_file = QString::fromStdString((dir / "graph.json").string());
  ASSERT_TRUE(c.window.saveGraph(graph_file));
  const YAML::Node graph = YAML::LoadFile(graph_file.toStdString());
  int u = 0;
  for (const auto& p : graph["points"]) u += p["class"].as<std::string>() == "U" ? 1 : 0;
  EXPECT_EQ(u, 2);
  const QString shot_file = QString::fromStdString((dir / "shot.png").string());
  ASSERT_TRUE(c.window.saveScreenshot(shot_file));
  EXPECT_EQ(QImage(shot_file).size(), c.window.size());
  EXPECT_FALSE(c.window.saveGraph(QString::fromStdString((dir / "no_such_dir" / "graph.json").string())));
  std::filesystem::remove_all(dir);
}

// True while either arm is commanded to move. In configuration 1 the right
// arm holds still for most of the run (the left one searches), so waiting on
// one arm alone sampled a few brief moves and at times missed them all.
bool armsMoving(const engine::Snapshot& s) {
  return s.command.qdot_right_rad_s.norm() > 1e-3 || s.command.qdot_left_rad_s.norm() > 1e-3;
}

TEST(Console, EstopZeroesTheCommandWithinOneTickAndTheArmsStopWithinTheirLag) {
  Console c;
  QTest::mouseClick(c.window.findChild<QPushButton*>("runPipeline"), Qt::LeftButton);
  ASSERT_TRUE(c.waitFor([&] { return armsMoving(c.eng.snapshot()); }, 20.0)) << "the pipeline never moved an arm";
  QTest::mouseClick(c.window.findChild<QPushButton*>("estop"), Qt::LeftButton);
  const long tick_at_press = c.eng.snapshot().tick;
  ASSERT_TRUE(c.waitFor([&] { return c.eng.snapshot().tick > tick_at_press + 2; }, 5.0));
  {
    const engine::Snapshot& s = c.eng.snapshot();
    EXPECT_EQ(s.status, engine::EngineStatus::kEstop);
    EXPECT_TRUE(s.command.qdot_right_rad_s.isZero());
    EXPECT_TRUE(s.command.qdot_left_rad_s.isZero());
  }
  // The joints follow their command with the arms' first-order lag (20 ms in
  // the default world) and one cycle of delay each way, so the arms
  // themselves are still within 10 time constants, 0.2 s, later.
  const double lag_s = c.scenario.arms.joint_lag_s;
  const long settle_ticks = static_cast<long>(std::ceil((10.0 * lag_s + 0.02) * 250.0)) + 4;
  ASSERT_TRUE(c.waitFor([&] { return c.eng.snapshot().tick > tick_at_press + settle_ticks; }, 10.0));
  c.runner.stop();  // freeze the engine to inspect it
  EXPECT_EQ(c.eng.snapshot().status, engine::EngineStatus::kEstop);
  const auto m = c.backend.read();
  EXPECT_LT(m.left.qdot_rad_s.norm(), 1e-3);
  EXPECT_LT(m.right.qdot_rad_s.norm(), 1e-3);
}

TEST(Console, EscapeStopsTheArmsWithTheFocusInThe3DView) {
  Console c;
  QTest::mouseClick(c.window.findChild<QPushButton*>("runPipeline"), Qt::LeftButton);
  ASSERT_TRUE(c.waitFor([&] { return armsMoving(c.eng.snapshot()); }, 20.0)) << "the pipeline never moved an arm";
  c.window.activateWindow();
  ASSERT_TRUE(QTest::qWaitForWindowActive(&c.window));
  QWindow* view = c.window.sceneView()->glWindow();
  ASSERT_NE(view, nullptr);
  QTest::mouseClick(view, Qt::LeftButton, Qt::NoModifier, QPoint(50, 50));
  QTest::keyClick(view, Qt::Key_Escape);
  ASSERT_TRUE(c.waitFor([&] { return c.eng.snapshot().status == engine::EngineStatus::kEstop; }, 5.0))
      << "Escape in the 3D view did not reach the e-stop shortcut";
}

TEST(Console, PauseFreezesTheEngineAndStepTicksItOnce) {
  Console c;
  auto* pause = c.window.findChild<QPushButton*>("pauseEngine");
  auto* step = c.window.findChild<QPushButton*>("stepEngine");
  ASSERT_NE(pause, nullptr);
  ASSERT_NE(step, nullptr);
  EXPECT_FALSE(step->isEnabled());
  ASSERT_TRUE(c.waitFor([&] { return c.eng.snapshot().tick > 50; }, 10.0));
  QTest::mouseClick(pause, Qt::LeftButton);
  EXPECT_TRUE(step->isEnabled());
  c.waitFor([] { return false; }, 0.3);  // the tick in flight ends
  const long frozen = c.eng.snapshot().tick;
  c.waitFor([] { return false; }, 0.5);
  EXPECT_EQ(c.eng.snapshot().tick, frozen) << "paused, the engine still ticked";
  for (int k = 0; k < 3; ++k) QTest::mouseClick(step, Qt::LeftButton);
  ASSERT_TRUE(c.waitFor([&] { return c.eng.snapshot().tick == frozen + 3; }, 2.0)) << c.eng.snapshot().tick - frozen;
  c.waitFor([] { return false; }, 0.3);
  EXPECT_EQ(c.eng.snapshot().tick, frozen + 3) << "a step ran more than one tick";
  QTest::mouseClick(pause, Qt::LeftButton);
  EXPECT_FALSE(step->isEnabled());
  ASSERT_TRUE(c.waitFor([&] { return c.eng.snapshot().tick > frozen + 20; }, 5.0)) << "unpaused, the engine did not go on";
}

// Bad operator input is refused with a message, never run: a target point
// that does not exist, a force above the safety limit.
TEST(Console, ThePrimitivePanelRefusesBadTargetsAndForces) {
  Console c;
  auto* params = c.window.findChild<QPushButton*>("primitiveParameters");
  ASSERT_NE(params, nullptr);
  QTest::mouseClick(params, Qt::LeftButton);
  auto* dock = c.window.findChild<QDockWidget*>("primitiveDock");
  ASSERT_NE(dock, nullptr);
  EXPECT_TRUE(dock->isVisible());
  QPushButton* prim_c = nullptr;
  QPushButton* prim_a = nullptr;
  for (auto* b : c.window.findChildren<QPushButton*>()) {
    if (b->text() == "Primitive C") prim_c = b;
    if (b->text() == "Primitive A") prim_a = b;
  }
  ASSERT_NE(prim_c, nullptr);
  ASSERT_NE(prim_a, nullptr);
  auto* log = c.window.findChild<QListWidget*>();
  ASSERT_NE(log, nullptr);
  ASSERT_TRUE(c.waitFor([&] { return c.window.refreshes() > 2; }, 5.0));
  auto last = [&] { return log->count() ? log->item(log->count() - 1)->text().toStdString() : std::string(); };
  c.window.findChild<QSpinBox*>("primTarget")->setValue(7);
  QTest::mouseClick(prim_c, Qt::LeftButton);
  EXPECT_NE(last().find("refused"), std::string::npos) << last();
  EXPECT_NE(last().find("does not exist"), std::string::npos) << last();
  c.window.findChild<QSpinBox*>("primTarget")->setValue(-1);
  c.window.findChild<QDoubleSpinBox*>("primTension")->setValue(50.0);
  const std::string primitive_before = c.eng.snapshot().primitive;
  QTest::mouseClick(prim_a, Qt::LeftButton);
  EXPECT_NE(last().find("above the safety limit"), std::string::npos) << last();
  c.waitFor([] { return false; }, 0.3);
  EXPECT_EQ(c.eng.snapshot().primitive, primitive_before) << "a refused primitive ran";
}

// The 3D view of configuration 1 after the scripted pull, from the front,
// against tests/gui/reference/config1_front.png (mean squared error per
// channel under 30, on 0..255). CAPSTAN_REGENERATE_REFERENCE=1 rewrites it.
// A recorded run in the console: the timeline appears; seeking forwards
// re-runs the engine up to the target (the contact found by then is in the
// graph), seeking backwards starts it over (only the grippers again).
TEST(Console, AReplayHasATimelineThatSeeksBothWays) {
  const sim::Scenario sc = sim::loadScenario(sim::scenarioPath("config1"));
  const engine::Params params = engine::loadParams(engine::defaultParamsPath());
  const auto dir = std::filesystem::temp_directory_path() / "capstan_gui_replay";
  std::filesystem::remove_all(dir);
  const runner::RunResult rec =
      sim::runPipeline(sc, params, 5, engine::EstimatorKind::kTwoSensor, dir.string(), 60.0, sim::Knowledge::kPerfect);
  const auto robot = engine::RobotModel::loadUrdf(engine::RobotModel::defaultUrdfPath());
  engine::ReplayBackend backend(engine::loadRunLog(rec.log_base + ".mcap"));
  engine::Engine eng(robot, sim::engineConfig(sc, params, sim::Knowledge::kPerfect));
  app::EngineRunner runner(eng, backend);
  runner.setReplayPipeline(true);
  ui::MainWindow window(runner, robot, app::cellScene(sc), sc.max_tension_N);
  window.resize(1280, 800);
  window.show();
  runner.setSpeed(4.0);
  runner.start();
  auto* bar = window.findChild<QToolBar*>("timeline");
  ASSERT_NE(bar, nullptr);
  ASSERT_TRUE(waitFor([&] { return bar->isVisible(); }, 10.0));
  EXPECT_NEAR(window.state().timeline_duration_s, 60.0, 0.1);
  runner.seek(55.0);
  ASSERT_TRUE(waitFor([&] { return window.state().timeline_s > 54.9 && window.state().timeline_s < 58.0; }, 20.0))
      << window.state().timeline_s;
  EXPECT_GE(window.state().graph.points().size(), 3u) << "the first peg, found at about 47 s";
  runner.seek(2.0);
  ASSERT_TRUE(waitFor([&] { return window.state().timeline_s < 3.0; }, 20.0)) << window.state().timeline_s;
  EXPECT_EQ(window.state().graph.points().size(), 2u) << "started over: the grippers only";
  runner.stop();
}

// The console on the hardware backend, against the loopback fakes of the
// controller and the boxes: the hardware bar, "Bias sensors" reaching both
// boxes, a silent arm shown as a fault naming it, "Reset fault" once the
// controller is back.
TEST(Console, OnTheHardwareBackendTheOperatorSeesAFaultAndResetsIt) {
  using capstan::testing::FakeEgmController;
  using capstan::testing::FakeNetFtBox;
  const auto robot = engine::RobotModel::loadUrdf(engine::RobotModel::defaultUrdfPath());
  FakeNetFtBox ft_r("127.0.0.1", 1e6, 1e6), ft_l("127.0.0.1", 1e6, 1e6);
  ft_r.start();
  ft_l.start();
  hardware::HardwareConfig hw =
      hardware::loadHardwareConfig(std::string(CAPSTAN_RESOURCE_DIR) + "/hardware/yumi_cell.yaml");
  for (hardware::ArmConfig* a : {&hw.right, &hw.left}) {
    hardware::Endpoint::parse("127.0.0.1", 0, a->egm.local);
    hardware::Endpoint::parse("127.0.0.1", 0, a->egm.controller);
    hardware::Endpoint::parse("127.0.0.1", 0, a->ft.local);
  }
  hardware::Endpoint::parse("127.0.0.1", ft_r.port(), hw.right.ft.sensor);
  hardware::Endpoint::parse("127.0.0.1", ft_l.port(), hw.left.ft.sensor);
  // The GUI shares the cores with other tests: the wide watchdog.
  hw.egm_missed_cycles = capstan::testing::kWideEgmMissedCycles;
  hw.ft_timeout_s = capstan::testing::kWideFtTimeout_s;
  hardware::HardwareBackend backend(hw, robot);
  std::string error;
  ASSERT_TRUE(backend.connect(error)) << error;
  auto egm_r = std::make_unique<FakeEgmController>("127.0.0.1", backend.egmPort(engine::Arm::kRight));
  auto egm_l = std::make_unique<FakeEgmController>("127.0.0.1", backend.egmPort(engine::Arm::kLeft));
  egm_r->start();
  egm_l->start();
  engine::Engine eng(robot, hardware::hardwareEngineConfig(hw, engine::loadParams(engine::defaultParamsPath())));
  app::EngineRunner runner(eng, backend);
  ui::MainWindow window(runner, robot, {}, hw.cell.safety.max_tension_N);
  window.resize(1280, 800);
  window.show();
  runner.start();
  auto status = [&] { return window.state().snapshot.measurement.status; };
  ASSERT_TRUE(waitFor([&] { return status() == engine::BackendStatus::kOk; }, 10.0))
      << window.state().snapshot.measurement.status_text;
  EXPECT_EQ(window.state().backend, "hardware");
  auto* bar = window.findChild<QToolBar*>("hardware");
  ASSERT_NE(bar, nullptr);
  EXPECT_TRUE(bar->isVisible());
  auto action = [&](const QString& text) -> QAction* {
    for (QAction* a : bar->actions()) {
      if (a->text() == text) return a;
    }
    return nullptr;
  };
  ASSERT_NE(action("Bias sensors"), nullptr);
  action("Bias sensors")->trigger();
  EXPECT_TRUE(waitFor([&] { return ft_r.biasRequests() == 1 && ft_l.biasRequests() == 1; }, 5.0));
  // The left controller falls silent: a fault, named, and the arms held.
  egm_l->stopSending();
  ASSERT_TRUE(waitFor([&] { return status() == engine::BackendStatus::kFault; }, 5.0));
  EXPECT_NE(window.state().snapshot.measurement.status_text.find("egm left"), std::string::npos)
      << window.state().snapshot.measurement.status_text;
  EXPECT_EQ(window.state().snapshot.status, engine::EngineStatus::kFault);
  // Back, and released by the operator. A controller starts its sequence
  // over; the client takes that only after a silence (a restart), so the
  // new one starts after it, not at whatever moment the GUI saw the fault.
  QTest::qWait(static_cast<int>(1000 * hardware::SequenceTracker::kRestartSilence_s) + 100);
  egm_l = std::make_unique<FakeEgmController>("127.0.0.1", backend.egmPort(engine::Arm::kLeft));
  egm_l->start();
  QTest::qWait(500);
  EXPECT_EQ(status(), engine::BackendStatus::kFault) << "a fault latches until the operator resets";
  action("Reset fault")->trigger();
  EXPECT_TRUE(waitFor([&] { return status() == engine::BackendStatus::kOk; }, 5.0))
      << window.state().snapshot.measurement.status_text << [&] {
           std::string t;
           for (const auto& st : backend.streamStats()) {
             t += "\nreceived " + std::to_string(st.received) + " foreign " + std::to_string(st.foreign) + " malformed " +
                  std::to_string(st.malformed) + " out_of_order " + std::to_string(st.out_of_order) + " restarts " +
                  std::to_string(st.restarts) + " age " + std::to_string(st.age_s);
           }
           return t;
         }();
  runner.stop();
  backend.stop();
}

// Paused, a plot scrolls back (Shift + wheel) and zooms (wheel) over the
// whole buffer; a double click returns to the window.
TEST(Plot, PausedItScrollsBackAndZooms) {
  widgets::TimeSeriesPlot plot("test", {"a", "b"}, "u");
  plot.resize(600, 300);
  plot.show();
  for (int i = 0; i <= 6000; ++i) plot.add(i * 0.01, {std::sin(i * 0.01), i % 500 < 250 ? 1.0 : std::nan("")});
  plot.setWindow(10.0);
  plot.refresh(true);
  QApplication::processEvents();
  EXPECT_NEAR(plot.timeRange().first, 50.0, 1e-9);
  EXPECT_NEAR(plot.timeRange().second, 60.0, 1e-9);
  plot.setPaused(true);
  QWidget* viewport = plot.findChild<QChartView*>()->viewport();
  const QPointF at(viewport->width() / 2.0, viewport->height() / 2.0);
  auto wheel = [&](int delta, Qt::KeyboardModifiers mods) {
    QWheelEvent e(at, viewport->mapToGlobal(at), QPoint(), QPoint(0, delta), Qt::NoButton, mods, Qt::NoScrollPhase, false);
    QApplication::sendEvent(viewport, &e);
  };
  for (int i = 0; i < 6; ++i) wheel(120, Qt::ShiftModifier);  // back in time
  EXPECT_LT(plot.timeRange().second, 52.0);
  EXPECT_NEAR(plot.timeRange().second - plot.timeRange().first, 10.0, 1e-6);
  const double before = plot.timeRange().second - plot.timeRange().first;
  wheel(120, Qt::NoModifier);  // zoom in
  EXPECT_NEAR(plot.timeRange().second - plot.timeRange().first, 0.8 * before, 1e-6);
  QMouseEvent dbl(QEvent::MouseButtonDblClick, at, viewport->mapToGlobal(at), Qt::LeftButton, Qt::LeftButton, Qt::NoModifier);
  QApplication::sendEvent(viewport, &dbl);
  EXPECT_NEAR(plot.timeRange().second, 60.0, 1e-9);
  plot.setPaused(false);
}

// The headless path of scripted sessions: Mesa EGL surfaceless, no window
// system at all. The picture is not blank and shows a U point's blue.
TEST(Offscreen, RendersTheSceneWithoutADisplay) {
  const sim::Scenario sc = sim::loadScenario(sim::scenarioPath("config1"));
  widgets::SceneData d = app::cellScene(sc);
  widgets::SceneData::Point u;
  u.p = Eigen::Vector3d(0.44, -0.05, 0.03);
  u.cls = 'U';
  d.points.push_back(u);
  d.tcp_R = Eigen::Vector3d(0.40, -0.15, 0.03);
  d.tcp_L = Eigen::Vector3d(0.40, 0.15, 0.03);
  d.edges.push_back({d.tcp_R, u.p, 2.0});
  widgets::OffscreenRenderer r;
  std::string error;
  ASSERT_TRUE(r.init(640, 400, error)) << error;
  const auto path = (std::filesystem::temp_directory_path() / "capstan_offscreen.png").string();
  ASSERT_TRUE(r.render(d, path, error)) << error;
  const QImage img(QString::fromStdString(path));
  ASSERT_EQ(img.width(), 640);
  long blue = 0, not_background = 0;
  const QColor bg = QColor::fromRgbF(0.93f, 0.94f, 0.96f);
  for (int y = 0; y < img.height(); ++y) {
    for (int x = 0; x < img.width(); ++x) {
      const QColor c = img.pixelColor(x, y);
      if (std::abs(c.red() - bg.red()) + std::abs(c.green() - bg.green()) + std::abs(c.blue() - bg.blue()) > 30) ++not_background;
      if (c.blue() > 120 && c.blue() > c.red() + 60 && c.blue() > c.green() + 40) ++blue;
    }
  }
  EXPECT_GT(not_background, 640 * 400 / 10) << "the table fills a good part of the view";
  EXPECT_GT(blue, 20) << "the U point";
  // Another preset gives another picture.
  r.setPreset(widgets::SceneGraph::kTop);
  const auto top = (std::filesystem::temp_directory_path() / "capstan_offscreen_top.png").string();
  ASSERT_TRUE(r.render(d, top, error)) << error;
  EXPECT_NE(QImage(QString::fromStdString(top)), img);
}

// The reference was made of stop 45's run (the wrists' drift unfollowed:
// stop 46's follow moves the run at 60 s by a phase); the test is of the
// drawing, not the pipeline.
TEST(Console, TheSceneMatchesItsReferenceImage) {
  const sim::Scenario sc = sim::loadScenario(sim::scenarioPath("config1"));
  const auto robot = engine::RobotModel::loadUrdf(engine::RobotModel::defaultUrdfPath());
  sim::SimBackend backend(sc, robot);
  engine::Params params = engine::loadParams(engine::defaultParamsPath());
  params.pipeline.drift_tau_s = 0.0;
  engine::Engine eng(robot, sim::engineConfig(sc, params, sim::Knowledge::kPerfect));
  eng.startPipeline();
  engine::RunDriver driver(eng, backend);
  eval::ContactScorer scorer;  // the active estimate's truth marker
  driver.addObserver(scorer);
  for (int k = 0; k < 250 * 60; ++k) driver.tick();  // 60 s: lowered, wrapped on the pegs
  ui::ConsoleState state;
  ui::fillConsoleState(eng.snapshot(), scorer.activeTruthB(eng.snapshot()), 0.0, 0.0, 0, &state);
  FixedBridge bridge(state);
  ui::MainWindow window(bridge, robot, app::cellScene(sc), sc.max_tension_N);
  window.resize(1280, 800);
  window.show();
  window.refresh();
  window.sceneView()->setPreset(widgets::SceneView::Preset::kFront);
  for (int i = 0; i < 10; ++i) {
    QApplication::processEvents();
    QTest::qWait(20);
  }
  const QImage img = window.sceneView()->grabFramebuffer().convertToFormat(QImage::Format_RGB32);
  const QString ref_path = QString(CAPSTAN_SOURCE_DIR) + "/tests/gui/reference/config1_front.png";
  if (qEnvironmentVariableIsSet("CAPSTAN_REGENERATE_REFERENCE")) {
    ASSERT_TRUE(img.save(ref_path, "PNG"));
    GTEST_SKIP() << "reference regenerated: " << ref_path.toStdString();
  }
  QImage ref(ref_path);
  ASSERT_FALSE(ref.isNull()) << "missing " << ref_path.toStdString() << " (CAPSTAN_REGENERATE_REFERENCE=1 writes it)";
  ref = ref.convertToFormat(QImage::Format_RGB32);
  ASSERT_EQ(ref.size(), img.size());
  double sq = 0.0;
  for (int y = 0; y < img.height(); ++y) {
    for (int x = 0; x < img.width(); ++x) {
      const QColor a(img.pixel(x, y)), b(ref.pixel(x, y));
      sq += std::pow(a.red() - b.red(), 2) + std::pow(a.green() - b.green(), 2) + std::pow(a.blue() - b.blue(), 2);
    }
  }
  const double mse = sq / (3.0 * img.width() * img.height());
  EXPECT_LT(mse, 30.0) << "the 3D view differs from its reference";
}

}  // namespace
}  // namespace capstan

int main(int argc, char** argv) {
  qputenv("QT_QPA_PLATFORM", qgetenv("QT_QPA_PLATFORM").isEmpty() ? "xcb" : qgetenv("QT_QPA_PLATFORM"));
  QApplication app(argc, argv);
  // The window restores its layout from QSettings: tests start from none.
  QStandardPaths::setTestModeEnabled(true);
  QSettings("Capstan", "console").clear();
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
