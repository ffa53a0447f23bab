#include "app/cell_editor.h"

#include "app/cell_scene.h"
#include "engine/io/config_error.h"
#include "sim/scenario_generator.h"

#include <QComboBox>
#include <QCoreApplication>
#include <QDoubleSpinBox>
#include <QFile>
#include <QFileDialog>
#include <QFormLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QLineEdit>
#include <QProcess>
#include <QPushButton>
#include <QScrollArea>
#include <QSignalBlocker>
#include <QSpinBox>
#include <QTableWidget>
#include <QVBoxLayout>

#include <cmath>
#include <numbers>

namespace capstan::app {
namespace {

using Type = sim::ObstacleSpec::Type;
constexpr double kDeg = std::numbers::pi / 180.0;

// A spin box in mm (or deg) for a value kept in m (or rad); wide bounds on
// purpose: the loader, not the widget, says what is out of range.
QDoubleSpinBox* spin(double lo, double hi, int decimals, const char* suffix) {
  auto* b = new QDoubleSpinBox;
  b->setRange(lo, hi);
  b->setDecimals(decimals);
  b->setSuffix(suffix);
  b->setKeyboardTracking(false);
  return b;
}

const char* typeName(Type t) { return t == Type::kPeg ? "peg" : t == Type::kHook ? "hook" : "fixture"; }

}  // namespace

CellEditor::CellEditor(sim::Scenario scenario, QWidget* parent) : QWidget(parent), scenario_(std::move(scenario)) {
  file_ = QString::fromStdString(scenario_.file);
  buildUi();
  refreshTable();
  refreshForm();
  validate();
}

void CellEditor::buildUi() {
  auto* outer = new QVBoxLayout(this);
  auto* files = new QHBoxLayout;
  auto* open_b = new QPushButton("Open...");
  auto* save_b = new QPushButton("Save as...");
  auto* run_b = new QPushButton("Save and run");
  run_b->setToolTip("save, then open a console on the saved cell");
  connect(open_b, &QPushButton::clicked, this, [this] {
    const QString f = QFileDialog::getOpenFileName(this, "Open a scenario", file_, "Scenarios (*.yaml)");
    if (!f.isEmpty()) open(f);
  });
  connect(save_b, &QPushButton::clicked, this, [this] {
    const QString f = QFileDialog::getSaveFileName(this, "Save the scenario", file_, "Scenarios (*.yaml)");
    if (!f.isEmpty()) save(f);
  });
  connect(run_b, &QPushButton::clicked, this, [this] {
    const QString f = QFileDialog::getSaveFileName(this, "Save the scenario to run", file_, "Scenarios (*.yaml)");
    if (f.isEmpty() || !save(f)) return;
    const QStringList args = runArguments(f);
    QProcess::startDetached(args.front(), args.mid(1));
  });
  files->addWidget(open_b);
  files->addWidget(save_b);
  files->addWidget(run_b);
  outer->addLayout(files);

  table_ = new QTableWidget(0, 4);
  table_->setObjectName("editorObstacles");
  table_->setHorizontalHeaderLabels({"name", "type", "x [mm]", "y [mm]"});
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::Stretch);
  table_->verticalHeader()->setVisible(false);
  table_->setSelectionBehavior(QAbstractItemView::SelectRows);
  table_->setSelectionMode(QAbstractItemView::SingleSelection);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->setMinimumHeight(120);
  connect(table_, &QTableWidget::itemSelectionChanged, this, [this] { refreshForm(); });
  outer->addWidget(table_);
  auto* add = new QHBoxLayout;
  for (Type t : {Type::kPeg, Type::kHook, Type::kFixture}) {
    auto* b = new QPushButton(QString("Add %1").arg(typeName(t)));
    b->setObjectName(QString("editorAdd_%1").arg(typeName(t)));
    connect(b, &QPushButton::clicked, this, [this, t] { armPlacement(t); });
    add->addWidget(b);
  }
  move_ = new QPushButton("Move");
  move_->setCheckable(true);
  move_->setToolTip("on: a click on the table moves the selected obstacle there");
  connect(move_, &QPushButton::toggled, this, [this](bool on) { setMoving(on); });
  auto* del = new QPushButton("Delete");
  connect(del, &QPushButton::clicked, this, [this] { deleteSelected(); });
  add->addWidget(move_);
  add->addWidget(del);
  outer->addLayout(add);
  hint_ = new QLabel("select an obstacle, or add one and click the table in the 3D view");
  hint_->setWordWrap(true);
  outer->addWidget(hint_);

