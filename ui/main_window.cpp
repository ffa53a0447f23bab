// Above 400 lines on purpose: the window's construction and its signal
// wiring (menus, docks, the primitive panel, the hardware bar, refresh);
// what it draws is in widgets/ and ui/console_scene.cpp.
#include "ui/main_window.h"
#include "engine/record/graph_writer.h"

#include "ui/console_scene.h"

#include "engine/primitives/primitive_factory.h"
#include "widgets/scene_view.h"
#include "widgets/time_series_plot.h"

#include <QCloseEvent>
#include <QComboBox>
#include <QDoubleSpinBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QListWidget>
#include <QMenuBar>
#include <QPushButton>
#include <QProgressBar>
#include <QCheckBox>
#include <QSpinBox>
#include <QDockWidget>
#include <QFormLayout>
#include <QSignalBlocker>
#include <QSettings>
#include <QShortcut>
#include <QSplitter>
#include <QStatusBar>
#include <QTabWidget>
#include <QTableWidget>
#include <QTimer>
#include <QSlider>
#include <QToolBar>
#include <QVBoxLayout>

#include <QElapsedTimer>
#include <QFile>
#include <QFileDialog>
#include <QGuiApplication>

#include <cmath>
#include <cstdio>

namespace capstan::ui {

using engine::Arm;

MainWindow::MainWindow(ConsoleBridge& bridge, const engine::RobotModel& robot, widgets::SceneData cell,
                       double max_tension_N, QWidget* parent)
    : QMainWindow(parent), bridge_(bridge), robot_(robot), cell_(std::move(cell)), max_tension_N_(max_tension_N) {
  setWindowTitle("Capstan — operator console");
  buildUi();
  QSettings settings("Capstan", "console");
  if (settings.contains("geometry")) restoreGeometry(settings.value("geometry").toByteArray());
  if (settings.contains("split_main")) split_main_->restoreState(settings.value("split_main").toByteArray());
  if (settings.contains("split_right")) split_right_->restoreState(settings.value("split_right").toByteArray());
  if (settings.contains("window")) window_->setCurrentIndex(settings.value("window").toInt());
  tabs_top_->setCurrentIndex(settings.value("plot_top", 0).toInt());
  tabs_bottom_->setCurrentIndex(settings.value("plot_bottom", 0).toInt());
  timer_ = new QTimer(this);
  connect(timer_, &QTimer::timeout, this, &MainWindow::refresh);
  // 60 Hz: the 3D view at every tick, the plots at every other one (30 Hz,
  // batched like PlotJuggler; a chart's repaint costs more than a 3D frame
  // on the software renderer, and the bars are 30 frames/s and 20 Hz).
  timer_->start(16);
}

MainWindow::~MainWindow() = default;

void MainWindow::buildUi() {
  auto* tools = addToolBar("operator");
  tools->setObjectName("operator");
  auto* run = new QPushButton("Run pipeline");
  run->setObjectName("runPipeline");
  connect(run, &QPushButton::clicked, this, &MainWindow::runPipeline);
  auto* stop = new QPushButton("Stop");
  connect(stop, &QPushButton::clicked, this, &MainWindow::stopAll);
  pause_engine_ = new QPushButton("Pause");
  pause_engine_->setObjectName("pauseEngine");
  pause_engine_->setCheckable(true);
  pause_engine_->setToolTip("freeze the engine and the cell (simulation and replay; on the real cell use Stop or the e-stop)");
  connect(pause_engine_, &QPushButton::toggled, this, [this](bool on) { setEnginePaused(on); });
  step_engine_ = new QPushButton("Step");
  step_engine_->setObjectName("stepEngine");
  step_engine_->setToolTip("one engine tick (4 ms) while paused");
  step_engine_->setEnabled(false);
  connect(step_engine_, &QPushButton::clicked, this, [this] { bridge_.step(); });
  tools->addWidget(run);
  tools->addWidget(pause_engine_);
  tools->addWidget(step_engine_);
  tools->addWidget(stop);
  tools->addSeparator();
  for (char p : {'A', 'B', 'C', 'D', 'E'}) {
    auto* b = new QPushButton(QString("Primitive %1").arg(p));
    b->setToolTip(QString(p == 'A'   ? "coordinated: both arms along the direction, holding f_d between them"
                          : p == 'B' ? "one arm along the direction, the other holding f_d"
                          : p == 'C' ? "one arm circles the target contact by the angle, holding f_d"
                          : p == 'D' ? "the leader circles the fixture by the angle, the other following"
                                     : "turn the arm's gripper y axis to the target contact") +
                  " (values: the Parameters panel)");
    connect(b, &QPushButton::clicked, this, [this, p] { startPrimitive(p); });
    tools->addWidget(b);
  }
  auto* params = new QPushButton("Parameters");
  params->setObjectName("primitiveParameters");
  params->setCheckable(true);
  params->setToolTip("the primitives' parameters: arm, direction, distance, angle, desired force, target point");
  tools->addWidget(params);
  tools->addSeparator();
  tools->addWidget(new QLabel(" speed "));
  auto* speed = new QDoubleSpinBox;
  speed->setRange(0.1, 10.0);
  speed->setValue(1.0);
  speed->setSingleStep(0.5);
  connect(speed, &QDoubleSpinBox::valueChanged, this, [this](double v) { bridge_.setSpeed(v); });
  tools->addWidget(speed);
  tools->addWidget(new QLabel(" window "));
  window_ = new QComboBox;
  window_->addItems({"10 s", "30 s", "60 s"});
  window_->setCurrentIndex(1);
  tools->addWidget(window_);
  buildPrimitivePanel();
  connect(params, &QPushButton::toggled, primitive_dock_, &QDockWidget::setVisible);
  connect(primitive_dock_, &QDockWidget::visibilityChanged, params, [params](bool on) {
    const QSignalBlocker block(params);
    params->setChecked(on);
  });
  auto* pause = new QPushButton("Pause plots");
  pause->setCheckable(true);
  connect(pause, &QPushButton::toggled, this, [this](bool on) {
    for (auto* p : plots_) p->setPaused(on);
  });
  tools->addWidget(pause);
  // The big e-stop, always visible; Space or Escape also stop.
  auto* estop = new QPushButton("E-STOP");
  estop->setObjectName("estop");
  estop->setMinimumSize(120, 44);
  estop->setStyleSheet("QPushButton { background: #c00000; color: white; font-weight: bold; font-size: 16px; }");
  connect(estop, &QPushButton::clicked, this, &MainWindow::emergencyStop);
  tools->addSeparator();
  tools->addWidget(estop);
  for (auto key : {QKeySequence(Qt::Key_Escape), QKeySequence(Qt::Key_Space)}) {
    auto* sc = new QShortcut(key, this);
    connect(sc, &QShortcut::activated, this, &MainWindow::emergencyStop);
  }

  // Replay: the recording's timeline (shown when the backend is a replay).
  timeline_bar_ = new QToolBar("Timeline");
  timeline_bar_->setObjectName("timeline");
  addToolBarBreak();
  addToolBar(Qt::TopToolBarArea, timeline_bar_);
  play_ = new QPushButton("Pause");
  play_->setCheckable(true);
  connect(play_, &QPushButton::toggled, this, [this](bool paused) { setEnginePaused(paused); });
  timeline_bar_->addWidget(play_);
  timeline_ = new QSlider(Qt::Horizontal);
  timeline_->setObjectName("timeline_slider");
  timeline_->setRange(0, 1000);
  timeline_->setMinimumWidth(500);
  connect(timeline_, &QSlider::sliderReleased, this, [this] {
    bridge_.seek(timeline_->value() / 1000.0 * state_.timeline_duration_s);
  });
  timeline_bar_->addWidget(timeline_);
  timeline_label_ = new QLabel(" 0.0 / 0.0 s ");
  timeline_bar_->addWidget(timeline_label_);
  timeline_bar_->addWidget(new QLabel(" playback speed "));
  auto* replay_speed = new QComboBox;
  replay_speed->addItems({"0.25x", "0.5x", "1x", "2x", "4x", "8x"});
  replay_speed->setCurrentIndex(2);
  connect(replay_speed, &QComboBox::currentIndexChanged, this, [this](int i) {
    const double f[] = {0.25, 0.5, 1.0, 2.0, 4.0, 8.0};
    bridge_.setSpeed(f[std::clamp(i, 0, 5)]);
  });
  timeline_bar_->addWidget(replay_speed);
  timeline_bar_->setVisible(false);
  // Hardware: what the operator does at the real cell.
  hardware_bar_ = new QToolBar("Hardware");
  hardware_bar_->setObjectName("hardware");
  addToolBar(Qt::TopToolBarArea, hardware_bar_);
  hardware_bar_->addAction("Bias sensors", this, [this] {
    bridge_.biasSensors();
    message("asked both Net F/T boxes for a software bias (nothing may be held)");
  });
  hardware_bar_->addAction("Reset fault", this, [this] {
    bridge_.resetFault();
    message("backend fault released");
  });
  hardware_bar_->setVisible(false);

  scene_ = new widgets::SceneView;
  // File menu.
  auto* file = menuBar()->addMenu("File");
  QAction* shot = file->addAction("Save screenshot...", this, [this] {
    const QString f = QFileDialog::getSaveFileName(this, "Save screenshot", "capstan.png", "PNG images (*.png)");
    if (!f.isEmpty()) saveScreenshot(f);
  });
  shot->setShortcut(QKeySequence("Ctrl+Shift+S"));
  file->addAction("Save graph (JSON)...", this, [this] {
    const QString f = QFileDialog::getSaveFileName(this, "Save the semantic graph", "graph.json", "JSON (*.json)");
    if (!f.isEmpty()) saveGraph(f);
  });
  file->addSeparator();
  QAction* quit = file->addAction("Quit", this, [this] { close(); });
  quit->setShortcut(QKeySequence::Quit);
  // View menu: presets and a toggle per layer.
  auto* view = menuBar()->addMenu("View");
  view->addAction("Reset view", [this] { scene_->resetView(); });
  view->addAction("Front", [this] { scene_->setPreset(widgets::SceneView::Preset::kFront); });
  view->addAction("Top", [this] { scene_->setPreset(widgets::SceneView::Preset::kTop); });
  view->addAction("Side", [this] { scene_->setPreset(widgets::SceneView::Preset::kSide); });
  view->addSeparator();
  using L = widgets::SceneView::Layer;
  for (auto [name, layer] : {std::pair{"Robot", L::kRobot}, std::pair{"Cable", L::kCable}, std::pair{"Graph", L::kGraph},
                             std::pair{"Frames", L::kFrames}, std::pair{"Estimate (3 sigma)", L::kEstimate},
                             std::pair{"Ground truth", L::kTruth}, std::pair{"Wrist forces", L::kForces}}) {
    QAction* a = view->addAction(name);
    a->setCheckable(true);
    a->setChecked(true);
    const L l = layer;
    connect(a, &QAction::toggled, this, [this, l](bool on) { scene_->setLayerVisible(l, on); });
  }
  // Click a legend entry to show or hide its series.
  const std::vector<std::string> ft = {"Fx", "Fy", "Fz", "Tx", "Ty", "Tz"};
  plot_f_R_ = new widgets::TimeSeriesPlot("right sensor, raw, in {S}: F [N], T [N m]", ft, "N, N m");
  plot_f_L_ = new widgets::TimeSeriesPlot("left sensor, raw, in {S}: F [N], T [N m]", ft, "N, N m");
  for (auto* p : {plot_f_R_, plot_f_L_}) {
    for (std::size_t k = 3; k < 6; ++k) p->setSeriesVisible(k, false);  // torques on demand
  }
  plot_pull_ = new widgets::TimeSeriesPlot("DLO pull on the grippers, in {B} (tool compensated)",
                                           {"R fx", "R fy", "R fz", "L fx", "L fy", "L fz"}, "N");
  plot_est_ = new widgets::TimeSeriesPlot("active estimate and its ground truth", {"x", "y", "z", "x true", "y true", "z true"},
                                          "mm");
  plot_err_ = new widgets::TimeSeriesPlot("estimate error (vs ground truth)", {"x", "y", "z"}, "mm");
  plot_eig_ = new widgets::TimeSeriesPlot("eigenvalues of P against T_v", {"l1", "l2", "l3"}, "log10 m^2");
  plot_eig_->setReference("T_v = 4 mm^2 (the bound; the engine's own once it estimates)", std::log10(4e-6));
  plot_tension_ = new widgets::TimeSeriesPlot("tension per edge, right to left (eq. 1)",
                                              {"edge 1", "edge 2", "edge 3", "edge 4", "edge 5", "edge 6"}, "N");
  plots_ = {plot_f_R_, plot_f_L_, plot_pull_, plot_tension_, plot_err_, plot_est_, plot_eig_};
  // Two plots in view at a time, each chosen by a tab (a chart's repaint is
  // what a refresh costs on a software renderer; hidden ones cost nothing).
  split_right_ = new QSplitter(Qt::Vertical);
  tabs_top_ = new QTabWidget;
  tabs_bottom_ = new QTabWidget;
  tabs_top_->addTab(plot_f_R_, "right wrist");
  tabs_top_->addTab(plot_f_L_, "left wrist");
  tabs_top_->addTab(plot_pull_, "DLO pull");
  tabs_top_->addTab(plot_tension_, "tension");
  tabs_bottom_->addTab(plot_err_, "error");
  tabs_bottom_->addTab(plot_est_, "estimate");
  tabs_bottom_->addTab(plot_eig_, "P vs T_v");
  // The plots draw with Qt's raster engine. Qt Charts' OpenGL series put a
  // QOpenGLWidget in the window, which makes Qt compose the whole window
  // with GL every frame: on a software renderer (llvmpipe under Xvfb) that
  // held the view at 12 frames/s and the plots at 9 Hz, against 38 and 28
  // without it (docs/console.md).
  split_right_->addWidget(tabs_top_);
  split_right_->addWidget(tabs_bottom_);
  auto* top = new QSplitter(Qt::Horizontal);
  top->addWidget(scene_);
  top->addWidget(split_right_);
  top->setStretchFactor(0, 3);
  top->setStretchFactor(1, 2);
  top->setSizes({820, 580});
  table_ = new QTableWidget(0, 8);
  table_->setHorizontalHeaderLabels({"index", "class", "x [mm]", "y [mm]", "z [mm]", "P sigma [mm]", "t / w [mm]", "state"});
  table_->horizontalHeaderItem(5)->setToolTip(
      "sqrt(trace P / 3): the Kalman filter's own covariance, which does not see the model's bias; "
      "it is not the estimate's error (the error plot is, in sim)");
  // Every column in view at the default layout: each as wide as its
  // contents, the state column takes what is left.
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  table_->horizontalHeader()->setStretchLastSection(true);
  table_->verticalHeader()->setVisible(false);
  table_->setObjectName("featureTable");
  // A row selected here is the point selected in the view, and a point
  // clicked in the view selects its row.
  table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  table_->setSelectionMode(QAbstractItemView::SingleSelection);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  connect(table_, &QTableWidget::itemSelectionChanged, this, [this] {
    const auto rows = table_->selectionModel()->selectedRows();
    scene_->setSelected(rows.isEmpty() ? -1 : rows.front().row());
  });
  connect(scene_, &widgets::SceneView::pointClicked, this, [this](int i) {
    if (i < table_->rowCount()) table_->selectRow(i);
  });
  events_ = new QListWidget;
  auto* bottom = new QSplitter(Qt::Horizontal);
  bottom->addWidget(table_);
  bottom->addWidget(events_);
  split_main_ = new QSplitter(Qt::Vertical);
  split_main_->addWidget(top);
  // What the pipeline is doing now, above the table and the log.
  auto* lower = new QWidget;
  auto* lower_layout = new QVBoxLayout(lower);
  lower_layout->setContentsMargins(0, 0, 0, 0);
  auto* status_row = new QHBoxLayout;
  pipeline_status_ = new QLabel("no pipeline");
  pipeline_status_->setObjectName("pipelineStatus");
  pipeline_status_->setStyleSheet("QLabel { font-weight: bold; padding: 2px 6px; }");
  pipeline_status_->setFixedHeight(pipeline_status_->sizeHint().height());  // a new text never relayouts the window
  pipeline_status_->setSizePolicy(QSizePolicy::Ignored, QSizePolicy::Fixed);
  pipeline_status_->setToolTip("the pipeline's phase, search leg, state and the contact being estimated "
                               "(the filter's largest eigenvalue against the bound T_v)");
  pipeline_progress_ = new QProgressBar;
  pipeline_progress_->setObjectName("pipelineProgress");
  pipeline_progress_->setRange(0, 100);
  pipeline_progress_->setValue(0);
  pipeline_progress_->setMinimumWidth(260);
  pipeline_progress_->setTextVisible(true);
  pipeline_progress_->setFormat("idle");
  pipeline_progress_->setToolTip("the run's progress over its phases: tension, re-zero, fixture check, "
                                 "the search's three legs (or the fixture's circle), done");
  status_row->addWidget(pipeline_status_, 1);
  status_row->addWidget(pipeline_progress_);
  lower_layout->addLayout(status_row);
  lower_layout->addWidget(bottom, 1);
  split_main_->addWidget(lower);
  split_main_->setStretchFactor(0, 4);
  split_main_->setStretchFactor(1, 1);
  split_main_->setSizes({700, 200});
  setCentralWidget(split_main_);
  status_ = new QLabel;
  statusBar()->addWidget(status_, 1);
}

void MainWindow::message(const QString& text) {
  events_->addItem(text);
  events_->scrollToBottom();
}

void MainWindow::buildPrimitivePanel() {
  // What the A-E buttons run with; the defaults are small, safe moves.
  auto* panel = new QWidget;
  auto* form = new QFormLayout(panel);
  auto spin = [&](const char* name, double lo, double hi, double value, double step, int decimals, const char* suffix) {
    auto* b = new QDoubleSpinBox;
    b->setObjectName(name);
    b->setRange(lo, hi);
    b->setDecimals(decimals);
    b->setSingleStep(step);
    b->setValue(value);
    b->setSuffix(suffix);
    return b;
  };
  prim_arm_ = new QComboBox;
  prim_arm_->setObjectName("primArm");
  prim_arm_->addItems({"left", "right"});
  form->addRow("arm (B, C, D leader, E)", prim_arm_);
  auto* dir = new QWidget;
  auto* dir_row = new QHBoxLayout(dir);
  dir_row->setContentsMargins(0, 0, 0, 0);
  const double dir0[3] = {0.0, 0.0, -1.0};
  for (int k = 0; k < 3; ++k) {
    prim_dir_[k] = spin(k == 0 ? "primDirX" : k == 1 ? "primDirY" : "primDirZ", -1.0, 1.0, dir0[k], 0.1, 2, "");
    dir_row->addWidget(prim_dir_[k]);
  }
  form->addRow("direction in {B} (A, B)", dir);
  // Wider than the factory's bounds on purpose: out-of-range values are
  // refused with a message, not clamped by the widget.
  prim_distance_mm_ = spin("primDistance", 0.0, 1000.0, 30.0, 5.0, 1, " mm");
  form->addRow("distance (A, B)", prim_distance_mm_);
  prim_speed_mm_s_ = spin("primSpeed", 0.0, 500.0, 20.0, 5.0, 1, " mm/s");
  form->addRow("speed (A, B)", prim_speed_mm_s_);
  prim_back_and_forth_ = new QCheckBox("back and forth");
  prim_back_and_forth_->setObjectName("primBackAndForth");
  form->addRow("", prim_back_and_forth_);
  prim_angle_deg_ = spin("primAngle", -360.0, 360.0, -30.0, 5.0, 1, " deg");
  form->addRow("angle (C, D; + counterclockwise)", prim_angle_deg_);
  prim_speed_deg_s_ = spin("primAngularSpeed", 0.0, 180.0, 14.0, 1.0, 1, " deg/s");
  form->addRow("angular speed (C, D)", prim_speed_deg_s_);
  prim_tension_N_ = spin("primTension", 0.0, 100.0, 2.0, 0.5, 2, " N");
  form->addRow("desired force f_d", prim_tension_N_);
  prim_target_ = new QSpinBox;
  prim_target_->setObjectName("primTarget");
  prim_target_->setRange(-1, 99);
  prim_target_->setValue(-1);
  prim_target_->setSpecialValueText("last contact / fixture");
  form->addRow("target point (table index; C, D, E)", prim_target_);
  primitive_dock_ = new QDockWidget("Primitive parameters", this);
  primitive_dock_->setObjectName("primitiveDock");
  primitive_dock_->setWidget(panel);
  addDockWidget(Qt::LeftDockWidgetArea, primitive_dock_);
  primitive_dock_->setVisible(false);
}

std::map<std::string, double> MainWindow::primitiveValues(char which) const {
  std::map<std::string, double> v;
  v["arm_left"] = prim_arm_->currentIndex() == 0 ? 1.0 : 0.0;
  v["tension_N"] = prim_tension_N_->value();
  if (prim_target_->value() >= 0) v["target"] = prim_target_->value();
  if (which == 'A' || which == 'B') {
    for (int k = 0; k < 3; ++k) v["direction" + std::to_string(k)] = prim_dir_[k]->value();
    v["distance_m"] = prim_distance_mm_->value() * 1e-3;
    v["speed_m_s"] = prim_speed_mm_s_->value() * 1e-3;
    v["back_and_forth"] = prim_back_and_forth_->isChecked() ? 1.0 : 0.0;
  } else if (which == 'C' || which == 'D') {
    v["angle_deg"] = prim_angle_deg_->value();
    v["speed_deg_s"] = prim_speed_deg_s_->value();
  }
  return v;
}

void MainWindow::setEnginePaused(bool paused) {
  bridge_.setPaused(paused);
  // The toolbar's and the timeline's buttons show the same state.
  for (QPushButton* b : {pause_engine_, play_}) {
    if (b == nullptr) continue;
    const QSignalBlocker block(b);
    b->setChecked(paused);
  }
  if (play_) play_->setText(paused ? "Play" : "Pause");
  if (step_engine_) step_engine_->setEnabled(paused);
  engine_paused_ = paused;
  message(paused ? "engine paused (Step ticks once)" : "engine running");
}

void MainWindow::runPipeline() {
  if (estopped_) {
    message("refused: e-stop is engaged");
    return;
  }
  bridge_.post(engine::EngineCommand::runPipeline());  // its "started" event follows in the log
}

void MainWindow::stopAll() {
  bridge_.post(engine::EngineCommand::stopPipeline("stopped by the operator"));
  message("stopped by the operator");
}

void MainWindow::emergencyStop() {
  estopped_ = !estopped_;
  bridge_.setEstop(estopped_);
  if (estopped_) bridge_.post(engine::EngineCommand::stopPipeline("e-stop"));
  message(estopped_ ? "E-STOP engaged (press again to release)" : "e-stop released");
}

void MainWindow::startPrimitive(char which) {
  if (estopped_) {
    message("refused: e-stop is engaged");
    return;
  }
  if (have_state_ && state_.snapshot.f_R_B.norm() > max_tension_N_) {
    message("refused: the wrist force is above the safety limit");
    return;
  }
  // The panel's values, built into the primitive on the engine thread (the
  // same factory the scripted sessions use).
  const std::map<std::string, double> v = primitiveValues(which);
  // Check against the graph the window shows, so a refusal is immediate.
  std::string why;
  if (have_state_ && !engine::makePrimitive(which, v, state_.graph, prim_tension_N_->value(), max_tension_N_, &why)) {
    message(QString("refused: %1").arg(QString::fromStdString(why)));
    return;
  }
  engine::EngineCommand c;
  c.kind = engine::EngineCommand::Kind::kPrimitive;
  c.primitive = which;
  c.values = v;
  c.max_tension_N = max_tension_N_;
  bridge_.post(c);
  message(QString("primitive %1 started").arg(which));
}

int MainWindow::tableCount(char cls) const {
  int n = 0;
  for (int r = 0; r < table_->rowCount(); ++r) {
    if (table_->item(r, 1) && table_->item(r, 1)->text().startsWith(QChar(cls))) ++n;
  }
  return n;
}

void MainWindow::refresh() {
  ConsoleState s;
  if (!bridge_.take(&s)) return;
  ++refreshes_;
  if (s.has_timeline) {
    timeline_bar_->setVisible(true);
    if (!timeline_->isSliderDown() && s.timeline_duration_s > 0) {
      timeline_->setValue(static_cast<int>(1000.0 * s.timeline_s / s.timeline_duration_s));
    }
    timeline_label_->setText(QString(" %1 / %2 s ").arg(s.timeline_s, 0, 'f', 1).arg(s.timeline_duration_s, 0, 'f', 1));
    if (s.timeline_epoch != timeline_epoch_) {
      timeline_epoch_ = s.timeline_epoch;
      for (auto* p : plots_) p->clear();
      events_->clear();
      message(QString("replay: jumped to %1 s").arg(s.timeline_s, 0, 'f', 1));
    }
  }
  hardware_bar_->setVisible(s.backend == "hardware");
  // The real cell is not paused by freezing the loop (EGM and the watchdog
  // need it every cycle): Stop and the e-stop hold it instead.
  pause_engine_->setEnabled(s.backend != "hardware");
  state_ = s;
  have_state_ = true;
  const auto& snap = s.snapshot;
  const auto& mr = snap.measurement.right.wrench_S;
  const auto& ml = snap.measurement.left.wrench_S;
  plot_f_R_->add(snap.t_s, {mr.force_N.x(), mr.force_N.y(), mr.force_N.z(), mr.torque_Nm.x(), mr.torque_Nm.y(),
                            mr.torque_Nm.z()});
  plot_f_L_->add(snap.t_s, {ml.force_N.x(), ml.force_N.y(), ml.force_N.z(), ml.torque_Nm.x(), ml.torque_Nm.y(),
                            ml.torque_Nm.z()});
  plot_pull_->add(snap.t_s, {snap.f_R_B.x(), snap.f_R_B.y(), snap.f_R_B.z(), snap.f_L_B.x(), snap.f_L_B.y(), snap.f_L_B.z()});
  // Edges in graph order, right gripper first; NaN where there are fewer.
  std::vector<double> tensions(6, std::nan(""));
  for (std::size_t k = 0; k < s.graph.edges().size() && k < tensions.size(); ++k) {
    const auto& e = s.graph.edges()[k];
    tensions[k] = e.tension_N;
    // Each edge named by its end points' table rows and classes ("0G-1U").
    const auto end = [&](int id) {
      const auto& pts = s.graph.points();
      for (std::size_t i = 0; i < pts.size(); ++i) {
        if (pts[i].id == id) return QString("%1%2").arg(i).arg(QString::fromStdString(std::string(engine::toString(pts[i].cls))));
      }
      return QString("?");
    };
    plot_tension_->setSeriesName(k, end(e.from_id) + "-" + end(e.to_id));
  }
  if (snap.estimate.valid && snap.estimate.bound_m2 > 0.0 && snap.estimate.bound_m2 != shown_bound_m2_) {
    shown_bound_m2_ = snap.estimate.bound_m2;
    plot_eig_->setReference(QString("T_v = %1 mm^2").arg(shown_bound_m2_ * 1e6, 0, 'g', 3), std::log10(shown_bound_m2_));
  }
  plot_tension_->add(snap.t_s, tensions);
  const double nan = std::nan("");
  // One gap sample when an estimate ends or the next contact's begins, so no
  // line joins two contacts (and the plots stay still, not redrawn, while
  // nothing is estimated).
  if (had_estimate_ && (!s.has_estimate || s.estimate_point_id != last_point_id_)) {
    plot_err_->add(snap.t_s, {nan, nan, nan});
    plot_eig_->add(snap.t_s, {nan, nan, nan});
    plot_est_->add(snap.t_s, std::vector<double>(6, nan));
  }
  had_estimate_ = s.has_estimate;
  last_point_id_ = s.estimate_point_id;
  if (s.has_estimate) {
    const Eigen::Vector3d p = s.estimate * 1e3, q = s.truth * 1e3;
    plot_est_->add(snap.t_s, {p.x(), p.y(), p.z(), s.has_truth ? q.x() : nan, s.has_truth ? q.y() : nan,
                              s.has_truth ? q.z() : nan});
  }
  if (s.has_estimate && s.has_truth) {
    const Eigen::Vector3d e = (s.estimate - s.truth) * 1e3;
    plot_err_->add(snap.t_s, {e.x(), e.y(), e.z()});
  }
  if (s.has_estimate) {
    plot_eig_->add(snap.t_s, {std::log10(std::max(s.eigenvalues[0], 1e-16)), std::log10(std::max(s.eigenvalues[1], 1e-16)),
                              std::log10(std::max(s.eigenvalues[2], 1e-16))});
  }
  for (const auto& ev : s.events) {
    message(QString("t=%1 s  %2  %3")
                .arg(ev.t_s, 0, 'f', 2)
                .arg(QString::fromStdString(std::string(engine::toString(ev.kind))))
                .arg(QString::fromStdString(ev.text)));
    if (engine::marksTheEstimate(ev.kind)) {
      for (auto* p : plots_) p->addMarker(ev.t_s, std::string(engine::toString(ev.kind)));
    }
  }
  const double window = window_->currentIndex() == 0 ? 10.0 : window_->currentIndex() == 1 ? 30.0 : 60.0;
  QElapsedTimer t;
  t.start();
  if (refreshes_ % 2 == 0) {
    for (auto* p : plots_) {
      p->setWindow(window);
      p->setNow(snap.t_s);
      p->refresh();
    }
    ++plot_refreshes_;
  }
  const qint64 t_plots = t.nsecsElapsed();
  updateScene(s);
  const qint64 t_scene = t.nsecsElapsed();
  updateTable(s.graph);
  const qint64 t_table = t.nsecsElapsed();
  if (qEnvironmentVariableIsSet("CAPSTAN_PROFILE") && refreshes_ % 40 == 0) {
    std::fprintf(stderr, "refresh: plots %.1f ms, scene %.1f ms, table %.1f ms\n", t_plots / 1e6, (t_scene - t_plots) / 1e6,
                 (t_table - t_scene) / 1e6);
  }
  updatePipelineStatus(s);
  const char* st = snap.status == engine::EngineStatus::kOk ? "ok" : snap.status == engine::EngineStatus::kEstop ? "E-STOP" : "FAULT";
  status_->setText(QString("%10 %1 | engine %2%3 | t %4 s | %5 ticks/s, rtf %6, %7 deadline misses | %8 | %9")
                       .arg(QString::fromStdString(snap.measurement.status == engine::BackendStatus::kOk ? "ok" : snap.measurement.status_text))
                       .arg(QString(st) + (engine_paused_ ? " PAUSED" : ""))
                       .arg(snap.status_text.empty() ? "" : QString(" (%1)").arg(QString::fromStdString(snap.status_text)))
                       .arg(snap.t_s, 0, 'f', 1)
                       .arg(s.tick_rate_hz, 0, 'f', 0)
                       .arg(s.real_time_factor, 0, 'f', 2)
                       .arg(s.deadline_misses)
                       .arg(QString::fromStdString(s.pipeline_state.empty() ? "no pipeline" : s.pipeline_state))
                       .arg(QString::fromStdString(snap.primitive.empty() ? "no primitive" : "primitive " + snap.primitive))
                       .arg(QString::fromStdString((s.backend.empty() ? std::string("backend") : s.backend) +
                                                   (s.recording.empty() ? "" : " (recording " + s.recording + ")"))));
}

void MainWindow::updatePipelineStatus(const ConsoleState& s) {
  const engine::Snapshot& snap = s.snapshot;
  QString text = QString::fromStdString(describePipeline(snap));
  if (snap.status != engine::EngineStatus::kOk) {
    text = QString(snap.status == engine::EngineStatus::kEstop ? "E-STOP" : "FAULT") + " (" +
           QString::fromStdString(snap.status_text) + "); " + text;
  }
  // Only what changed (a label's or a bar's repaint is not free on a
  // software renderer).
  if (pipeline_status_->text() != text) pipeline_status_->setText(text);
  const auto& g = snap.pipeline_progress;
  const int value = snap.pipeline_running ? static_cast<int>(std::lround(100.0 * g.fraction)) : 0;
  if (pipeline_progress_->value() != value) pipeline_progress_->setValue(value);
  QString phase = snap.pipeline_running ? QString(engine::toString(g.phase)) : QString("idle");
  if (g.legs > 0) phase += QString(" %1/%2").arg(g.leg).arg(g.legs);
  if (pipeline_progress_->format() != phase + "  %p%") pipeline_progress_->setFormat(phase + "  %p%");
}

QString MainWindow::pipelineStatusText() const { return pipeline_status_->text(); }
int MainWindow::pipelineProgressPercent() const { return pipeline_progress_->value(); }

void MainWindow::setCell(widgets::SceneData cell) {
  cell_ = std::move(cell);
  if (have_state_) updateScene(state_);
}

void MainWindow::startCell(widgets::SceneData cell) {
  for (auto* p : plots_) p->clear();
  events_->clear();
  had_estimate_ = false;
  setCell(std::move(cell));
}

void MainWindow::updateScene(const ConsoleState& s) { scene_->setScene(sceneOf(s, robot_, cell_)); }

void MainWindow::updateTable(const engine::DloGraph& g) {
  table_->setRowCount(static_cast<int>(g.points().size()));
  for (int i = 0; i < static_cast<int>(g.points().size()); ++i) {
    const auto& p = g.points()[i];
    QString cls = QString::fromStdString(std::string(engine::toString(p.cls)));
    if (p.cls == engine::FeatureClass::kBilateral) cls += QString(" j=%1").arg(p.bilateral_index);
    if (p.cls == engine::FeatureClass::kGripper) cls += p.arm == Arm::kRight ? " right" : " left";
    const double sigma = p.isContact() ? std::sqrt(std::max(0.0, p.covariance_m2.trace() / 3.0)) * 1e3 : 0.0;
    const QString tw = p.cls == engine::FeatureClass::kBilateral
                           ? QString("%1 / %2").arg(p.thickness_m * 1e3, 0, 'f', 1).arg(p.width_m * 1e3, 0, 'f', 1)
                           : QString("-");
    const QString state = !p.isContact() ? "" : p.fixed ? "fixed" : p.held ? "held" : p.converged ? "converged" : "estimating";
    const auto mm1 = [](double v_m) { return QString::number(engine::roundedMm(v_m), 'f', 1); };
    const QStringList cells = {QString::number(i), cls, mm1(p.p_B.x()), mm1(p.p_B.y()), mm1(p.p_B.z()),
                               p.isContact() ? QString::number(sigma, 'f', 3) : "-", tw, state};
    for (int c = 0; c < cells.size(); ++c) {
      auto* item = table_->item(i, c);
      if (!item) table_->setItem(i, c, item = new QTableWidgetItem);
      item->setText(cells[c]);
    }
  }
}

bool MainWindow::saveScreenshot(const QString& file) {
  const bool ok = widgets::SceneView::grabWithScene(*this, scene_).save(file, "PNG");
  message(ok ? "screenshot saved to " + file : "could not write the screenshot " + file);
  return ok;
}

bool MainWindow::saveGraph(const QString& file) {
  QFile out(file);
  const QByteArray json = QByteArray::fromStdString(engine::graphJsonString(state_.graph) + "\n");
  const bool ok = out.open(QIODevice::WriteOnly | QIODevice::Truncate) && out.write(json) == json.size();
  message(ok ? "graph (" + QString::number(state_.graph.points().size()) + " points) saved to " + file
             : "could not write the graph " + file + ": " + out.errorString());
  return ok;
}

void MainWindow::closeEvent(QCloseEvent* e) {
  QSettings settings("Capstan", "console");
  settings.setValue("geometry", saveGeometry());
  settings.setValue("split_main", split_main_->saveState());
  settings.setValue("split_right", split_right_->saveState());
  settings.setValue("window", window_->currentIndex());
  settings.setValue("plot_top", tabs_top_->currentIndex());
  settings.setValue("plot_bottom", tabs_bottom_->currentIndex());
  QMainWindow::closeEvent(e);
}

}  // namespace capstan::ui
