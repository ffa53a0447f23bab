// Before any header that may pull in GL/gl.h: the GL 3.0 entry points (FBOs).
#define GL_GLEXT_PROTOTYPES
#define EGL_EGLEXT_PROTOTYPES

#include "widgets/offscreen_renderer.h"

#include <EGL/egl.h>
#include <EGL/eglext.h>
#include <GL/gl.h>
#include <GL/glext.h>

#include <QImage>
#include <QPainter>

#include "widgets/scene_overlay.h"

#include <osgViewer/Viewer>

#include <vector>

namespace capstan::widgets {

struct OffscreenRenderer::Impl {
  EGLDisplay display = EGL_NO_DISPLAY;
  EGLContext context = EGL_NO_CONTEXT;
  GLuint fbo = 0, colour = 0, depth = 0;
  int w = 0, h = 0;
  osg::ref_ptr<osgViewer::Viewer> viewer;
  osg::ref_ptr<osgViewer::GraphicsWindowEmbedded> window;
  SceneGraph graph;

  ~Impl() {
    if (display == EGL_NO_DISPLAY) return;
    if (context != EGL_NO_CONTEXT) {
      eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, context);
      viewer = nullptr;  // releases OSG's GL objects while the context is current
      if (fbo) glDeleteFramebuffers(1, &fbo);
      if (colour) glDeleteRenderbuffers(1, &colour);
      if (depth) glDeleteRenderbuffers(1, &depth);
      eglMakeCurrent(display, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
      eglDestroyContext(display, context);
    }
    eglTerminate(display);
  }
};

OffscreenRenderer::OffscreenRenderer() : impl_(std::make_unique<Impl>()) {}
OffscreenRenderer::~OffscreenRenderer() = default;

bool OffscreenRenderer::init(int width, int height, std::string& error) {
  Impl& m = *impl_;
  auto getPlatformDisplay =
      reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
  if (!getPlatformDisplay) {
    error = "EGL has no eglGetPlatformDisplayEXT";
    return false;
  }
  m.display = getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr);
  EGLint major = 0, minor = 0;
  if (m.display == EGL_NO_DISPLAY || !eglInitialize(m.display, &major, &minor)) {
    error = "no Mesa EGL surfaceless display (is libegl-mesa0 installed?)";
    return false;
  }
  if (!eglBindAPI(EGL_OPENGL_API)) {
    error = "EGL cannot bind desktop OpenGL";
    return false;
  }
  const EGLint attribs[] = {EGL_SURFACE_TYPE, EGL_PBUFFER_BIT, EGL_RED_SIZE, 8, EGL_GREEN_SIZE, 8, EGL_BLUE_SIZE, 8,
                            EGL_DEPTH_SIZE, 24, EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
  EGLConfig config = nullptr;
  EGLint n = 0;
  if (!eglChooseConfig(m.display, attribs, &config, 1, &n) || n < 1) config = nullptr;  // surfaceless: no config is fine
  m.context = eglCreateContext(m.display, config, EGL_NO_CONTEXT, nullptr);
  if (m.context == EGL_NO_CONTEXT || !eglMakeCurrent(m.display, EGL_NO_SURFACE, EGL_NO_SURFACE, m.context)) {
    error = "cannot create or bind a surfaceless EGL context";
    return false;
  }
  m.w = width;
  m.h = height;
  glGenFramebuffers(1, &m.fbo);
  glBindFramebuffer(GL_FRAMEBUFFER, m.fbo);
  glGenRenderbuffers(1, &m.colour);
  glBindRenderbuffer(GL_RENDERBUFFER, m.colour);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, m.colour);
  glGenRenderbuffers(1, &m.depth);
  glBindRenderbuffer(GL_RENDERBUFFER, m.depth);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8, width, height);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, m.depth);
  if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
    error = "the offscreen framebuffer is incomplete";
    return false;
  }
  m.viewer = new osgViewer::Viewer;
  m.window = m.viewer->setUpViewerAsEmbeddedInWindow(0, 0, width, height);
  m.viewer->setThreadingModel(osgViewer::Viewer::SingleThreaded);
  m.window->setDefaultFboId(m.fbo);
  const float* c = SceneGraph::kClear;
  m.viewer->getCamera()->setClearColor(osg::Vec4(c[0], c[1], c[2], c[3]));
  m.viewer->getCamera()->setViewport(0, 0, width, height);
  m.viewer->getCamera()->setProjectionMatrixAsPerspective(35.0, static_cast<double>(width) / height, 0.01, 20.0);
  m.viewer->setSceneData(m.graph.root());
  m.viewer->realize();
  return true;
}

bool OffscreenRenderer::render(const SceneData& data, const std::string& png_path, std::string& error) {
  Impl& m = *impl_;
  if (!m.viewer) {
    error = "the offscreen renderer is not initialised";
    return false;
  }
  eglMakeCurrent(m.display, EGL_NO_SURFACE, EGL_NO_SURFACE, m.context);
  std::array<bool, SceneGraph::kLayers> visible;
  visible.fill(true);
  m.graph.update(data, visible);
  osg::Vec3d eye, centre, up;
  SceneGraph::preset(preset_, eye, centre, up);
  m.viewer->getCamera()->setViewMatrixAsLookAt(eye, centre, up);
  glBindFramebuffer(GL_FRAMEBUFFER, m.fbo);
  m.viewer->frame();
  glFinish();
  std::vector<unsigned char> pixels(static_cast<std::size_t>(m.w) * m.h * 4);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, m.fbo);
  glReadPixels(0, 0, m.w, m.h, GL_RGBA, GL_UNSIGNED_BYTE, pixels.data());
  // GL's rows run bottom-up.
  QImage image = QImage(pixels.data(), m.w, m.h, m.w * 4, QImage::Format_RGBA8888).mirrored(false, true);
  {
    QPainter painter(&image);
    paintSceneOverlay(painter, data, [&](const Eigen::Vector3d& p, QPointF* at) { return projectWith(*m.viewer->getCamera(), p, 1.0, at); },
                      image.size(), true);
  }
  if (!image.save(QString::fromStdString(png_path), "PNG")) {
    error = "cannot write " + png_path;
    return false;
  }
  return true;
}

}  // namespace capstan::widgets
