#include "widgets/scene_graph.h"

#include <osg/Geode>
#include <osg/Geometry>
#include <osg/LineWidth>
#include <osg/MatrixTransform>
#include <osg/ShapeDrawable>
#include "widgets/scene_overlay.h"

#include <cmath>
#include <cstdio>

#include <Eigen/Eigenvalues>

namespace capstan::widgets {
namespace {

osg::Vec3 v(const Eigen::Vector3d& p) { return osg::Vec3(p.x(), p.y(), p.z()); }

osg::Vec4 classColour(char c) {
  const Eigen::Vector4d k = classColourRgba(c);
  return osg::Vec4(k.x(), k.y(), k.z(), k.w());
}

// Blue (slack) to red (2x f_d at 4 N) by tension.
osg::Vec4 tensionColour(double t) {
  const Eigen::Vector4d k = tensionColourRgba(t);
  return osg::Vec4(k.x(), k.y(), k.z(), k.w());
}

osg::ref_ptr<osg::ShapeDrawable> shape(osg::Shape* s, const osg::Vec4& colour) {
  osg::ref_ptr<osg::ShapeDrawable> d = new osg::ShapeDrawable(s);
  d->setColor(colour);
  return d;
}

// The small spheres rebuilt at every update (points, halo, truth, TCPs, the
// ellipsoid) at a third of OSG's default tessellation: building them cost
// the GUI thread 1.1 to 1.5 ms a frame, 0.3 ms so, and at their size on
// screen the facets do not show.
osg::ref_ptr<osg::ShapeDrawable> smallSphere(const osg::Vec3& at, float radius, const osg::Vec4& colour) {
  static const osg::ref_ptr<osg::TessellationHints> coarse = [] {
    osg::ref_ptr<osg::TessellationHints> h = new osg::TessellationHints;
    h->setDetailRatio(0.35f);
    return h;
  }();
  osg::ref_ptr<osg::ShapeDrawable> d = new osg::ShapeDrawable(new osg::Sphere(at, radius), coarse.get());
  d->setColor(colour);
  return d;
}

// Line segments with per-vertex colours, unlit.
class Lines {
 public:
  void add(const osg::Vec3& a, const osg::Vec3& b, const osg::Vec4& c) {
    v_->push_back(a);
    v_->push_back(b);
    c_->push_back(c);
    c_->push_back(c);
  }
  osg::ref_ptr<osg::Geometry> geometry(float width) {
    osg::ref_ptr<osg::Geometry> g = new osg::Geometry;
    g->setVertexArray(v_);
    g->setColorArray(c_, osg::Array::BIND_PER_VERTEX);
    g->addPrimitiveSet(new osg::DrawArrays(GL_LINES, 0, static_cast<int>(v_->size())));
    osg::StateSet* ss = g->getOrCreateStateSet();
    ss->setMode(GL_LIGHTING, osg::StateAttribute::OFF);
    ss->setAttribute(new osg::LineWidth(width));
    return g;
  }

