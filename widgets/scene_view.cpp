#include "widgets/scene_view.h"

#include "widgets/scene_graph.h"
#include "widgets/scene_overlay.h"

#include <QElapsedTimer>
#include <QImage>
#include <QMouseEvent>
#include <QOpenGLFunctions>
#include <QOpenGLExtraFunctions>
#include <QOpenGLWindow>
#include <QPainter>
#include <QSurfaceFormat>
#include <QVBoxLayout>
#include <QWheelEvent>

#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <vector>

#include <osgGA/TrackballManipulator>
#include <osgViewer/Viewer>

namespace capstan::widgets {

class SceneView::GlWindow : public QOpenGLWindow {
 public:
  SceneGraph graph;
  osg::ref_ptr<osgViewer::Viewer> viewer;
  osg::ref_ptr<osgViewer::GraphicsWindowEmbedded> window;
  osg::ref_ptr<osgGA::TrackballManipulator> manipulator;
  SceneData pending;
  bool dirty = false;
  std::array<bool, SceneGraph::kLayers> hidden{};
  double dpr = 1.0;
  long frames = 0;
  QImage overlay;            // the labels, painted by Qt's raster engine each frame
  std::vector<QRect> boxes;  // what the last frame painted in it
  QImage legend;             // painted once
  qint64 paint_ns = 0;  // OSG frame time since the last profile line (CAPSTAN_PROFILE)

  void setPreset(Preset p) {
    if (!manipulator) return;
    osg::Vec3d eye, centre, up;
    SceneGraph::preset(static_cast<SceneGraph::Preset>(p), eye, centre, up);
    manipulator->setHomePosition(eye, centre, up);
    manipulator->home(0.0);
    update();
  }

 protected:
  void initializeGL() override {
    dpr = devicePixelRatio();
    viewer = new osgViewer::Viewer;
    window = viewer->setUpViewerAsEmbeddedInWindow(0, 0, static_cast<int>(width() * dpr), static_cast<int>(height() * dpr));
    viewer->setThreadingModel(osgViewer::Viewer::SingleThreaded);
    const float* c = SceneGraph::kClear;
    viewer->getCamera()->setClearColor(osg::Vec4(c[0], c[1], c[2], c[3]));
    viewer->setSceneData(graph.root());
    manipulator = new osgGA::TrackballManipulator;
    viewer->setCameraManipulator(manipulator);
    setPreset(Preset::kFront);
    viewer->realize();
  }

  void resizeGL(int w, int h) override {
    if (!window) return;
    // QOpenGLWindow passes device pixels.
    window->resized(0, 0, w, h);
    window->getEventQueue()->windowResize(0, 0, w, h);
    viewer->getCamera()->setViewport(0, 0, w, h);
    viewer->getCamera()->setProjectionMatrixAsPerspective(35.0, static_cast<double>(w) / std::max(h, 1), 0.01, 20.0);
  }

 public:
  /// Where feature point i of the scene is drawn, in the window's logical
  /// pixels (top left origin); false when it is behind the eye or absent.
  bool project(int i, QPointF* out) const {
    if (i < 0 || i >= static_cast<int>(pending.points.size())) return false;
    return projectPoint(pending.points[static_cast<std::size_t>(i)].p, out);
  }
  bool projectPoint(const Eigen::Vector3d& p, QPointF* out) const {
    if (!viewer) return false;
    return projectWith(*viewer->getCamera(), p, dpr, out);
  }
  /// The feature point drawn nearest to a click, within 12 pixels; -1 none.
  int pick(const QPointF& at) const {
    int best = -1;
    double best_d = 12.0;
    for (int i = 0; i < static_cast<int>(pending.points.size()); ++i) {
      QPointF q;
      if (!project(i, &q)) continue;
      const double d = std::hypot(q.x() - at.x(), q.y() - at.y());
      if (d < best_d) {
        best_d = d;
        best = i;
      }
    }
    return best;
  }
  std::function<void(int)> on_pick;  // a click (no drag) on a feature point
  std::function<void(double, double)> on_table;  // a click (no drag) on the table plane z = 0, in {B} [m]
  /// Where the ray through a click meets the table plane z = 0, in {B} [m].
  bool onTable(const QPointF& at, Eigen::Vector2d* xy) const {
    if (!viewer || !viewer->getCamera()->getViewport()) return false;
    const osg::Camera* cam = viewer->getCamera();
    const osg::Matrixd inv = osg::Matrixd::inverse(worldToWindow(*cam));
    const double wx = at.x() * dpr, wy = cam->getViewport()->height() - at.y() * dpr;
    const osg::Vec3d a = osg::Vec3d(wx, wy, 0.0) * inv, b = osg::Vec3d(wx, wy, 1.0) * inv;
    if (std::abs(b.z() - a.z()) < 1e-12) return false;
    const double t = -a.z() / (b.z() - a.z());
    if (t < 0.0 || t > 1.0) return false;
    const osg::Vec3d p = a + (b - a) * t;
    *xy = Eigen::Vector2d(p.x(), p.y());
    return true;
  }

