#include "app/run_plots.h"

#include "app/qt_env.h"

#include "widgets/time_series_plot.h"

#include <QApplication>
#include <QImage>
#include <QPainter>

#include <algorithm>
#include <cmath>
#include <memory>
#include <set>

namespace capstan::app {

void ensureOffscreenApp() {
  if (QCoreApplication::instance()) return;
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  ensureXdgRuntimeDir();
  static int argc = 1;
  static char name[] = "capstan-run";
  static char* argv[] = {name, nullptr};
  static auto* app = new QApplication(argc, argv);
  (void)app;
}

bool writeErrorPlot(const runner::RunResult& run, const std::string& path) {
  ensureOffscreenApp();
  widgets::TimeSeriesPlot plot(QString("%1 seed %2: estimation error").arg(QString::fromStdString(run.scenario)).arg(run.seed),
                               {"e_x", "e_y", "e_z"}, "mm");
  plot.resize(1000, 420);
  double t_end = 0.0;
  for (const auto& r : run.error_mm) {
    plot.add(r[0], {r[1], r[2], r[3]});
    t_end = r[0];
  }
  for (const auto& e : run.events) {
    if (engine::marksTheEstimate(e.kind)) {
      plot.addMarker(e.t_s, std::string(engine::toString(e.kind)));
    }
  }
  plot.setWindow(std::max(1.0, t_end));
  plot.refresh(true);
  return plot.savePng(QString::fromStdString(path));
}

}  // namespace capstan::app

