#include "widgets/time_series_plot.h"

#include <QChart>
#include <QGraphicsSimpleTextItem>
#include <QToolTip>
#include <QChartView>
#include <QLineSeries>
#include <QValueAxis>
#include <QContextMenuEvent>
#include <QFile>
#include <QFileDialog>
#include <QMenu>
#include <QTextStream>
#include <QVBoxLayout>
#include <QWheelEvent>
#include <QMouseEvent>
#include <QHBoxLayout>
#include <QLabel>
#include <QPixmap>
#include <QSignalBlocker>
#include <QToolButton>

#include <cctype>

#include <algorithm>
#include <cmath>
#include <limits>

namespace capstan::widgets {

QColor quantityColour(const std::string& name, std::size_t k) {
  // x red, y green, z blue, as the 3D view's axes; a torque (Tx), the left
  // wrist's (L fx) and a truth (x true) in shades of the same hue.
  std::string n = name;
  bool truth = false, left = false, torque = false;
  if (n.size() > 5 && n.compare(n.size() - 5, 5, " true") == 0) {
    truth = true;
    n.resize(n.size() - 5);
  }
  if (n.rfind("L ", 0) == 0) left = true;
  if (n.rfind("R ", 0) == 0 || left) n = n.substr(2);
  if (n.size() == 2 && n[0] == 'T') torque = true;
  const char axis = n.empty() ? '\0' : static_cast<char>(std::tolower(static_cast<unsigned char>(n.back())));
  const bool is_axis = (n.size() == 1 || ((n[0] == 'F' || n[0] == 'f' || n[0] == 'T') && n.size() == 2)) &&
                       (axis == 'x' || axis == 'y' || axis == 'z');
  if (is_axis) {
    QColor c = axis == 'x' ? QColor(0xd6, 0x27, 0x28) : axis == 'y' ? QColor(0x2c, 0xa0, 0x2c) : QColor(0x1f, 0x77, 0xb4);
    if (torque || truth) c = c.lighter(160);
    if (left) c = c.darker(160);
    return c;
  }
  static const QColor kPalette[] = {QColor(0x20, 0x9f, 0xdf), QColor(0x99, 0xca, 0x53), QColor(0xf6, 0xa6, 0x25),
                                    QColor(0x6d, 0x5f, 0xd5), QColor(0xbf, 0x59, 0x3e), QColor(0x2a, 0x9d, 0x8f),
                                    QColor(0x8c, 0x56, 0x4b), QColor(0x44, 0x44, 0x44)};
  return kPalette[k % std::size(kPalette)];
}

TimeSeriesPlot::TimeSeriesPlot(const QString& title, const std::vector<std::string>& names, const QString& unit,
                               QWidget* parent)
    : QWidget(parent), gap_runs_(names.size()), visible_(names.size(), true), y_(names.size()), names_(names) {
  chart_ = new QChart;
  chart_->setTitle(title);
  // The legend is a row of the widget's own above the chart (a chart's
  // legend at the side took a third of the width; at the top it showed
  // nothing once the entries were wider than the plot): the curves get the
  // panel's whole width.
  chart_->legend()->hide();
  unit_ = unit;
  chart_->setMargins(QMargins(2, 2, 2, 2));
  ax_ = new QValueAxis;
  ax_->setTitleText("t [s]");
  ay_ = new QValueAxis;
  ay_->setTitleText(unit);
  chart_->addAxis(ax_, Qt::AlignBottom);
  chart_->addAxis(ay_, Qt::AlignLeft);
  for (const auto& n : names) {
    auto* s = new QLineSeries;
    s->setName(QString::fromStdString(n));
    chart_->addSeries(s);  // the theme sets the pen here; the colour is ours
    QPen pen = s->pen();
    pen.setColor(quantityColour(n, series_.size()));
    s->setPen(pen);
    s->attachAxis(ax_);
    s->attachAxis(ay_);
    series_.push_back(s);
  }
  // The legend: one checkable entry per series (click: show or hide it),
  // then the event markers' colours, wrapped.
  auto* legend = new QWidget;
  auto* row = new QHBoxLayout(legend);
  row->setContentsMargins(4, 0, 4, 0);
  row->setSpacing(2);
  for (std::size_t k = 0; k < series_.size(); ++k) {
    auto* b = new QToolButton;
    b->setCheckable(true);
    b->setChecked(true);
    b->setAutoRaise(true);
    b->setToolButtonStyle(Qt::ToolButtonTextBesideIcon);
    b->setObjectName(QString("legend_%1").arg(k));
    b->setText(series_[k]->name());
    b->setToolTip("show or hide " + series_[k]->name());
    QPixmap swatch(14, 4);
    swatch.fill(series_[k]->pen().color());
    b->setIcon(QIcon(swatch));
    b->setIconSize(QSize(14, 4));
    connect(b, &QToolButton::toggled, this, [this, k](bool on) {
      if (visible_[k] != on) setSeriesVisible(k, on);
    });
    row->addWidget(b);
    legend_buttons_.push_back(b);
  }
  row->addStretch(1);
  markers_label_ = new QLabel;
  markers_label_->setWordWrap(true);
  markers_label_->setContentsMargins(6, 0, 4, 0);
  markers_label_->setVisible(false);
  view_ = new QChartView(chart_);
  view_->setRenderHint(QPainter::Antialiasing, false);
  view_->viewport()->installEventFilter(this);
  view_->viewport()->setMouseTracking(true);  // the value under the cursor
  auto* l = new QVBoxLayout(this);
  l->setContentsMargins(0, 0, 0, 0);
  l->setSpacing(0);
  l->addWidget(legend);
  l->addWidget(markers_label_);
  l->addWidget(view_, 1);
  setMinimumHeight(140);
}

void TimeSeriesPlot::add(double t, const std::vector<double>& values) {
  if (values.size() != y_.size()) return;
  t_.push_back(t);
  for (size_t k = 0; k < values.size(); ++k) y_[k].push_back(values[k]);
  while (t_.size() > kMaxSamples) {
    t_.pop_front();
    for (auto& y : y_) y.pop_front();
  }
}

namespace {
// Marker colours by kind, in the order kinds first appear.
QColor markerColour(int kind) {
  static const QColor kColours[] = {QColor(120, 120, 120), QColor(0x2e, 0x8b, 0x57), QColor(0x8e, 0x44, 0xad),
                                    QColor(0xc0, 0x39, 0x2b), QColor(0xd3, 0x84, 0x00), QColor(0x1f, 0x5f, 0xbf),
                                    QColor(40, 40, 40),       QColor(0x17, 0xa5, 0x9a)};
  return kind < 0 ? QColor(150, 150, 150) : kColours[static_cast<std::size_t>(kind) % std::size(kColours)];
}
}  // namespace

void TimeSeriesPlot::addMarker(double t, const std::string& kind) {
  int k = -1;
  if (!kind.empty()) {
    const auto it = std::find(marker_kinds_.begin(), marker_kinds_.end(), kind);
    k = static_cast<int>(it - marker_kinds_.begin());
    if (it == marker_kinds_.end()) {
      marker_kinds_.push_back(kind);
      QString text = "<small>events: ";
      for (std::size_t i = 0; i < marker_kinds_.size(); ++i) {
        text += QString("<span style='color:%1'>&#9646;</span>&nbsp;%2 &nbsp;")
                    .arg(markerColour(static_cast<int>(i)).name(), QString::fromStdString(marker_kinds_[i]));
      }
      markers_label_->setText(text + "</small>");
      markers_label_->setVisible(true);
    }
  }
  marker_t_.emplace_back(t, k);
}

void TimeSeriesPlot::setSeriesVisible(std::size_t k, bool visible) {
  if (k >= series_.size()) return;
  visible_[k] = visible;
  series_[k]->setVisible(visible);
  for (auto* r : gap_runs_[k]) r->setVisible(visible);
  if (k < legend_buttons_.size() && legend_buttons_[k]->isChecked() != visible) {
    const QSignalBlocker block(legend_buttons_[k]);
    legend_buttons_[k]->setChecked(visible);
  }
  refresh(true);
}

void TimeSeriesPlot::fillSeries(long first, long stride, double& lo, double& hi) {
  const long n = static_cast<long>(t_.size()) - first;
  for (size_t k = 0; k < series_.size(); ++k) {
    // Split at non-finite samples: each run is drawn on its own.
    std::vector<QList<QPointF>> runs(1);
    runs[0].reserve(static_cast<int>(n / stride + 1));
    for (long i = first; visible_[k] && i < static_cast<long>(t_.size()); i += stride) {
      const double y = y_[k][i];
      if (!std::isfinite(y)) {
        if (!runs.back().isEmpty()) runs.emplace_back();
        continue;
      }
      runs.back().append(QPointF(t_[i], y));
      lo = std::min(lo, y);
      hi = std::max(hi, y);
    }
    if (runs.size() > 1 && runs.back().isEmpty()) runs.pop_back();
    series_[k]->replace(runs[0]);
    auto& extra = gap_runs_[k];
    while (extra.size() + 1 < runs.size()) {
      QLineSeries* run = addLine(series_[k]->pen().color(), Qt::SolidLine);
      run->setPen(series_[k]->pen());
      run->setVisible(visible_[k]);
      extra.push_back(run);
    }
    for (size_t r = 0; r < extra.size(); ++r) extra[r]->replace(r + 1 < runs.size() ? runs[r + 1] : QList<QPointF>());
  }
}

std::pair<double, double> TimeSeriesPlot::timeRange() const { return {ax_->min(), ax_->max()}; }

void TimeSeriesPlot::setPaused(bool paused) {
  paused_ = paused;
  view_->setRubberBand(paused ? QChartView::HorizontalRubberBand : QChartView::NoRubberBand);
  if (paused && !t_.empty()) {
    // Everything the buffer holds, so the paused plot can be scrolled back
    // and zoomed; the axes stay where they were.
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    fillSeries(0, std::max(1L, static_cast<long>(t_.size()) / kPausedPoints), lo, hi);
  } else if (!paused) {
    refresh();
  }
}

QString TimeSeriesPlot::valuesAt(double t_s) const {
  if (t_.empty()) return {};
  auto it = std::lower_bound(t_.begin(), t_.end(), t_s);
  if (it == t_.end()) --it;
  if (it != t_.begin() && std::abs(*std::prev(it) - t_s) < std::abs(*it - t_s)) --it;
  const auto i = static_cast<std::size_t>(it - t_.begin());
  QString text = QString("t %1 s").arg(t_[i], 0, 'f', 2);
  for (std::size_t k = 0; k < series_.size(); ++k) {
    if (!visible_[k] || !std::isfinite(y_[k][i])) continue;
    text += QString("\n%1  %2 %3").arg(series_[k]->name()).arg(y_[k][i], 0, 'g', 4).arg(unit_);
  }
  return text;
}

bool TimeSeriesPlot::eventFilter(QObject* watched, QEvent* event) {
  if (watched == view_->viewport() && event->type() == QEvent::MouseMove) {
    // The values of the visible series at the sample under the cursor.
    auto* m = static_cast<QMouseEvent*>(event);
    const QPointF at = m->position();
    if (chart_->plotArea().contains(at)) {
      hover_text_ = valuesAt(chart_->mapToValue(at).x());
      QToolTip::showText(m->globalPosition().toPoint(), hover_text_, view_);
    } else {
      QToolTip::hideText();
    }
  }
  if (watched != view_->viewport() || !paused_) return QWidget::eventFilter(watched, event);
  if (event->type() == QEvent::Wheel) {
    // Paused: the wheel zooms the time axis about the cursor, with Shift it scrolls.
    auto* w = static_cast<QWheelEvent*>(event);
    const double steps = w->angleDelta().y() / 120.0;
    const double x0 = ax_->min(), x1 = ax_->max(), span = x1 - x0;
    if (w->modifiers() & Qt::ShiftModifier) {
      const double dx = -0.15 * span * steps;
      ax_->setRange(x0 + dx, x1 + dx);
    } else {
      const double at = chart_->mapToValue(w->position()).x();
      const double f = std::pow(0.8, steps);
      ax_->setRange(at - (at - x0) * f, at + (x1 - at) * f);
    }
    return true;
  }
  if (event->type() == QEvent::MouseButtonDblClick) {
    // Back to the window that was live when paused.
    if (!t_.empty()) ax_->setRange(std::max(0.0, t_.back() - window_s_), t_.back());
    return true;
  }
  return QWidget::eventFilter(watched, event);
}

void TimeSeriesPlot::refresh(bool even_hidden) {
  if (paused_ || t_.empty() || (!even_hidden && !isVisible())) return;
  const double t1 = std::max(t_.back(), now_s_), t0 = t1 - window_s_;
  const auto first = std::lower_bound(t_.begin(), t_.end(), t0) - t_.begin();
  const long n = static_cast<long>(t_.size()) - first;
  const long pixels = std::max(100, view_->width());
  const long stride = std::max(1L, n / pixels);  // decimate to the pixel width
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  fillSeries(first, stride, lo, hi);
  if (reference_) {
    lo = std::min(lo, reference_value_);
    hi = std::max(hi, reference_value_);
  }
  if (!std::isfinite(lo)) lo = -1, hi = 1;
  if (hi - lo < 1e-6) hi = lo + 1e-6;
  const double pad = 0.05 * (hi - lo);
  // Axis changes relayout the chart: move the y range only when the data
  // leaves it or shrinks to less than half of it.
  const double y0 = ay_->min(), y1 = ay_->max();
  const bool inside = lo - pad >= y0 && hi + pad <= y1 && (hi - lo) > 0.5 * (y1 - y0);
  ax_->setRange(std::max(0.0, t0), std::max(t1, t0 + window_s_));
  // Ticks on round seconds that move with the window: 2 s in 10, 5 in 30, 10 in 60.
  const double tick_s = window_s_ <= 10.0 ? 2.0 : window_s_ <= 30.0 ? 5.0 : 10.0;
  if (ax_->tickType() != QValueAxis::TicksDynamic || ax_->tickInterval() != tick_s) {
    ax_->setTickType(QValueAxis::TicksDynamic);
    ax_->setTickAnchor(0.0);
    ax_->setTickInterval(tick_s);
    ax_->setLabelFormat("%.0f");
  }
  if (reference_) reference_->replace({QPointF(std::max(0.0, t0), reference_value_), QPointF(t1, reference_value_)});
  if (!inside) {
    ay_->setRange(lo - 2.0 * pad, hi + 2.0 * pad);
    ay_->applyNiceNumbers();  // round ticks (1, 2 or 5 times a power of ten)
  }
  // Event markers in the window: a pool of dashed lines, reused (removing
  // series every refresh upsets the chart's legend layout).
  std::size_t used = 0;
  for (const auto& [tm, kind] : marker_t_) {
    if (tm < t0 || tm > t1) continue;
    if (used == markers_.size()) {
      QLineSeries* m = addLine(QColor(150, 150, 150), Qt::SolidLine);  // solid: dashed lines cost the software renderer about 4 frames/s
      markers_.push_back(m);
    }
    QLineSeries* m = markers_[used++];
    if (m->pen().color() != markerColour(kind)) {
      QPen pen = m->pen();
      pen.setColor(markerColour(kind));
      m->setPen(pen);
    }
    m->replace({QPointF(tm, lo - pad), QPointF(tm, hi + pad)});
  }
  for (std::size_t i = used; i < markers_.size(); ++i) markers_[i]->clear();
  placeReferenceLabel();
}

void TimeSeriesPlot::placeReferenceLabel() {
  if (!reference_label_) return;
  // Just above the line, at the plot's left edge.
  const QPointF at = chart_->mapToPosition(QPointF(ax_->min(), reference_value_), reference_);
  reference_label_->setPos(at.x() + 4.0, at.y() - reference_label_->boundingRect().height() - 1.0);
}

QStringList TimeSeriesPlot::legendEntries() const {
  QStringList out;
  for (const auto* b : legend_buttons_) out << b->text();
  for (const auto& k : marker_kinds_) out << QString::fromStdString(k);
  return out;
}

QColor TimeSeriesPlot::seriesColour(std::size_t k) const { return k < series_.size() ? series_[k]->pen().color() : QColor(); }

void TimeSeriesPlot::setSeriesName(std::size_t k, const QString& name) {
  if (k >= series_.size() || series_[k]->name() == name) return;
  series_[k]->setName(name);
  names_[k] = name.toStdString();
  if (k < legend_buttons_.size()) legend_buttons_[k]->setText(name);
}

QLineSeries* TimeSeriesPlot::addLine(const QColor& colour, Qt::PenStyle style) {
  auto* line = new QLineSeries;
  QPen pen(colour);
  pen.setStyle(style);
  line->setPen(pen);
  chart_->addSeries(line);
  line->attachAxis(ax_);
  line->attachAxis(ay_);
  return line;
}

bool TimeSeriesPlot::savePng(const QString& path) { return view_->grab().save(path, "PNG"); }

bool TimeSeriesPlot::saveCsv(const QString& path) const {
  QFile f(path);
  if (!f.open(QIODevice::WriteOnly | QIODevice::Text)) return false;
  QTextStream out(&f);
  out << "t_s";
  for (const auto& n : names_) out << "," << QString::fromStdString(n);
  out << "\n";
  const double t1 = t_.empty() ? 0.0 : t_.back(), t0 = t1 - window_s_;
  for (size_t i = 0; i < t_.size(); ++i) {
    if (t_[i] < t0) continue;
    out << QString::number(t_[i], 'g', 10);
    for (const auto& y : y_) out << "," << QString::number(y[i], 'g', 10);
    out << "\n";
  }
  return true;
}

void TimeSeriesPlot::setReference(const QString& name, double value) {
  reference_value_ = value;
  if (!reference_) {
    reference_ = addLine(QColor(200, 0, 0), Qt::DashDotLine);
    reference_->setName(name);
    reference_label_ = new QGraphicsSimpleTextItem(chart_);
    reference_label_->setBrush(QColor(200, 0, 0));
    reference_label_->setZValue(10);
  }
  reference_label_->setText(name);
}

void TimeSeriesPlot::contextMenuEvent(QContextMenuEvent* e) {
  QMenu menu(this);
  QAction* csv = menu.addAction("Export the visible range as CSV...");
  QAction* png = menu.addAction("Export the plot as PNG...");
  QAction* chosen = menu.exec(e->globalPos());
  if (chosen == csv) {
    const QString path = QFileDialog::getSaveFileName(this, "CSV", "plot.csv", "CSV (*.csv)");
    if (!path.isEmpty()) saveCsv(path);
  } else if (chosen == png) {
    const QString path = QFileDialog::getSaveFileName(this, "PNG", "plot.png", "PNG (*.png)");
    if (!path.isEmpty()) savePng(path);
  }
}

}  // namespace capstan::widgets

namespace capstan::widgets {

void TimeSeriesPlot::clear() {
  t_.clear();
  for (auto& runs : gap_runs_)
    for (auto* r : runs) r->clear();
  for (auto& y : y_) y.clear();
  marker_t_.clear();
  for (auto* m : markers_) m->clear();
  refresh(true);
}

}  // namespace capstan::widgets