 protected:

  void paintGL() override {
    if (!viewer) return;
    ++frames;
    if (dirty) {
      dirty = false;
      std::array<bool, SceneGraph::kLayers> visible{};
      for (int l = 0; l < SceneGraph::kLayers; ++l) visible[static_cast<std::size_t>(l)] = !hidden[static_cast<std::size_t>(l)];
      graph.update(pending, visible);
    }
    // PLATFORM.md: set the default FBO id every frame.
    window->setDefaultFboId(defaultFramebufferObject());
    QElapsedTimer t;
    t.start();
    viewer->frame();
    {
      // Labels and the legend, by Qt over the 3D picture. The labels are
      // painted by the raster engine into an image, and only the boxes it
      // painted are drawn with GL (a whole-view image cost llvmpipe 7 to
      // 12 ms a frame): text drawn by Qt's GL engine puts a GL glyph cache
      // on the shared font engines, which Qt Charts' static text item frees
      // at exit after the GL context is gone (a crash on quit). OSG is then
      // told its GL state is no longer what it left.
      const QSize device(static_cast<int>(width() * dpr), static_cast<int>(height() * dpr));
      if (overlay.size() != device) {
        overlay = QImage(device, QImage::Format_ARGB32_Premultiplied);
        overlay.fill(Qt::transparent);
        boxes.clear();
      }
      overlay.setDevicePixelRatio(dpr);
      {
        QPainter image_painter(&overlay);
        // Only the last frame's boxes are cleared, not the whole image.
        image_painter.setCompositionMode(QPainter::CompositionMode_Source);
        for (const QRect& b : boxes) image_painter.fillRect(b, Qt::transparent);
        image_painter.setCompositionMode(QPainter::CompositionMode_SourceOver);
        boxes = paintSceneOverlay(image_painter, pending, [this](const Eigen::Vector3d& p, QPointF* at) { return projectPoint(p, at); },
                                  size(), !hidden[SceneGraph::kGraph], false);
      }
      QPainter painter(this);
      const QRect view(QPoint(0, 0), size());
      for (const QRect& box : boxes) {
        const QRect b = box.intersected(view);
        if (b.isEmpty()) continue;
        const QRect source(static_cast<int>(b.x() * dpr), static_cast<int>(b.y() * dpr), static_cast<int>(b.width() * dpr),
                           static_cast<int>(b.height() * dpr));
        painter.drawImage(b, overlay.copy(source));
      }
      // The legend never changes: painted once, and the GL engine keeps its
      // texture (the same image) from frame to frame.
      if (legendFits(size())) {
        if (legend.isNull() || legend.devicePixelRatio() != dpr) {
          QImage l(QSize(static_cast<int>(480 * dpr), static_cast<int>(360 * dpr)), QImage::Format_ARGB32_Premultiplied);  // room for larger fonts
          l.setDevicePixelRatio(dpr);
          l.fill(Qt::transparent);
          QPainter lp(&l);
          const QRect r = paintSceneLegend(lp);
          lp.end();
          legend = l.copy(QRect(0, 0, static_cast<int>((r.right() + 1) * dpr), static_cast<int>((r.bottom() + 1) * dpr)));
          legend.setDevicePixelRatio(dpr);
        }
        painter.drawImage(QPointF(0, 0), legend);
      }
      painter.end();
      // Qt's GL paint engine leaves its shader program, buffers and
      // vertex attributes bound; OSG draws fixed-function and believes the
      // defaults are current after a reset.
      QOpenGLExtraFunctions* gl = context()->extraFunctions();
      gl->glUseProgram(0);
      gl->glBindVertexArray(0);
      gl->glBindBuffer(GL_ARRAY_BUFFER, 0);
      gl->glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, 0);
      for (GLuint a = 0; a < 8; ++a) gl->glDisableVertexAttribArray(a);
      gl->glActiveTexture(GL_TEXTURE0);
      gl->glBindTexture(GL_TEXTURE_2D, 0);
      gl->glDisable(GL_SCISSOR_TEST);
      gl->glDisable(GL_STENCIL_TEST);
      gl->glDisable(GL_BLEND);
      gl->glEnable(GL_DEPTH_TEST);
      gl->glDepthMask(GL_TRUE);
      gl->glColorMask(GL_TRUE, GL_TRUE, GL_TRUE, GL_TRUE);
      if (osg::State* st = window->getState()) {
        st->dirtyAllModes();
        st->dirtyAllAttributes();
        st->dirtyAllVertexArrays();
      }
    }
    if (qEnvironmentVariableIsSet("CAPSTAN_PROFILE_FINISH")) context()->functions()->glFinish();
    paint_ns += t.nsecsElapsed();
    if (qEnvironmentVariableIsSet("CAPSTAN_PROFILE") && frames % 100 == 0) {
      std::fprintf(stderr, "scene: %.1f ms a frame (last 100)\n", paint_ns / 100 / 1e6);
      paint_ns = 0;
    }
  }