  auto* ob_box = new QGroupBox("selected obstacle");
  auto* of = new QFormLayout(ob_box);
  ob_name_ = new QLineEdit;
  of->addRow("name", ob_name_);
  ob_x_ = spin(-2000, 2000, 1, " mm");
  ob_y_ = spin(-2000, 2000, 1, " mm");
  of->addRow("x", ob_x_);
  of->addRow("y", ob_y_);
  ob_radius_ = spin(-100, 100, 1, " mm");
  ob_radius_->setObjectName("editorRadius");
  ob_height_ = spin(-500, 500, 1, " mm");
  of->addRow("radius (peg, hook posts)", ob_radius_);
  of->addRow("height", ob_height_);
  ob_posts_ = new QSpinBox;
  ob_posts_->setRange(0, 8);
  ob_posts_->setKeyboardTracking(false);
  of->addRow("posts (hook: 2 or 4)", ob_posts_);
  ob_gap_ = spin(-100, 100, 1, " mm");
  of->addRow("slot gap (hook)", ob_gap_);
  ob_yaw_ = spin(-360, 360, 1, " deg");
  of->addRow("slot direction (hook)", ob_yaw_);
  ob_width_ = spin(-500, 500, 1, " mm");
  of->addRow("slot spacing (4-post hook)", ob_width_);
  ob_end_ = new QComboBox;
  ob_end_->addItems({"start", "end"});
  of->addRow("clamps the cable's (fixture)", ob_end_);
  ob_clamp_z_ = spin(-500, 1000, 1, " mm");
  of->addRow("clamp height z (fixture)", ob_clamp_z_);
  outer->addWidget(ob_box);

  auto* cable_box = new QGroupBox("cable, grasps, start");
  auto* cf = new QFormLayout(cable_box);
  length_ = spin(-5000, 5000, 1, " mm");
  diameter_ = spin(-100, 100, 2, " mm");
  rho_ = spin(-10, 10, 4, " kg/m");
  ei_ = spin(-1, 1, 7, " N m^2");
  ea_ = spin(-1e6, 1e6, 0, " N");
  mu_ = spin(-10, 10, 3, "");
  grasp_r_ = spin(-5000, 5000, 1, " mm");
  grasp_l_ = spin(-5000, 5000, 1, " mm");
  cf->addRow("length", length_);
  cf->addRow("diameter", diameter_);
  cf->addRow("mass per length", rho_);
  cf->addRow("bending stiffness EI", ei_);
  cf->addRow("axial stiffness EA", ea_);
  cf->addRow("friction", mu_);
  cf->addRow("right grasp at s", grasp_r_);
  cf->addRow("left grasp at s", grasp_l_);
  for (int side = 0; side < 2; ++side) {
    auto* row = new QWidget;
    auto* h = new QHBoxLayout(row);
    h->setContentsMargins(0, 0, 0, 0);
    for (int k = 0; k < 3; ++k) {
      QDoubleSpinBox*& b = side == 0 ? start_r_[k] : start_l_[k];
      b = spin(-2000, 2000, 1, " mm");
      h->addWidget(b);
    }
    cf->addRow(side == 0 ? "right TCP start" : "left TCP start", row);
  }
  outer->addWidget(cable_box);
  error_ = new QLabel;
  error_->setObjectName("editorError");
  error_->setWordWrap(true);
  error_->setStyleSheet("QLabel { color: #b00000; }");
  outer->addWidget(error_);
  outer->addStretch(1);

