#pragma once

#include "sim/scenario.h"
#include "widgets/scene_data.h"

#include <QString>
#include <QWidget>

#include <map>

QT_BEGIN_NAMESPACE
class QComboBox;
class QDoubleSpinBox;
class QLabel;
class QLineEdit;
class QPushButton;
class QSpinBox;
class QTableWidget;
QT_END_NAMESPACE

namespace capstan::app {

/// The console's cell editor (a dock): the scenario being edited, its
/// obstacles in a table, a form for the selected one and for the cable, the
/// grasps and the start pose. Pegs, hooks and fixtures are placed and moved
/// by clicking the table in the 3D view (placeAt, fed by SceneView's
/// tableClicked), deleted with a button. Every edit is checked at once by the
/// scenario loader itself (sim::parseScenario of the YAML it would save):
/// its error, which names the field and the value, is shown under the form
/// and the field is outlined red. The expected contacts follow the
/// obstacles (a peg one U, a hook two B or four, a fixture one F). Saved
/// with sim::scenarioYaml, so opening a scenario and saving it unchanged
/// writes an equivalent file. In app/, not ui/: it needs the simulator's
/// scenario loader, and ui/ links no sim.
class CellEditor : public QWidget {
  Q_OBJECT
 public:
  explicit CellEditor(sim::Scenario scenario, QWidget* parent = nullptr);
  const sim::Scenario& scenario() const { return scenario_; }
  /// The loader's error for the scenario as it stands ("" when it loads).
  QString error() const { return error_text_; }
  /// Loads a scenario file (false, the error shown, when it does not load).
  bool open(const QString& file);
  /// Writes the scenario (false with the reason shown when it cannot be
  /// written or does not load).
  bool save(const QString& file);
  /// A click on the table at (x, y) in {B} [m]: places the obstacle an
  /// "Add" button armed, or moves the selected one when "Move" is on.
  void placeAt(double x_m, double y_m);
  /// Arms placing a new obstacle of `type` at the next table click.
  void armPlacement(sim::ObstacleSpec::Type type);
  /// Selects obstacle row `row` (-1: none).
  void selectObstacle(int row);
  void setMoving(bool on);
  void deleteSelected();
  /// The command line that runs the saved scenario in a new console.
  QStringList runArguments(const QString& file) const;
  /// What the editor would draw: the scenario's posts and fixtures.
  widgets::SceneData cellScene() const;

 signals:
  /// The cell as drawn changed (an obstacle placed, moved, edited, deleted).
  void cellChanged();

 private:
  void buildUi();
  void refreshTable();
  void refreshForm();
  /// Reads the forms into scenario_ and checks it.
  void applyForms();
  void validate();
  void rebuildExpected();
  std::string freshName(const std::string& stem) const;

  sim::Scenario scenario_;
  QString file_;
  QString error_text_;
  bool arming_ = false;
  sim::ObstacleSpec::Type armed_type_ = sim::ObstacleSpec::Type::kPeg;
  bool moving_ = false;
  bool updating_ = false;  // the forms are being filled from scenario_
  QTableWidget* table_ = nullptr;
  QLabel* hint_ = nullptr;
  QLabel* error_ = nullptr;
  QPushButton* move_ = nullptr;
  // The selected obstacle's fields.
  QLineEdit* ob_name_ = nullptr;
  QDoubleSpinBox *ob_x_ = nullptr, *ob_y_ = nullptr, *ob_radius_ = nullptr, *ob_height_ = nullptr, *ob_gap_ = nullptr,
                 *ob_yaw_ = nullptr, *ob_width_ = nullptr, *ob_clamp_z_ = nullptr;
  QSpinBox* ob_posts_ = nullptr;
  QComboBox* ob_end_ = nullptr;
  // The cable, the grasps, the start pose.
  QDoubleSpinBox *length_ = nullptr, *diameter_ = nullptr, *rho_ = nullptr, *ei_ = nullptr, *ea_ = nullptr, *mu_ = nullptr;
  QDoubleSpinBox *grasp_r_ = nullptr, *grasp_l_ = nullptr;
  QDoubleSpinBox* start_r_[3] = {nullptr, nullptr, nullptr};
  QDoubleSpinBox* start_l_[3] = {nullptr, nullptr, nullptr};
  /// Each form field by the loader's name for it ("cable.length_m",
  /// "radius_m" for the selected obstacle), to outline the one in error.
  std::map<std::string, QWidget*> fields_;
};

}  // namespace capstan::app
