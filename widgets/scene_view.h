#pragma once

#include "widgets/scene_data.h"

#include <QImage>
#include <QWidget>

class QWindow;

#include <memory>

namespace capstan::widgets {

/// The 3D view: OpenSceneGraph (single-threaded viewer, GraphicsWindowEmbedded;
/// PLATFORM.md) in a QOpenGLWindow of its own, embedded with
/// QWidget::createWindowContainer. Not a QOpenGLWidget: in a window with one,
/// Qt composites the whole top level through OpenGL at every 3D frame, which
/// under Mesa's software renderer cost about 20 ms a frame at 1600 x 1000,
/// four times the OSG frame itself; as a native child window only the view's
/// own pixels are swapped and the other widgets repaint what changed.
/// Draws the table, posts, fixtures, the robot's arms as link chains, the
/// cable, the semantic graph (feature points coloured by class: G grey, U
/// blue, B orange, F red; their frames as axes; edges coloured by tension),
/// the active estimate with its 3-sigma ellipsoid, the ground truth and the
/// wrist forces. Orbit (left drag), pan (middle), zoom (wheel); resetView()
/// and preset views.
class SceneView : public QWidget {
  Q_OBJECT
 public:
  explicit SceneView(QWidget* parent = nullptr);
  ~SceneView() override;
  /// Replaces what is drawn (cheap: rebuilds the dynamic layer only).
  void setScene(const SceneData& data);
  void resetView();
  enum class Preset { kFront, kTop, kSide };
  void setPreset(Preset p);
  /// Layers that can be switched off.
  enum class Layer { kRobot, kCable, kGraph, kFrames, kEstimate, kTruth, kForces };
  void setLayerVisible(Layer layer, bool visible);
  /// Frames drawn so far.
  long frames() const;
  /// The view as last drawn (renders a frame first); null before it is shown.
  QImage grabFramebuffer();
  /// `top` grabbed with the 3D view's pixels in place (QWidget::grab() does
  /// not capture a native child window's OpenGL content).
  static QImage grabWithScene(QWidget& top, SceneView* view);
  /// The native window the view draws in (it has the keyboard focus after a
  /// click in the view).
  QWindow* glWindow() const;
  /// The feature point shown selected (a halo and a bold label; -1 none).
  void setSelected(int index);
  int selected() const { return selected_; }
  /// Where feature point `index` is drawn, in the view's pixels; false when
  /// it is not in view.
  bool pointPosition(int index, QPoint* at) const;
  /// Where a click at `at` (view pixels) meets the table plane z = 0 [m].
  bool tablePoint(const QPoint& at, Eigen::Vector2d* xy_m) const;

 signals:
  /// The operator clicked feature point `index` in the view.
  void pointClicked(int index);
  /// The operator clicked the table plane (z = 0) at (x, y) in {B} [m]
  /// (the cell editor places and moves obstacles there).
  void tableClicked(double x_m, double y_m);

 private:
  int selected_ = -1;
  class GlWindow;
  GlWindow* gl_ = nullptr;  // owned by the container widget
};

}  // namespace capstan::widgets