  static int osgButton(Qt::MouseButton b) { return b == Qt::LeftButton ? 1 : b == Qt::MiddleButton ? 2 : 3; }
  QPointF press_at;
  void mousePressEvent(QMouseEvent* e) override {
    if (!window) return;
    press_at = e->position();
    window->getEventQueue()->mouseButtonPress(e->position().x() * dpr, e->position().y() * dpr, osgButton(e->button()));
    update();
  }
  void mouseReleaseEvent(QMouseEvent* e) override {
    if (!window) return;
    // A left click that did not drag selects the feature point under it.
    if (e->button() == Qt::LeftButton && (e->position() - press_at).manhattanLength() < 4.0 && on_pick) {
      const int i = pick(e->position());
      if (i >= 0) on_pick(i);
    }
    Eigen::Vector2d xy;
    if (e->button() == Qt::LeftButton && (e->position() - press_at).manhattanLength() < 4.0 && on_table &&
        onTable(e->position(), &xy)) {
      on_table(xy.x(), xy.y());
    }
    window->getEventQueue()->mouseButtonRelease(e->position().x() * dpr, e->position().y() * dpr, osgButton(e->button()));
    update();
  }
  void mouseMoveEvent(QMouseEvent* e) override {
    if (!window) return;
    window->getEventQueue()->mouseMotion(e->position().x() * dpr, e->position().y() * dpr);
    update();
  }
  void wheelEvent(QWheelEvent* e) override {
    if (!window) return;
    window->getEventQueue()->mouseScroll(e->angleDelta().y() > 0 ? osgGA::GUIEventAdapter::SCROLL_UP
                                                                 : osgGA::GUIEventAdapter::SCROLL_DOWN);
    update();
  }
};

SceneView::SceneView(QWidget* parent) : QWidget(parent) {
  gl_ = new GlWindow;
  // A window's default format has no depth buffer (a QOpenGLWidget's FBO has).
  QSurfaceFormat format = QSurfaceFormat::defaultFormat();
  format.setDepthBufferSize(24);
  format.setStencilBufferSize(8);
  gl_->setFormat(format);
  QWidget* container = QWidget::createWindowContainer(gl_, this);  // takes ownership of gl_
  container->setFocusPolicy(Qt::StrongFocus);
  auto* layout = new QVBoxLayout(this);
  layout->setContentsMargins(0, 0, 0, 0);
  layout->addWidget(container);
  setMinimumSize(320, 240);
  gl_->on_pick = [this](int i) {
    setSelected(i);
    emit pointClicked(i);
  };
  gl_->on_table = [this](double x, double y) { emit tableClicked(x, y); };
}

void SceneView::setSelected(int index) {
  if (gl_->pending.selected == index) return;
  selected_ = index;
  gl_->pending.selected = index;
  gl_->dirty = true;
  gl_->update();
}

bool SceneView::tablePoint(const QPoint& at, Eigen::Vector2d* xy_m) const { return gl_->onTable(QPointF(at), xy_m); }

bool SceneView::pointPosition(int index, QPoint* at) const {
  QPointF q;
  if (!gl_->project(index, &q)) return false;
  *at = q.toPoint();
  return true;
}

SceneView::~SceneView() = default;

void SceneView::resetView() { setPreset(Preset::kFront); }

void SceneView::setPreset(Preset p) { gl_->setPreset(p); }

void SceneView::setLayerVisible(Layer l, bool visible) {
  gl_->hidden[static_cast<std::size_t>(l)] = !visible;
  gl_->dirty = true;
  gl_->update();
}

void SceneView::setScene(const SceneData& scene) {
  gl_->pending = scene;
  gl_->pending.selected = selected_ < static_cast<int>(scene.points.size()) ? selected_ : -1;
  gl_->dirty = true;
  gl_->update();
}

QWindow* SceneView::glWindow() const { return gl_; }

long SceneView::frames() const { return gl_->frames; }

QImage SceneView::grabFramebuffer() {
  if (!gl_->isExposed()) return {};
  return gl_->grabFramebuffer();
}

QImage SceneView::grabWithScene(QWidget& top, SceneView* view) {
  QImage img = top.grab().toImage();
  if (view == nullptr || !view->isVisible()) return img;
  const QImage scene = view->grabFramebuffer();
  if (scene.isNull()) return img;
  QPainter painter(&img);
  const QRect r(view->mapTo(&top, QPoint(0, 0)), view->size());  // logical: the painter scales by the image's ratio
  painter.drawImage(r, scene);
  return img;
}

}  // namespace capstan::widgets
