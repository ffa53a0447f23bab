#pragma once

#include "engine/control/robot_model.h"
#include "ui/console_bridge.h"
#include "widgets/scene_data.h"

#include <QMainWindow>

#include <map>
#include <string>

QT_BEGIN_NAMESPACE
class QLabel;
class QListWidget;
class QSplitter;
class QTableWidget;
class QTimer;
class QComboBox;
class QCheckBox;
class QDockWidget;
class QDoubleSpinBox;
class QSpinBox;
class QTabWidget;
class QSlider;
class QToolBar;
class QPushButton;
class QProgressBar;
QT_END_NAMESPACE

namespace capstan::widgets {
class SceneView;
class TimeSeriesPlot;
}  // namespace capstan::widgets

namespace capstan::ui {

/// The operator console's main window: the 3D view of the cell and the
/// semantic graph, the FT, estimate, error and covariance plots, the operator
/// panel (run pipeline, stop, e-stop, primitives A-E), the feature-point
/// table, the event log and a status bar. Refreshes from the bridge on a
/// 40 Hz timer; layout persists in QSettings.
class MainWindow : public QMainWindow {
  Q_OBJECT
 public:
  /// `cell` holds the static part of the scene (posts, fixtures).
  MainWindow(ConsoleBridge& bridge, const engine::RobotModel& robot, widgets::SceneData cell,
             double max_tension_N, QWidget* parent = nullptr);
  ~MainWindow() override;
  widgets::SceneView* sceneView() const { return scene_; }
  /// Replaces the static part of the scene (the cell editor's obstacles).
  void setCell(widgets::SceneData cell);
  /// Another cell from now on (a session's next scenario): its obstacles in
  /// the view, and the plots and the event log started over.
  void startCell(widgets::SceneData cell);
  /// Refreshes that took a new state so far (for the rate figures).
  long refreshes() const { return refreshes_; }
  /// Plot redraws so far.
  long plotRefreshes() const { return plot_refreshes_; }
  /// The last state shown.
  const ConsoleState& state() const { return state_; }
  /// The status panel's text now (what the pipeline does, in words).
  QString pipelineStatusText() const;
  /// The progress bar's value now, 0 to 100.
  int pipelineProgressPercent() const;
  /// Feature points in the table now, by class letter.
  int tableCount(char cls) const;
  /// File menu: the window with the 3D view as a PNG; the semantic graph of
  /// the last state as JSON (the format of the runs' summaries). False, with
  /// the reason in the status bar and the log, when the file cannot be written.
  bool saveScreenshot(const QString& file);
  bool saveGraph(const QString& file);

 public slots:
  void runPipeline();
  void stopAll();
  void emergencyStop();
  void refresh();

 protected:
  void closeEvent(QCloseEvent* e) override;

 private:
  void buildUi();
  void startPrimitive(char which);
  /// The primitive panel's values for primitive `which` (the factory's keys).
  std::map<std::string, double> primitiveValues(char which) const;
  void updateScene(const ConsoleState& s);
  void updateTable(const engine::DloGraph& g);
  void updatePipelineStatus(const ConsoleState& s);
  void message(const QString& text);

  ConsoleBridge& bridge_;
  const engine::RobotModel& robot_;
  widgets::SceneData cell_;
  double max_tension_N_;
  ConsoleState state_;
  bool have_state_ = false;
  widgets::SceneView* scene_ = nullptr;
  widgets::TimeSeriesPlot* plot_f_R_ = nullptr;
  widgets::TimeSeriesPlot* plot_f_L_ = nullptr;
  widgets::TimeSeriesPlot* plot_err_ = nullptr;
  widgets::TimeSeriesPlot* plot_eig_ = nullptr;
  widgets::TimeSeriesPlot* plot_tension_ = nullptr;
  widgets::TimeSeriesPlot* plot_pull_ = nullptr;
  widgets::TimeSeriesPlot* plot_est_ = nullptr;
  std::vector<widgets::TimeSeriesPlot*> plots_;  // all of them, for window, markers, pause, clear
  QTableWidget* table_ = nullptr;
  QListWidget* events_ = nullptr;
  QSplitter* split_main_ = nullptr;
  QSplitter* split_right_ = nullptr;
  QTabWidget* tabs_top_ = nullptr;
  QTabWidget* tabs_bottom_ = nullptr;
  QLabel* status_ = nullptr;
  QLabel* pipeline_status_ = nullptr;        // what the pipeline does now, in words
  QProgressBar* pipeline_progress_ = nullptr;  // over its phases
  QComboBox* window_ = nullptr;
  QTimer* timer_ = nullptr;
  QToolBar* timeline_bar_ = nullptr;   // replay: play / pause, seek, speed
  QSlider* timeline_ = nullptr;
  QLabel* timeline_label_ = nullptr;
  QPushButton* play_ = nullptr;
  QPushButton* pause_engine_ = nullptr;  // the operator's pause (sim and replay; not the real cell)
  QPushButton* step_engine_ = nullptr;
  bool engine_paused_ = false;
  // The primitive panel (a dock, hidden until "Parameters" is checked).
  QDockWidget* primitive_dock_ = nullptr;
  QComboBox* prim_arm_ = nullptr;
  QDoubleSpinBox* prim_dir_[3] = {nullptr, nullptr, nullptr};
  QDoubleSpinBox* prim_distance_mm_ = nullptr;
  QDoubleSpinBox* prim_speed_mm_s_ = nullptr;
  QCheckBox* prim_back_and_forth_ = nullptr;
  QDoubleSpinBox* prim_angle_deg_ = nullptr;
  QDoubleSpinBox* prim_speed_deg_s_ = nullptr;
  QDoubleSpinBox* prim_tension_N_ = nullptr;
  QSpinBox* prim_target_ = nullptr;
  void setEnginePaused(bool paused);
  void buildPrimitivePanel();
  QToolBar* hardware_bar_ = nullptr;   // hardware: bias, reset fault
  long timeline_epoch_ = 0;
  bool had_estimate_ = false;          // the last state shown had an estimate
  int last_point_id_ = -1;             // of which point
  bool estopped_ = false;
  double shown_bound_m2_ = 0.0;        // the T_v the eigenvalue plot draws
  long refreshes_ = 0;
  long plot_refreshes_ = 0;
};

}  // namespace capstan::ui