  fields_ = {{"name", ob_name_},        {"position_m", ob_x_},        {"radius_m", ob_radius_},
             {"height_m", ob_height_},  {"posts", ob_posts_},         {"gap_m", ob_gap_},
             {"slot_yaw_deg", ob_yaw_}, {"width_m", ob_width_},       {"cable_end", ob_end_},
             {"cable.length_m", length_}, {"cable.diameter_m", diameter_}, {"cable.mass_per_length_kg_per_m", rho_},
             {"cable.bending_stiffness_Nm2", ei_}, {"cable.axial_stiffness_N", ea_}, {"cable.friction_mu", mu_},
             {"grasp.right_s_m", grasp_r_}, {"grasp.left_s_m", grasp_l_}, {"start.right_tcp_m", start_r_[0]},
             {"start.left_tcp_m", start_l_[0]}};
  // Any edit: into the scenario, checked by the loader.
  for (auto* b : findChildren<QDoubleSpinBox*>()) connect(b, &QDoubleSpinBox::valueChanged, this, [this] { applyForms(); });
  connect(ob_posts_, &QSpinBox::valueChanged, this, [this] { applyForms(); });
  connect(ob_end_, &QComboBox::currentIndexChanged, this, [this] { applyForms(); });
  connect(ob_name_, &QLineEdit::editingFinished, this, [this] { applyForms(); });
}

static int selectedRow(const QTableWidget* t) {
  const auto rows = t->selectionModel()->selectedRows();
  return rows.isEmpty() ? -1 : rows.front().row();
}

void CellEditor::refreshTable() {
  const QSignalBlocker block(table_);
  const int keep = selectedRow(table_);
  table_->setRowCount(static_cast<int>(scenario_.obstacles.size()));
  for (int i = 0; i < table_->rowCount(); ++i) {
    const auto& o = scenario_.obstacles[static_cast<std::size_t>(i)];
    const Eigen::Vector2d xy = o.type == Type::kFixture ? o.clamp_B_m.head<2>() : o.xy_m;
    const QStringList cells = {QString::fromStdString(o.name), typeName(o.type), QString::number(xy.x() * 1e3, 'f', 1),
                               QString::number(xy.y() * 1e3, 'f', 1)};
    for (int c = 0; c < cells.size(); ++c) {
      auto* item = table_->item(i, c);
      if (!item) table_->setItem(i, c, item = new QTableWidgetItem);
      item->setText(cells[c]);
    }
  }
  if (keep >= 0 && keep < table_->rowCount()) table_->selectRow(keep);
}

void CellEditor::refreshForm() {
  updating_ = true;
  const int row = selectedRow(table_);
  const bool have = row >= 0 && row < static_cast<int>(scenario_.obstacles.size());
  for (QWidget* w : std::initializer_list<QWidget*>{ob_name_, ob_x_, ob_y_, ob_radius_, ob_height_, ob_posts_, ob_gap_, ob_yaw_,
                                                    ob_width_, ob_end_, ob_clamp_z_}) {
    w->setEnabled(have);
  }
  if (have) {
    const auto& o = scenario_.obstacles[static_cast<std::size_t>(row)];
    const bool fixture = o.type == Type::kFixture, hook = o.type == Type::kHook;
    ob_name_->setText(QString::fromStdString(o.name));
    ob_x_->setValue((fixture ? o.clamp_B_m.x() : o.xy_m.x()) * 1e3);
    ob_y_->setValue((fixture ? o.clamp_B_m.y() : o.xy_m.y()) * 1e3);
    ob_radius_->setValue(o.radius_m * 1e3);
    ob_height_->setValue(o.height_m * 1e3);
    ob_posts_->setValue(o.posts);
    ob_gap_->setValue(o.gap_m * 1e3);
    ob_yaw_->setValue(o.slot_yaw_rad / kDeg);
    ob_width_->setValue(o.width_m * 1e3);
    ob_end_->setCurrentIndex(o.clamps_start ? 0 : 1);
    ob_clamp_z_->setValue(o.clamp_B_m.z() * 1e3);
    ob_radius_->setEnabled(!fixture);
    ob_height_->setEnabled(!fixture);
    for (QWidget* w : std::initializer_list<QWidget*>{ob_posts_, ob_gap_, ob_yaw_, ob_width_}) w->setEnabled(hook);
    ob_end_->setEnabled(fixture);
    ob_clamp_z_->setEnabled(fixture);
  }
  const auto& c = scenario_.cable;
  length_->setValue(c.length_m * 1e3);
  diameter_->setValue(c.diameter_m * 1e3);
  rho_->setValue(c.mass_per_length_kg_per_m);
  ei_->setValue(c.bending_stiffness_Nm2);
  ea_->setValue(c.axial_stiffness_N);
  mu_->setValue(c.friction_mu);
  grasp_r_->setValue(scenario_.grasp_right_s_m * 1e3);
  grasp_l_->setValue(scenario_.grasp_left_s_m * 1e3);
  for (int k = 0; k < 3; ++k) {
    start_r_[k]->setValue(scenario_.start_right_tcp_B_m[k] * 1e3);
    start_l_[k]->setValue(scenario_.start_left_tcp_B_m[k] * 1e3);
  }
  updating_ = false;
}

