#pragma once

#include "widgets/scene_data.h"

#include <QOpenGLWidget>

#include <memory>

namespace capstan::widgets {

/// The 3D view: OpenSceneGraph embedded in a QOpenGLWidget (single-threaded
/// viewer, GraphicsWindowEmbedded; PLATFORM.md). Draws the table, posts,
/// fixtures, the robot's arms as link chains, the cable, the semantic graph
/// (feature points coloured by class: G grey, U blue, B orange, F red; their
/// frames as axes; edges coloured by tension), the active estimate with its
/// 3-sigma ellipsoid, the ground truth and the wrist forces. Orbit (left
/// drag), pan (middle), zoom (wheel); resetView() and preset views.
class SceneView : public QOpenGLWidget {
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
  long frames() const { return frames_; }

 protected:
  void initializeGL() override;
  void resizeGL(int w, int h) override;
  void paintGL() override;
  void mousePressEvent(QMouseEvent* e) override;
  void mouseReleaseEvent(QMouseEvent* e) override;
  void mouseMoveEvent(QMouseEvent* e) override;
  void wheelEvent(QWheelEvent* e) override;

 private:
  bool layer(Layer l) const;
  long frames_ = 0;
  qint64 paint_ns_ = 0;  // OSG frame time since the last profile line (CAPSTAN_PROFILE)
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace capstan::widgets
