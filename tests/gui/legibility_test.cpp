// The console as an operator reads it (issue 18): the plots' legends and
// colours, the feature points' labels and selection shared by the table and
// the 3D view, the status panel in words, and the cell editor's round trip.
// Runs in console_test (under xvfb-run).
#include "app/cell_editor.h"
#include "app/cell_scene.h"
#include "engine/config/params.h"
#include "engine/control/robot_model.h"
#include "engine/run/run_driver.h"
#include "eval/contact_scorer.h"
#include "fixed_bridge.h"
#include "sim/engine_setup.h"
#include "sim/scenario.h"
#include "sim/scenario_generator.h"
#include "sim/sim_backend.h"
#include "ui/console_bridge.h"
#include "ui/main_window.h"
#include "widgets/scene_view.h"
#include "widgets/time_series_plot.h"

#include <QApplication>
#include <QDoubleSpinBox>
#include <QTableWidget>
#include <QTest>

#include <filesystem>

#include <gtest/gtest.h>

namespace capstan {
namespace {

void pump(int ms) {
  for (int i = 0; i < ms / 20; ++i) {
    QApplication::processEvents();
    QTest::qWait(20);
  }
}

TEST(Legibility, OneQuantityHasOneColourInEveryPlotAndEverySeriesALegendEntry) {
  using widgets::quantityColour;
  // x red, y green, z blue; the same x in the wrist, pull, error and estimate plots.
  EXPECT_EQ(quantityColour("Fx", 0), quantityColour("x", 0));
  EXPECT_EQ(quantityColour("R fx", 0), quantityColour("x", 3));
  EXPECT_EQ(quantityColour("Fz", 2), quantityColour("z", 7));
  EXPECT_NE(quantityColour("Fx", 0), quantityColour("Fy", 1));
  EXPECT_NE(quantityColour("Fx", 0), quantityColour("Tx", 3)) << "a torque is a shade apart from its force";
  EXPECT_NE(quantityColour("R fx", 0), quantityColour("L fx", 3)) << "the two wrists apart";
  widgets::TimeSeriesPlot plot("wrist", {"Fx", "Fy", "Fz", "Tx", "Ty", "Tz"}, "N, N m");
  plot.resize(600, 300);
  plot.show();
  for (int i = 0; i < 100; ++i) plot.add(i * 0.01, {0.05, 1.97, 2.5, 0.0, 0.0, 0.001});
  plot.addMarker(0.5, "converged");
  plot.refresh(true);
  const QStringList legend = plot.legendEntries();
  EXPECT_EQ(legend, (QStringList{"Fx", "Fy", "Fz", "Tx", "Ty", "Tz", "converged"}));
  plot.setSeriesName(0, "0G-1U");
  EXPECT_EQ(plot.legendEntries().front(), "0G-1U");
  // The value under the cursor, with its unit; a hidden series is not listed.
  plot.setSeriesVisible(1, false);
  const QString at = plot.valuesAt(0.5);
  EXPECT_TRUE(at.startsWith("t 0.50 s")) << at.toStdString();
  EXPECT_TRUE(at.contains("Fz  2.5 N, N m")) << at.toStdString();
  EXPECT_FALSE(at.contains("Fy")) << at.toStdString();
}

TEST(Legibility, TheStatusSaysThePhaseTheLegAndTheContactBeingEstimated) {
  engine::Snapshot s;
  EXPECT_EQ(ui::describePipeline(s), "no pipeline");
  s.pipeline_running = true;
  s.pipeline_state = "search back and forth (A)";
  s.pipeline_progress.phase = engine::PipelineProgress::Phase::kSearch;
  s.pipeline_progress.leg = 2;
  s.pipeline_progress.legs = 3;
  engine::ContactRecord first, second;
  first.key = 3;
  second.key = 7;
  s.contacts = {first, second};
  s.estimate.valid = true;
  s.estimate.key = 7;
  s.estimate.eigenvalues_m2 = Eigen::Vector3d(1e-7, 2e-6, 6.1e-6);
  s.estimate.bound_m2 = 4e-6;
  EXPECT_EQ(ui::describePipeline(s),
            "search, leg 2 of 3: search back and forth (A); estimating contact 2: largest eigenvalue 6.1 mm^2, bound 4 mm^2");
}

// Configuration 1, 60 s into the pipeline (lowered, wrapped on the pegs),
// shown once by a window.
// The console's scenes at 60 s of configuration 1 as their references were
// made: with the wrists' drift unfollowed (pipeline.drift_tau_s 0, stop 45's
// run), which the follow of stop 46 moves by a phase (the grippers 26 mm
// further on at 60 s). They test the drawing, not the pipeline.
engine::Params stop45Params() {
  engine::Params p = engine::loadParams(engine::defaultParamsPath());
  p.pipeline.drift_tau_s = 0.0;
  return p;
}

struct AtSixtySeconds {
  AtSixtySeconds()
      : sc(sim::loadScenario(sim::scenarioPath("config1"))),
        robot(engine::RobotModel::loadUrdf(engine::RobotModel::defaultUrdfPath())),
        backend(sc, robot),
        eng(robot, sim::engineConfig(sc, stop45Params(), sim::Knowledge::kPerfect)) {
    eng.startPipeline();
    engine::RunDriver driver(eng, backend);
    eval::ContactScorer scorer;
    driver.addObserver(scorer);
    for (int k = 0; k < 250 * 60; ++k) driver.tick();
    ui::fillConsoleState(eng.snapshot(), scorer.activeTruthB(eng.snapshot()), 0.0, 0.0, 0, &state);
  }
  sim::Scenario sc;
  engine::RobotModel robot;
  sim::SimBackend backend;
  engine::Engine eng;
  ui::ConsoleState state;
};

TEST(Legibility, APointSelectedInTheTableIsHighlightedInTheViewAndAClickInTheViewSelectsItsRow) {
  AtSixtySeconds at;
  FixedBridge bridge(at.state);
  ui::MainWindow window(bridge, at.robot, app::cellScene(at.sc), at.sc.max_tension_N);
  window.resize(1280, 800);
  window.show();
  window.refresh();
  window.sceneView()->setPreset(widgets::SceneView::Preset::kTop);
  pump(300);
  // The status panel names the state the engine is in.
  EXPECT_NE(window.pipelineStatusText().indexOf(QString::fromStdString(at.eng.snapshot().pipeline_state)), -1)
      << window.pipelineStatusText().toStdString();
  EXPECT_TRUE(window.pipelineStatusText().startsWith("search, leg ")) << window.pipelineStatusText().toStdString();
  EXPECT_GT(window.pipelineProgressPercent(), 0);
  auto* table = window.findChild<QTableWidget*>("featureTable");
  ASSERT_NE(table, nullptr);
  ASSERT_GE(table->rowCount(), 3) << "two grippers and a contact at least";
  const int contact = 1;
  QPoint px;
  ASSERT_TRUE(window.sceneView()->pointPosition(contact, &px));
  const QImage before = window.sceneView()->grabFramebuffer();
  table->selectRow(contact);
  pump(200);
  EXPECT_EQ(window.sceneView()->selected(), contact);
  const QImage after = window.sceneView()->grabFramebuffer();
  ASSERT_EQ(before.size(), after.size());
  // The halo and the bold label: pixels about the point that changed, and
  // nothing far from it.
  auto changed = [&](const QPoint& c, int r) {
    int n = 0;
    for (int y = std::max(0, c.y() - r); y < std::min(after.height(), c.y() + r); ++y) {
      for (int x = std::max(0, c.x() - r); x < std::min(after.width(), c.x() + r); ++x) {
        const QColor a(before.pixel(x, y)), b(after.pixel(x, y));
        n += std::abs(a.red() - b.red()) + std::abs(a.green() - b.green()) + std::abs(a.blue() - b.blue()) > 60 ? 1 : 0;
      }
    }
    return n;
  };
  EXPECT_GT(changed(px, 30), 100) << "nothing highlights the selected point";
  EXPECT_EQ(changed(QPoint(after.width() - 40, after.height() - 40), 30), 0) << "the view changed far from the point";
  // A click on another point in the view selects its row.
  table->clearSelection();
  const int other = 2;
  QPoint px2;
  ASSERT_TRUE(window.sceneView()->pointPosition(other, &px2));
  QTest::mouseClick(window.sceneView()->glWindow(), Qt::LeftButton, Qt::NoModifier, px2);
  pump(200);
  const auto rows = table->selectionModel()->selectedRows();
  ASSERT_EQ(rows.size(), 1);
  EXPECT_EQ(rows.front().row(), other);
  EXPECT_EQ(window.sceneView()->selected(), other);
}

// The active estimate's 3-sigma ellipsoid is in sight at the default view
// even once it has converged to micrometres: it used to be drawn no larger
// than the point's own sphere and was hidden inside it.
TEST(Legibility, AConvergedEstimatesEllipsoidIsVisibleAtTheDefaultView) {
  AtSixtySeconds at;
  ui::ConsoleState state = at.state;
  ASSERT_GE(state.graph.points().size(), 3u);
  const int contact = 1;
  state.has_estimate = true;
  state.estimate = state.graph.points()[contact].p_B;
  state.covariance = Eigen::Matrix3d::Identity() * 1e-10;  // 3 sigma = 30 um
  FixedBridge bridge(state);
  ui::MainWindow window(bridge, at.robot, app::cellScene(at.sc), at.sc.max_tension_N);
  window.resize(1280, 800);
  window.show();
  window.refresh();
  pump(300);
  QPoint px;
  ASSERT_TRUE(window.sceneView()->pointPosition(contact, &px));
  window.sceneView()->setLayerVisible(widgets::SceneView::Layer::kEstimate, false);
  pump(200);
  const QImage without = window.sceneView()->grabFramebuffer();
  window.sceneView()->setLayerVisible(widgets::SceneView::Layer::kEstimate, true);
  pump(200);
  const QImage with = window.sceneView()->grabFramebuffer();
  ASSERT_EQ(without.size(), with.size());
  // Pixels about the point that turned yellower (red and green up, blue not).
  int yellower = 0;
  for (int y = std::max(0, px.y() - 25); y < std::min(with.height(), px.y() + 25); ++y) {
    for (int x = std::max(0, px.x() - 25); x < std::min(with.width(), px.x() + 25); ++x) {
      const QColor a(without.pixel(x, y)), b(with.pixel(x, y));
      const int warm = (b.red() - a.red()) + (b.green() - a.green()) - 2 * (b.blue() - a.blue());
      yellower += warm > 40 ? 1 : 0;
    }
  }
  EXPECT_GT(yellower, 30) << "no ellipsoid about the estimate at " << px.x() << "," << px.y();
}

QString tempFile(const char* name) {
  const auto dir = std::filesystem::temp_directory_path() / "capstan_editor_test";
  std::filesystem::create_directories(dir);
  return QString::fromStdString((dir / name).string());
}

TEST(CellEditor, OpeningAScenarioAndSavingItUnchangedWritesAnEquivalentFile) {
  for (const char* name : {"config1", "config3", "config4"}) {
    const sim::Scenario original = sim::loadScenario(sim::scenarioPath(name));
    app::CellEditor editor(original);
    EXPECT_TRUE(editor.error().isEmpty()) << editor.error().toStdString();
    const QString file = tempFile((std::string(name) + ".yaml").c_str());
    ASSERT_TRUE(editor.save(file));
    sim::Scenario again = sim::loadScenario(file.toStdString());
    again.file = original.file;
    EXPECT_EQ(sim::scenarioYaml(again), sim::scenarioYaml(original)) << name;
  }
}

TEST(CellEditor, TwoPegsPlacedByClicksInTheViewAreSavedAndReloaded) {
  const sim::Scenario original = sim::loadScenario(sim::scenarioPath("config1"));
  app::CellEditor editor(original);
  AtSixtySeconds at;
  FixedBridge bridge(at.state);
  ui::MainWindow window(bridge, at.robot, editor.cellScene(), at.sc.max_tension_N);
  QObject::connect(window.sceneView(), &widgets::SceneView::tableClicked, &editor, [&](double x, double y) { editor.placeAt(x, y); });
  QObject::connect(&editor, &app::CellEditor::cellChanged, &window, [&] { window.setCell(editor.cellScene()); });
  window.resize(1280, 800);
  window.show();
  window.refresh();
  window.sceneView()->setPreset(widgets::SceneView::Preset::kTop);
  pump(300);
  // Two clicks on the table, each after "Add peg".
  std::vector<Eigen::Vector2d> placed;
  for (const QPoint px : {QPoint(window.sceneView()->width() / 2 - 60, window.sceneView()->height() / 2),
                          QPoint(window.sceneView()->width() / 2 + 60, window.sceneView()->height() / 2)}) {
    Eigen::Vector2d xy;
    ASSERT_TRUE(window.sceneView()->tablePoint(px, &xy));
    placed.push_back(xy);
    editor.armPlacement(sim::ObstacleSpec::Type::kPeg);
    QTest::mouseClick(window.sceneView()->glWindow(), Qt::LeftButton, Qt::NoModifier, px);
    pump(100);
  }
  ASSERT_EQ(editor.scenario().obstacles.size(), original.obstacles.size() + 2);
  for (std::size_t k = 0; k < 2; ++k) {
    const auto& o = editor.scenario().obstacles[original.obstacles.size() + k];
    EXPECT_EQ(o.type, sim::ObstacleSpec::Type::kPeg);
    EXPECT_LT((o.xy_m - placed[k]).norm(), 1e-9);
  }
  EXPECT_GT((placed[0] - placed[1]).norm(), 0.01) << "two clicks 120 px apart, one place";
  EXPECT_TRUE(editor.error().isEmpty()) << editor.error().toStdString();
  const QString file = tempFile("two_more_pegs.yaml");
  ASSERT_TRUE(editor.save(file));
  const sim::Scenario reloaded = sim::loadScenario(file.toStdString());
  ASSERT_EQ(reloaded.obstacles.size(), original.obstacles.size() + 2);
  ASSERT_EQ(reloaded.expected.size(), original.expected.size() + 2);
  EXPECT_EQ(reloaded.expected.back().cls, engine::FeatureClass::kUnilateral);
  EXPECT_EQ(reloaded.expected.back().obstacle, reloaded.obstacles.back().name);
  sim::Scenario edited = editor.scenario();
  edited.file = reloaded.file;
  EXPECT_EQ(sim::scenarioYaml(reloaded), sim::scenarioYaml(edited)) << "the reloaded cell is the edited one";
  // Deleted again: the original cell.
  editor.selectObstacle(static_cast<int>(editor.scenario().obstacles.size()) - 1);
  editor.deleteSelected();
  editor.selectObstacle(static_cast<int>(editor.scenario().obstacles.size()) - 1);
  editor.deleteSelected();
  sim::Scenario back = editor.scenario();
  back.file = original.file;
  EXPECT_EQ(sim::scenarioYaml(back), sim::scenarioYaml(original));
}

TEST(CellEditor, ABadFieldShowsTheLoadersErrorAtOnceAndIsNotSaved) {
  app::CellEditor editor(sim::loadScenario(sim::scenarioPath("config1")));
  editor.selectObstacle(0);
  // The selected obstacle's radius, in the form, made negative.
  auto* radius = editor.findChild<QDoubleSpinBox*>("editorRadius");
  ASSERT_NE(radius, nullptr);
  EXPECT_DOUBLE_EQ(radius->value(), 5.0) << "peg1's radius, in mm";
  radius->setValue(-5.0);
  EXPECT_NE(editor.error().indexOf("obstacles[0].radius_m"), -1) << editor.error().toStdString();
  EXPECT_NE(editor.error().indexOf("-0.005"), -1) << editor.error().toStdString();
  EXPECT_FALSE(radius->styleSheet().isEmpty()) << "the field in error is not marked";
  EXPECT_FALSE(editor.save(tempFile("bad.yaml"))) << "a cell the loader refuses was saved";
  radius->setValue(5.0);
  EXPECT_TRUE(editor.error().isEmpty()) << editor.error().toStdString();
  EXPECT_TRUE(radius->styleSheet().isEmpty());
}

}  // namespace
}  // namespace capstan