 private:
  osg::ref_ptr<osg::Vec3Array> v_ = new osg::Vec3Array;
  osg::ref_ptr<osg::Vec4Array> c_ = new osg::Vec4Array;
};


}  // namespace

osg::Matrixd worldToWindow(const osg::Camera& cam) {
  return cam.getViewMatrix() * cam.getProjectionMatrix() * cam.getViewport()->computeWindowMatrix();
}

bool projectWith(const osg::Camera& cam, const Eigen::Vector3d& p, double dpr, QPointF* out) {
  if (!cam.getViewport()) return false;
  const osg::Vec3d q(p.x(), p.y(), p.z());
  if ((q * cam.getViewMatrix()).z() >= 0.0) return false;  // behind the camera
  const osg::Vec3d s = q * worldToWindow(cam);
  *out = QPointF(s.x() / dpr, (cam.getViewport()->height() - s.y()) / dpr);
  return true;
}

SceneGraph::SceneGraph()
    : root_(new osg::Group), dynamic_(new osg::Group), robot_(new osg::Group), cell_(new osg::Group) {
  // The table: a thin slab under z = 0.
  osg::ref_ptr<osg::Geode> table = new osg::Geode;
  table->addDrawable(shape(new osg::Box(osg::Vec3(0.45f, 0.0f, -0.005f), 0.6f, 1.0f, 0.01f), {0.78f, 0.72f, 0.62f, 1.0f}));
  root_->addChild(table);
  // Base frame axes.
  Lines axes;
  axes.add({0, 0, 0}, {0.1f, 0, 0}, {1, 0, 0, 1});
  axes.add({0, 0, 0}, {0, 0.1f, 0}, {0, 0.7f, 0, 1});
  axes.add({0, 0, 0}, {0, 0, 0.1f}, {0, 0, 1, 1});
  // The table grid, every 50 mm, a shade darker than the table.
  Lines grid;
  const osg::Vec4 grid_colour(0.42f, 0.38f, 0.32f, 1.0f);
  for (double x = 0.15; x <= 0.75 + 1e-9; x += kGridSpacing_m) grid.add(osg::Vec3(x, -0.5f, 0.0005f), osg::Vec3(x, 0.5f, 0.0005f), grid_colour);
  for (double y = -0.5; y <= 0.5 + 1e-9; y += kGridSpacing_m) grid.add(osg::Vec3(0.15f, y, 0.0005f), osg::Vec3(0.75f, y, 0.0005f), grid_colour);
  osg::ref_ptr<osg::Geode> ag = new osg::Geode;
  ag->addDrawable(grid.geometry(1.0f));
  ag->addDrawable(axes.geometry(2.0f));
  root_->addChild(ag);
  root_->addChild(dynamic_);
  root_->addChild(robot_);
  root_->addChild(cell_);
}

void SceneGraph::updateCell(const SceneData& d) {
  // The cell changes with the scenario only: rebuilt when its layout does.
  double signature = static_cast<double>(d.posts.size()) * 1e3 + static_cast<double>(d.fixtures.size());
  for (const auto& post : d.posts) signature += post.base.sum() + post.radius + post.height;
  for (const auto& b : d.fixtures) signature += b.center.sum() + b.size.sum();
  if (signature == cell_signature_ && cell_->getNumChildren() > 0) return;
  cell_signature_ = signature;
  cell_->removeChildren(0, cell_->getNumChildren());
  osg::ref_ptr<osg::Geode> g = new osg::Geode;
  for (const auto& post : d.posts) {
    g->addDrawable(shape(new osg::Cylinder(v(post.base) + osg::Vec3(0, 0, post.height / 2), post.radius, post.height),
                         {0.13f, 0.16f, 0.22f, 1.0f}));  // dark slate on the light table
  }
  for (const auto& b : d.fixtures) {
    g->addDrawable(shape(new osg::Box(v(b.center), b.size.x(), b.size.y(), b.size.z()), {0.32f, 0.12f, 0.36f, 1.0f}));
  }
  cell_->addChild(g);
}

void SceneGraph::updateRobot(const SceneData& d, bool visible) {
  robot_->setNodeMask(visible ? ~0u : 0u);
  bool same = d.robot.size() == robot_shapes_.size();
  for (std::size_t i = 0; same && i < d.robot.size(); ++i) same = d.robot[i].shape == robot_shapes_[i];
  if (!same) {
    robot_->removeChildren(0, robot_->getNumChildren());
    robot_xf_.clear();
    robot_shapes_.clear();
    for (const auto& solid : d.robot) {
      osg::ref_ptr<osg::Shape> sh;
      using S = SceneData::Solid::Shape;
      if (solid.shape == S::kBox) sh = new osg::Box(osg::Vec3(), solid.size.x(), solid.size.y(), solid.size.z());
      else if (solid.shape == S::kCylinder) sh = new osg::Cylinder(osg::Vec3(), solid.size.x(), solid.size.y());
      else sh = new osg::Sphere(osg::Vec3(), solid.size.x());
      osg::ref_ptr<osg::Geode> g = new osg::Geode;
      g->addDrawable(shape(sh.get(), osg::Vec4(solid.rgba.x(), solid.rgba.y(), solid.rgba.z(), solid.rgba.w())));
      osg::ref_ptr<osg::MatrixTransform> xf = new osg::MatrixTransform;
      xf->addChild(g);
      robot_->addChild(xf);
      robot_xf_.push_back(xf);
      robot_shapes_.push_back(solid.shape);
    }
  }
  for (std::size_t i = 0; i < d.robot.size(); ++i) {
    const Eigen::Matrix4d T = d.robot[i].pose.matrix();
    osg::Matrixd M;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) M(c, r) = T(r, c);  // OSG multiplies row vectors: its matrix is the transpose
    robot_xf_[i]->setMatrix(M);
  }
}

void SceneGraph::preset(Preset p, osg::Vec3d& eye, osg::Vec3d& centre, osg::Vec3d& up) {
  centre = osg::Vec3d(0.45, 0.0, 0.08);
  eye = osg::Vec3d(1.25, -0.35, 0.55);
  up = osg::Vec3d(0, 0, 1);
  if (p == kTop) {
    eye = osg::Vec3d(0.45, 0.0, 1.4);
    up = osg::Vec3d(1, 0, 0);
  } else if (p == kSide) {
    eye = osg::Vec3d(0.45, -1.1, 0.35);
  }
}