namespace capstan::app {
namespace {

// The axes of a plot of y over x in a QImage: margins, ticks and labels.
struct Frame {
  QRectF area;
  double x0, x1, y0, y1;
  QPointF at(double x, double y) const {
    const double u = x1 > x0 ? (x - x0) / (x1 - x0) : 0.5;
    const double v = y1 > y0 ? (y - y0) / (y1 - y0) : 0.5;
    return {area.left() + u * area.width(), area.bottom() - v * area.height()};
  }
};

Frame drawFrame(QPainter& p, const QSize& size, const QString& title, const QString& x_label, const QString& y_label,
                double x0, double x1, double y0, double y1) {
  Frame f{QRectF(70, 40, size.width() - 100, size.height() - 95), x0, x1, y0, y1};
  p.fillRect(QRect(QPoint(0, 0), size), Qt::white);
  p.setPen(QPen(Qt::black, 1));
  p.drawRect(f.area);
  QFont font = p.font();
  font.setPixelSize(13);
  p.setFont(font);
  p.drawText(QRectF(0, 8, size.width(), 24), Qt::AlignCenter, title);
  p.drawText(QRectF(f.area.left(), size.height() - 30, f.area.width(), 22), Qt::AlignCenter, x_label);
  p.save();
  p.translate(18, f.area.center().y());
  p.rotate(-90);
  p.drawText(QRectF(-f.area.height() / 2, -10, f.area.height(), 22), Qt::AlignCenter, y_label);
  p.restore();
  for (int k = 0; k <= 4; ++k) {
    const double x = x0 + (x1 - x0) * k / 4.0, y = y0 + (y1 - y0) * k / 4.0;
    const QPointF px = f.at(x, y0), py = f.at(x0, y);
    p.setPen(QPen(QColor(225, 225, 225), 1));
    p.drawLine(QPointF(px.x(), f.area.top()), QPointF(px.x(), f.area.bottom()));
    p.drawLine(QPointF(f.area.left(), py.y()), QPointF(f.area.right(), py.y()));
    p.setPen(QPen(Qt::black, 1));
    p.drawText(QRectF(px.x() - 40, f.area.bottom() + 4, 80, 18), Qt::AlignCenter, QString::number(x, 'g', 3));
    p.drawText(QRectF(0, py.y() - 9, f.area.left() - 6, 18), Qt::AlignRight | Qt::AlignVCenter, QString::number(y, 'g', 3));
  }
  return f;
}

QColor classColour(const std::string& cls) {
  if (cls == "U") return QColor(31, 119, 180);
  if (cls == "B") return QColor(255, 127, 14);
  if (cls == "F") return QColor(214, 39, 40);  // the console's F red
  return Qt::gray;
}

}  // namespace

std::vector<std::string> writeCampaignPlots(const std::vector<eval::RunRecord>& runs, const std::string& out_dir) {
  ensureOffscreenApp();
  std::set<std::string> keys;
  for (const auto& r : runs) {
    for (const auto& kv : r.drawn) keys.insert(kv.first);
  }
  std::vector<std::string> written;
  const QSize size(760, 420);
  for (const auto& key : keys) {
    std::vector<std::pair<double, const eval::RunRecord*>> xs;
    for (const auto& r : runs) {
      if (const auto it = r.drawn.find(key); it != r.drawn.end()) xs.emplace_back(it->second, &r);
    }
    if (xs.empty()) continue;
    std::sort(xs.begin(), xs.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    const double lo = xs.front().first, hi = xs.back().first;
    const double pad = hi > lo ? 0.05 * (hi - lo) : std::max(1e-9, 0.05 * std::abs(lo)) + 1e-9;
    {  // success in quartile bins, with the Wilson interval
      QImage img(size, QImage::Format_RGB32);
      QPainter p(&img);
      p.setRenderHint(QPainter::Antialiasing);
      const Frame f = drawFrame(p, size, QString("success against %1 (%2 runs)").arg(QString::fromStdString(key)).arg(xs.size()),
                                QString::fromStdString(key), "success rate [%] (95 % Wilson)", lo - pad, hi + pad, 0.0, 100.0);
      for (int b = 0; b < 4; ++b) {
        const std::size_t a = xs.size() * b / 4, e = xs.size() * (b + 1) / 4;
        if (e <= a) continue;
        int ok = 0;
        for (std::size_t i = a; i < e; ++i) ok += xs[i].second->success ? 1 : 0;
        const int n = static_cast<int>(e - a);
        const auto ci = eval::wilson95(ok, n);
        const double x_from = xs[a].first, x_to = xs[e - 1].first;
        const QPointF top_left = f.at(x_from, 100.0 * ok / n), bottom_right = f.at(x_to, 0.0);
        QRectF bar(top_left, bottom_right);
        if (bar.width() < 6) bar.adjust(-3, 0, 3, 0);
        p.fillRect(bar, QColor(31, 119, 180, 140));
        const double xm = 0.5 * (x_from + x_to);
        p.setPen(QPen(Qt::black, 1.5));
        p.drawLine(f.at(xm, 100.0 * ci[0]), f.at(xm, 100.0 * ci[1]));
        p.drawText(QRectF(f.at(xm, 100.0 * ci[1]) - QPointF(40, 18), QSizeF(80, 16)), Qt::AlignCenter,
                   QString("%1/%2").arg(ok).arg(n));
      }
      p.end();
      const std::string file = out_dir + "/success_vs_" + key + ".png";
      if (img.save(QString::fromStdString(file))) written.push_back(file);
    }
    {  // each matched contact's |error| against the surface
      double e_max = 1.0;
      for (const auto& [x, r] : xs) {
        for (const auto& el : r->elements) {
          if (!el.matched || el.error_surface_mm[0] < 0) continue;
          e_max = std::max(e_max, std::hypot(el.error_surface_mm[0], el.error_surface_mm[1], el.error_surface_mm[2]));
        }
      }
      QImage img(size, QImage::Format_RGB32);
      QPainter p(&img);
      p.setRenderHint(QPainter::Antialiasing);
      const Frame f = drawFrame(p, size, QString("matched contacts' error against %1").arg(QString::fromStdString(key)),
                                QString::fromStdString(key), "|error| against the contacted surface [mm]", lo - pad, hi + pad, 0.0,
                                1.05 * e_max);
      for (const auto& [x, r] : xs) {
        for (const auto& el : r->elements) {
          if (!el.matched || el.error_surface_mm[0] < 0) continue;
          const double e = std::hypot(el.error_surface_mm[0], el.error_surface_mm[1], el.error_surface_mm[2]);
          const QColor c = classColour(el.true_class);
          p.setPen(QPen(c, 1.5));
          p.setBrush(r->success ? QBrush(c) : Qt::NoBrush);
          p.drawEllipse(f.at(x, e), 3.5, 3.5);
        }
      }
      int row = 0;  // the legend
      for (const char* cls : {"U", "B", "F"}) {
        const QPointF at(f.area.right() - 150, f.area.top() + 14 + 18 * row++);
        p.setPen(QPen(classColour(cls), 1.5));
        p.setBrush(classColour(cls));
        p.drawEllipse(at, 4, 4);
        p.setPen(Qt::black);
        p.drawText(at + QPointF(10, 5), QString("class %1").arg(cls));
      }
      const QPointF at(f.area.right() - 150, f.area.top() + 14 + 18 * row);
      p.setPen(QPen(Qt::gray, 1.5));
      p.setBrush(Qt::NoBrush);
      p.drawEllipse(at, 4, 4);
      p.setPen(Qt::black);
      p.drawText(at + QPointF(10, 5), "hollow: the run failed");
      p.end();
      const std::string file = out_dir + "/error_vs_" + key + ".png";
      if (img.save(QString::fromStdString(file))) written.push_back(file);
    }
  }
  return written;
}

}  // namespace capstan::app
