#include "widgets/scene_overlay.h"

#include <QFont>
#include <QFontMetrics>
#include <QLinearGradient>
#include <QPainter>

#include <algorithm>
#include <cstdio>
#include <vector>

namespace capstan::widgets {

Eigen::Vector4d classColourRgba(char c) {
  switch (c) {
    case 'U': return {0.15, 0.45, 1.0, 1.0};
    case 'B': return {1.0, 0.55, 0.0, 1.0};
    case 'F': return {0.9, 0.1, 0.1, 1.0};
    default: return {0.6, 0.6, 0.6, 1.0};
  }
}

Eigen::Vector4d tensionColourRgba(double t) {
  const double a = std::clamp(t / kTensionScaleTop_N, 0.0, 1.0);
  return {a, 0.2, 1.0 - a, 1.0};
}

namespace {

QColor qcolour(const Eigen::Vector4d& c, double scale = 1.0) {
  return QColor::fromRgbF(static_cast<float>(c.x() * scale), static_cast<float>(c.y() * scale),
                          static_cast<float>(c.z() * scale), static_cast<float>(c.w()));
}

// The box a text takes with its bottom left at `at`.
QRectF textBox(const QPainter& p, const QPointF& at, const QString& text) {
  const QFontMetrics fm(p.font());
  return QRectF(at.x(), at.y() - fm.ascent(), fm.horizontalAdvance(text) + 4, fm.height());
}

// A text on a light box, its bottom left at `at`; returns the box.
QRect boxedText(QPainter& p, const QPointF& at, const QString& text, const QColor& colour) {
  const QRectF box = textBox(p, at, text).adjusted(-1, -1, 1, 1);
  p.fillRect(box, QColor(255, 255, 255, 185));
  p.setPen(colour);
  p.drawText(QPointF(at.x() + 2, at.y()), text);
  return box.toAlignedRect().adjusted(-1, -1, 1, 1);
}

QRect legend(QPainter& p) {
  struct Row { QColor colour; QString text; bool line; };
  const Row rows[] = {
      {qcolour(classColourRgba('G')), "G  gripper", false},
      {qcolour(classColourRgba('U')), "U  unilateral (peg)", false},
      {qcolour(classColourRgba('B')), "B  bilateral (hook)", false},
      {qcolour(classColourRgba('F')), "F  fixture", false},
      {QColor(255, 230, 26), "estimate, 3 sigma (min 12 mm)", false},
      {QColor(26, 178, 51), "ground truth (sim)", false},
      {QColor(217, 0, 217), "wrist pull, 20 mm/N", true},
  };
  QFont f = p.font();
  f.setPixelSize(12);
  p.setFont(f);
  int widest = 0;
  for (const auto& r : rows) widest = std::max(widest, QFontMetrics(f).horizontalAdvance(r.text));
  const int row = 17, w = std::max(178, widest + 34), h = row * 7 + 52;
  const QRect box(8, 8, w, h);
  p.fillRect(box, QColor(255, 255, 255, 205));
  p.setPen(QColor(150, 150, 150));
  p.drawRect(box);
  int y = box.top() + 6;
  for (const auto& r : rows) {
    if (r.line) p.fillRect(QRect(box.left() + 8, y + 5, 10, 3), r.colour);
    else p.fillRect(QRect(box.left() + 8, y + 1, 10, 10), r.colour);
    p.setPen(QColor(25, 25, 30));
    p.drawText(QPoint(box.left() + 24, y + 11), r.text);
    y += row;
  }
  p.drawText(QPoint(box.left() + 8, y + 11), "edge tension [N]");
  y += 16;
  QLinearGradient g(box.left() + 8, 0, box.right() - 24, 0);
  g.setColorAt(0.0, qcolour(tensionColourRgba(0.0)));
  g.setColorAt(1.0, qcolour(tensionColourRgba(kTensionScaleTop_N)));
  const QRect bar(box.left() + 8, y, w - 32, 8);
  p.fillRect(bar, g);
  f.setPixelSize(10);
  p.setFont(f);
  p.drawText(QPoint(bar.left(), y + 20), "0");
  p.drawText(QPoint(bar.center().x() - 3, y + 20), QString::number(kTensionScaleTop_N / 2, 'g', 2));
  p.drawText(QPoint(bar.right() - 8, y + 20), QString::number(kTensionScaleTop_N, 'g', 2) + "+");
  return box.adjusted(-1, -1, 2, 2);
}

}  // namespace

QRect paintSceneLegend(QPainter& p) { return legend(p); }

std::vector<QRect> paintSceneOverlay(QPainter& p, const SceneData& d, const Projector& project, QSize size,
                                     bool graph_visible, bool with_legend) {
  std::vector<QRect> painted;
  const double view_w = size.width();
  p.setRenderHint(QPainter::TextAntialiasing, true);
  QFont f = p.font();
  f.setPixelSize(13);
  p.setFont(f);
  QPointF at;
  // The base frame's axes and the grid's spacing.
  const std::pair<Eigen::Vector3d, QString> axes[] = {{{0.105, 0, 0}, "x"}, {{0, 0.105, 0}, "y"}, {{0, 0, 0.105}, "z {B}"}};
  const QColor axis_colour[] = {QColor(200, 0, 0), QColor(0, 140, 0), QColor(0, 0, 200)};
  for (int k = 0; k < 3; ++k) {
    if (project(axes[k].first, &at)) painted.push_back(boxedText(p, at, axes[k].second, axis_colour[k]));
  }
  if (project(Eigen::Vector3d(0.16, -0.49, 0.0), &at)) {
    // The grid's corner may lie beyond the view's edge: the label stays inside.
    const QString grid = QString("grid %1 mm").arg(kGridSpacing_m * 1e3, 0, 'f', 0);
    const QRectF box = textBox(p, at, grid);
    at.setX(std::clamp(at.x(), 4.0, std::max(4.0, view_w - box.width() - 4.0)));
    painted.push_back(boxedText(p, at, grid, QColor(60, 50, 40)));
  }
  // Each feature point: its table row, class and position; a label that
  // would cover one drawn before moves down a line, or up (two contacts of
  // a hook lie a slot apart).
  std::vector<QRectF> taken;
  for (std::size_t i = 0; graph_visible && i < d.points.size(); ++i) {
    const auto& q = d.points[i];
    if (!project(q.p, &at)) continue;
    const bool selected = static_cast<int>(i) == d.selected;
    QFont lf = p.font();
    lf.setBold(selected);
    lf.setPixelSize(selected ? 15 : 13);
    p.setFont(lf);
    char text[96];
    std::snprintf(text, sizeof text, "%zu %c  %.0f %.0f %.0f mm", i, q.cls, q.p.x() * 1e3, q.p.y() * 1e3, q.p.z() * 1e3);
    // Right of the point, or left of it where the view's edge would cut it.
    const double text_w = textBox(p, QPointF(), text).width();
    const double dx = at.x() + 8 + text_w > view_w ? -8 - text_w : 8;
    QPointF place = at + QPointF(dx, -8);
    const double line = QFontMetrics(p.font()).height() + 2;
    for (const double dy : {0.0, line, -line, 2 * line, -2 * line}) {
      const QRectF r = textBox(p, at + QPointF(dx, -8 + dy), text);
      bool free = true;
      for (const auto& t : taken) free = free && !t.intersects(r);
      if (free) {
        place = at + QPointF(dx, -8 + dy);
        break;
      }
    }
    taken.push_back(textBox(p, place, text));
    painted.push_back(boxedText(p, place, text, selected ? QColor(0, 0, 0) : qcolour(classColourRgba(q.cls), 0.5)));
  }
  p.setFont(f);
  if (with_legend && legendFits(size)) painted.push_back(legend(p));
  return painted;
}

}  // namespace capstan::widgets