void SceneGraph::update(const SceneData& d, const std::array<bool, kLayers>& visible) {
  auto layer = [&](int l) { return visible[static_cast<std::size_t>(l)]; };
  using L = Layer;
  dynamic_->removeChildren(0, dynamic_->getNumChildren());
  updateCell(d);
  osg::ref_ptr<osg::Geode> g = new osg::Geode;
  for (const auto& p : d.points) {
    if (!layer(L::kGraph)) break;
    const float r = p.cls == 'G' ? 0.008f : 0.006f;
    g->addDrawable(smallSphere(v(p.p), r, classColour(p.cls)));
  }
  if (d.selected >= 0 && d.selected < static_cast<int>(d.points.size()) && layer(L::kGraph)) {
    // The selected point: a translucent halo around it.
    auto halo = smallSphere(v(d.points[static_cast<std::size_t>(d.selected)].p), 0.014f, {1.0f, 0.95f, 0.0f, 0.55f});
    halo->getOrCreateStateSet()->setMode(GL_BLEND, osg::StateAttribute::ON);
    halo->getOrCreateStateSet()->setRenderingHint(osg::StateSet::TRANSPARENT_BIN);
    g->addDrawable(halo);
  }
  for (const auto& t : d.truth)
    if (layer(L::kTruth)) g->addDrawable(smallSphere(v(t), 0.0025f, {0.1f, 0.7f, 0.2f, 1.0f}));
  g->addDrawable(smallSphere(v(d.tcp_R), 0.01f, {0.3f, 0.3f, 0.35f, 1.0f}));
  g->addDrawable(smallSphere(v(d.tcp_L), 0.01f, {0.3f, 0.3f, 0.35f, 1.0f}));
  if (d.has_estimate && layer(L::kEstimate)) {
    // The 3-sigma covariance ellipsoid: a unit sphere scaled by 3 sqrt(lambda) along P's eigenvectors.
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(d.covariance);
    // At least 12 mm a semi-axis, so a converged estimate stays visible at the
    // default view: a contact point's own sphere is 6 mm, and an ellipsoid
    // no larger than it was hidden inside it (it was never seen before).
    const Eigen::Vector3d s = (3.0 * es.eigenvalues().cwiseMax(1e-12).cwiseSqrt()).cwiseMax(0.012);
    osg::Matrixd M;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) M(c, r) = es.eigenvectors()(r, c) * s[c];  // OSG is row-vector: M(row=c, col=r)
    M.setTrans(v(d.estimate));
    osg::ref_ptr<osg::MatrixTransform> xf = new osg::MatrixTransform(M);
    osg::ref_ptr<osg::Geode> eg = new osg::Geode;
    auto sd = smallSphere(osg::Vec3(), 1.0f, {1.0f, 0.9f, 0.1f, 0.5f});
    sd->getOrCreateStateSet()->setMode(GL_BLEND, osg::StateAttribute::ON);
    sd->getOrCreateStateSet()->setRenderingHint(osg::StateSet::TRANSPARENT_BIN);
    sd->getOrCreateStateSet()->setMode(GL_NORMALIZE, osg::StateAttribute::ON);
    sd->setUseDisplayList(false);  // rebuilt every update: a display list would be compiled for nothing
    sd->setUseVertexBufferObjects(true);
    eg->addDrawable(sd);
    xf->addChild(eg);
    dynamic_->addChild(xf);
  }
  Lines lines;
  for (size_t k = 1; k < d.cable.size() && layer(L::kCable); ++k) lines.add(v(d.cable[k - 1]), v(d.cable[k]), {0.1f, 0.1f, 0.1f, 1.0f});
  updateRobot(d, layer(L::kRobot));
  for (int k = 1; d.robot.empty() && k < static_cast<int>(d.robot_links.size()) && layer(L::kRobot); ++k) {
    if (k == d.right_links) continue;  // no link between the two arms
    lines.add(v(d.robot_links[k - 1]), v(d.robot_links[k]), {0.45f, 0.5f, 0.6f, 1.0f});
  }
  Lines thin;
  for (const auto& e : d.edges)
    if (layer(L::kGraph)) thin.add(v(e.a), v(e.b), tensionColour(e.tension_N));
  for (const auto& p : d.points) {
    if (p.cls == 'G' || !layer(L::kFrames)) continue;
    for (int a = 0; a < 3; ++a) {
      const osg::Vec4 c = a == 0 ? osg::Vec4(1, 0, 0, 1) : a == 1 ? osg::Vec4(0, 0.7f, 0, 1) : osg::Vec4(0, 0, 1, 1);
      thin.add(v(p.p), v(p.p + 0.025 * p.R.col(a)), c);
    }
  }
  // Wrist forces, 2 cm per newton, magenta.
  if (layer(L::kForces)) {
    thin.add(v(d.tcp_R), v(d.tcp_R + 0.02 * d.force_R), {0.85f, 0.0f, 0.85f, 1.0f});
    thin.add(v(d.tcp_L), v(d.tcp_L + 0.02 * d.force_L), {0.85f, 0.0f, 0.85f, 1.0f});
  }
  g->addDrawable(lines.geometry(2.5f));
  g->addDrawable(thin.geometry(3.5f));
  // This part is rebuilt every update: no display lists (compiling one per
  // drawable per frame cost more than drawing on a software renderer).
  for (unsigned i = 0; i < g->getNumDrawables(); ++i) {
    if (auto* geom = g->getDrawable(i)->asGeometry()) {
      geom->setUseDisplayList(false);
      geom->setUseVertexBufferObjects(true);
    }
  }
  dynamic_->addChild(g);
}

}  // namespace capstan::widgets