void CellEditor::applyForms() {
  if (updating_) return;
  const int row = selectedRow(table_);
  if (row >= 0 && row < static_cast<int>(scenario_.obstacles.size())) {
    auto& o = scenario_.obstacles[static_cast<std::size_t>(row)];
    o.name = ob_name_->text().toStdString();
    if (o.type == Type::kFixture) {
      o.clamp_B_m = Eigen::Vector3d(ob_x_->value(), ob_y_->value(), ob_clamp_z_->value()) * 1e-3;
      o.clamps_start = ob_end_->currentIndex() == 0;
    } else {
      o.xy_m = Eigen::Vector2d(ob_x_->value(), ob_y_->value()) * 1e-3;
      o.radius_m = ob_radius_->value() * 1e-3;
      o.height_m = ob_height_->value() * 1e-3;
    }
    if (o.type == Type::kHook) {
      o.posts = ob_posts_->value();
      o.gap_m = ob_gap_->value() * 1e-3;
      o.slot_yaw_rad = ob_yaw_->value() * kDeg;
      o.width_m = ob_width_->value() * 1e-3;
    }
  }
  auto& c = scenario_.cable;
  c.length_m = length_->value() * 1e-3;
  c.diameter_m = diameter_->value() * 1e-3;
  c.mass_per_length_kg_per_m = rho_->value();
  c.bending_stiffness_Nm2 = ei_->value();
  c.axial_stiffness_N = ea_->value();
  c.friction_mu = mu_->value();
  scenario_.grasp_right_s_m = grasp_r_->value() * 1e-3;
  scenario_.grasp_left_s_m = grasp_l_->value() * 1e-3;
  for (int k = 0; k < 3; ++k) {
    scenario_.start_right_tcp_B_m[k] = start_r_[k]->value() * 1e-3;
    scenario_.start_left_tcp_B_m[k] = start_l_[k]->value() * 1e-3;
  }
  rebuildExpected();
  refreshTable();
  validate();
  emit cellChanged();
}

void CellEditor::rebuildExpected() {
  // The truth follows the cell: what each obstacle yields.
  scenario_.expected.clear();
  for (const auto& o : scenario_.obstacles) {
    sim::ExpectedContact e;
    e.obstacle = o.name;
    e.cls = o.type == Type::kPeg    ? engine::FeatureClass::kUnilateral
            : o.type == Type::kHook ? engine::FeatureClass::kBilateral
                                    : engine::FeatureClass::kFullyConstrained;
    e.points = o.type == Type::kHook ? (o.posts == 4 ? 4 : 2) : 1;
    scenario_.expected.push_back(e);
  }
}

void CellEditor::validate() {
  error_text_.clear();
  for (auto& [name, w] : fields_) w->setStyleSheet("");
  try {
    (void)sim::parseScenario(sim::scenarioYaml(scenario_), file_.isEmpty() ? "(edited cell)" : file_.toStdString());
  } catch (const engine::ConfigError& e) {
    error_text_ = QString::fromStdString(e.what());
    // The field it names, outlined: a cell-wide one by its path, an
    // obstacle's (obstacles[K].radius_m) in the obstacle form, K selected.
    std::string field = e.field();
    const auto dot = field.rfind("].");
    if (field.rfind("obstacles[", 0) == 0 && dot != std::string::npos) {
      const int k = std::atoi(field.c_str() + 10);
      field = field.substr(dot + 2);
      if (k != selectedRow(table_) && k < table_->rowCount()) {
        const QSignalBlocker block(table_);
        table_->selectRow(k);
        refreshForm();
      }
    }
    const auto it = fields_.find(field);
    if (it != fields_.end()) it->second->setStyleSheet("border: 2px solid #d00000;");
  } catch (const std::exception& e) {
    error_text_ = QString::fromStdString(e.what());
  }
  error_->setText(error_text_.isEmpty() ? "" : "the loader says: " + error_text_);
}

