#pragma once

#include "widgets/scene_data.h"

#include <osg/Camera>
#include <osg/Group>

#include <QPointF>
#include <osg/MatrixTransform>
#include <osg/Vec3d>
#include <osg/ref_ptr>


#include <array>
#include <vector>

namespace capstan::widgets {

/// Where p in {B} falls in `camera`'s viewport, in logical pixels (device
/// pixels / dpr, top left origin); false behind the camera.
bool projectWith(const osg::Camera& camera, const Eigen::Vector3d& p, double dpr, QPointF* out);
/// {B} to `camera`'s window coordinates (device pixels, bottom left origin);
/// the camera must have a viewport.
osg::Matrixd worldToWindow(const osg::Camera& camera);

/// The 3D scene as an OpenSceneGraph graph, shared by the console's view
/// (SceneView) and the headless renderer (OffscreenRenderer): a static part
/// (table, base axes) and a dynamic part rebuilt from SceneData.
class SceneGraph {
 public:
  /// Layers that can be switched off, in SceneView::Layer's order.
  enum Layer { kRobot, kCable, kGraph, kFrames, kEstimate, kTruth, kForces, kLayers };
  /// Camera presets, in SceneView::Preset's order.
  enum Preset { kFront, kTop, kSide };

  SceneGraph();
  osg::Group* root() const { return root_.get(); }
  /// Rebuilds the dynamic part.
  void update(const SceneData& d, const std::array<bool, kLayers>& visible);
  /// Eye, centre and up of a preset view.
  static void preset(Preset p, osg::Vec3d& eye, osg::Vec3d& centre, osg::Vec3d& up);
  /// The background colour.
  static constexpr float kClear[4] = {0.93f, 0.94f, 0.96f, 1.0f};

 private:
  void updateRobot(const SceneData& d, bool visible);
  void updateCell(const SceneData& d);

  osg::ref_ptr<osg::Group> root_, dynamic_;
  // The robot's solids are built once and then only moved (tessellating
  // them every frame costs more than the frame).
  osg::ref_ptr<osg::Group> robot_;
  std::vector<osg::ref_ptr<osg::MatrixTransform>> robot_xf_;
  std::vector<SceneData::Solid::Shape> robot_shapes_;
  osg::ref_ptr<osg::Group> cell_;      // posts and fixtures
  double cell_signature_ = -1.0;
};

}  // namespace capstan::widgets
