#include "widgets/scene_view.h"

#include "widgets/scene_graph.h"

#include <QElapsedTimer>
#include <QMouseEvent>

#include <cstdio>
#include <QWheelEvent>

#include <osgGA/TrackballManipulator>
#include <osgViewer/Viewer>

namespace capstan::widgets {

struct SceneView::Impl {
  osg::ref_ptr<osgViewer::Viewer> viewer;
  osg::ref_ptr<osgViewer::GraphicsWindowEmbedded> window;
  SceneGraph graph;
  osg::ref_ptr<osgGA::TrackballManipulator> manipulator;
  SceneData pending;
  bool dirty = false;
  bool hidden[7] = {false, false, false, false, false, false, false};
  double dpr = 1.0;
};

SceneView::SceneView(QWidget* parent) : QOpenGLWidget(parent), impl_(std::make_unique<Impl>()) {
  setMinimumSize(320, 240);
  setFocusPolicy(Qt::StrongFocus);
}

SceneView::~SceneView() = default;

void SceneView::initializeGL() {
  impl_->dpr = devicePixelRatioF();
  impl_->viewer = new osgViewer::Viewer;
  impl_->window = impl_->viewer->setUpViewerAsEmbeddedInWindow(0, 0, static_cast<int>(width() * impl_->dpr),
                                                               static_cast<int>(height() * impl_->dpr));
  impl_->viewer->setThreadingModel(osgViewer::Viewer::SingleThreaded);
  const float* c = SceneGraph::kClear;
  impl_->viewer->getCamera()->setClearColor(osg::Vec4(c[0], c[1], c[2], c[3]));
  impl_->viewer->setSceneData(impl_->graph.root());
  impl_->manipulator = new osgGA::TrackballManipulator;
  impl_->viewer->setCameraManipulator(impl_->manipulator);
  resetView();
  impl_->viewer->realize();
}

void SceneView::resetView() { setPreset(Preset::kFront); }

void SceneView::setPreset(Preset p) {
  if (!impl_->manipulator) return;
  osg::Vec3d eye, centre, up;
  SceneGraph::preset(static_cast<SceneGraph::Preset>(p), eye, centre, up);
  impl_->manipulator->setHomePosition(eye, centre, up);
  impl_->manipulator->home(0.0);
  update();
}

void SceneView::setLayerVisible(Layer l, bool visible) {
  impl_->hidden[static_cast<int>(l)] = !visible;
  impl_->dirty = true;
  update();
}

bool SceneView::layer(Layer l) const { return !impl_->hidden[static_cast<int>(l)]; }

void SceneView::setScene(const SceneData& scene) {
  impl_->pending = scene;
  impl_->dirty = true;
  update();
}

void SceneView::resizeGL(int w, int h) {
  if (!impl_->window) return;
  const int pw = static_cast<int>(w * impl_->dpr), ph = static_cast<int>(h * impl_->dpr);
  impl_->window->resized(0, 0, pw, ph);
  impl_->window->getEventQueue()->windowResize(0, 0, pw, ph);
  impl_->viewer->getCamera()->setViewport(0, 0, pw, ph);
  impl_->viewer->getCamera()->setProjectionMatrixAsPerspective(35.0, static_cast<double>(pw) / std::max(ph, 1), 0.01, 20.0);
}

void SceneView::paintGL() {
  if (!impl_->viewer) return;
  ++frames_;
  if (impl_->dirty) {
    impl_->dirty = false;
    std::array<bool, SceneGraph::kLayers> visible{};
    for (int l = 0; l < SceneGraph::kLayers; ++l) visible[static_cast<std::size_t>(l)] = !impl_->hidden[l];
    impl_->graph.update(impl_->pending, visible);
  }
  // PLATFORM.md: the default FBO id changes on resize; set it every frame.
  impl_->window->setDefaultFboId(defaultFramebufferObject());
  QElapsedTimer t;
  t.start();
  impl_->viewer->frame();
  paint_ns_ += t.nsecsElapsed();
  if (qEnvironmentVariableIsSet("CAPSTAN_PROFILE") && frames_ % 100 == 0) {
    std::fprintf(stderr, "scene: %.1f ms a frame (last 100)\n", paint_ns_ / 100 / 1e6);
    paint_ns_ = 0;
  }
}

namespace {
int osgButton(Qt::MouseButton b) { return b == Qt::LeftButton ? 1 : b == Qt::MiddleButton ? 2 : 3; }
}  // namespace

void SceneView::mousePressEvent(QMouseEvent* e) {
  if (!impl_->window) return;
  impl_->window->getEventQueue()->mouseButtonPress(e->position().x() * impl_->dpr, e->position().y() * impl_->dpr,
                                                   osgButton(e->button()));
  update();
}
void SceneView::mouseReleaseEvent(QMouseEvent* e) {
  if (!impl_->window) return;
  impl_->window->getEventQueue()->mouseButtonRelease(e->position().x() * impl_->dpr, e->position().y() * impl_->dpr,
                                                     osgButton(e->button()));
  update();
}
void SceneView::mouseMoveEvent(QMouseEvent* e) {
  if (!impl_->window) return;
  impl_->window->getEventQueue()->mouseMotion(e->position().x() * impl_->dpr, e->position().y() * impl_->dpr);
  update();
}
void SceneView::wheelEvent(QWheelEvent* e) {
  if (!impl_->window) return;
  impl_->window->getEventQueue()->mouseScroll(e->angleDelta().y() > 0 ? osgGA::GUIEventAdapter::SCROLL_UP
                                                                      : osgGA::GUIEventAdapter::SCROLL_DOWN);
  update();
}

}  // namespace capstan::widgets