std::string CellEditor::freshName(const std::string& stem) const {
  for (int k = 1;; ++k) {
    const std::string n = stem + std::to_string(k);
    bool used = false;
    for (const auto& o : scenario_.obstacles) used = used || o.name == n;
    if (!used) return n;
  }
}

void CellEditor::armPlacement(Type type) {
  arming_ = true;
  armed_type_ = type;
  move_->setChecked(false);
  hint_->setText(QString("click the table in the 3D view to place a %1").arg(typeName(type)));
}

void CellEditor::setMoving(bool on) {
  moving_ = on;
  if (on) arming_ = false;
  if (move_->isChecked() != on) move_->setChecked(on);
  hint_->setText(on ? "click the table in the 3D view to move the selected obstacle there"
                    : "select an obstacle, or add one and click the table in the 3D view");
}

void CellEditor::placeAt(double x, double y) {
  const int row = selectedRow(table_);
  if (arming_) {
    sim::ObstacleSpec o;
    o.type = armed_type_;
    o.name = freshName(typeName(armed_type_));
    if (o.type == Type::kFixture) {
      o.clamps_start = true;
      for (const auto& other : scenario_.obstacles) o.clamps_start = o.clamps_start && !(other.type == Type::kFixture && other.clamps_start);
      o.clamp_B_m = Eigen::Vector3d(x, y, 0.03);
    } else {
      o.xy_m = Eigen::Vector2d(x, y);
      o.height_m = 0.06;
    }
    scenario_.obstacles.push_back(o);
    arming_ = false;
    hint_->setText(QString("placed %1 at %2 %3 mm").arg(QString::fromStdString(o.name)).arg(x * 1e3, 0, 'f', 0).arg(y * 1e3, 0, 'f', 0));
    rebuildExpected();
    refreshTable();
    table_->selectRow(table_->rowCount() - 1);
  } else if (moving_ && row >= 0) {
    auto& o = scenario_.obstacles[static_cast<std::size_t>(row)];
    if (o.type == Type::kFixture) o.clamp_B_m.head<2>() = Eigen::Vector2d(x, y);
    else o.xy_m = Eigen::Vector2d(x, y);
    refreshTable();
  } else {
    return;
  }
  refreshForm();
  validate();
  emit cellChanged();
}

void CellEditor::selectObstacle(int row) {
  if (row < 0) table_->clearSelection();
  else table_->selectRow(row);
}

void CellEditor::deleteSelected() {
  const int row = selectedRow(table_);
  if (row < 0) return;
  scenario_.obstacles.erase(scenario_.obstacles.begin() + row);
  rebuildExpected();
  table_->clearSelection();
  refreshTable();
  refreshForm();
  validate();
  emit cellChanged();
}

bool CellEditor::open(const QString& file) {
  try {
    scenario_ = sim::loadScenario(file.toStdString());
  } catch (const std::exception& e) {
    error_text_ = QString::fromStdString(e.what());
    error_->setText("the loader says: " + error_text_);
    return false;
  }
  file_ = file;
  table_->clearSelection();
  refreshTable();
  refreshForm();
  validate();
  emit cellChanged();
  return true;
}

bool CellEditor::save(const QString& file) {
  validate();
  if (!error_text_.isEmpty()) return false;
  QFile out(file);
  const QByteArray text = QByteArray::fromStdString(sim::scenarioYaml(scenario_));
  if (!out.open(QIODevice::WriteOnly | QIODevice::Truncate) || out.write(text) != text.size()) {
    error_->setText("could not write " + file + ": " + out.errorString());
    return false;
  }
  file_ = file;
  hint_->setText("saved " + file);
  return true;
}

QStringList CellEditor::runArguments(const QString& file) const {
  return {QCoreApplication::applicationFilePath(), "--scenario", file, "--run-pipeline"};
}

widgets::SceneData CellEditor::cellScene() const { return app::cellScene(scenario_); }

}  // namespace capstan::app
