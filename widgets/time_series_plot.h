#pragma once

#include <QColor>
#include <QWidget>

#include <deque>
#include <string>
#include <utility>
#include <vector>

QT_BEGIN_NAMESPACE
class QChart;
class QGraphicsSimpleTextItem;
class QLabel;
class QToolButton;
class QChartView;
class QLineSeries;
class QValueAxis;
QT_END_NAMESPACE

namespace capstan::widgets {

/// The colour of a series by the quantity its name says: x red, y green, z
/// blue (as the 3D view's axes) for "x", "Fx", "R fx"; torques ("Tx") and
/// truths ("x true") lighter, the left wrist's ("L fx") darker; other names
/// take the k-th colour of a palette. So one quantity has one colour in
/// every plot.
QColor quantityColour(const std::string& name, std::size_t k);

/// A time-series plot (Qt Charts) with its own ring buffer: add samples at
/// any rate, refresh() redraws the visible window (moving, `window_s` wide),
/// decimated to the widget's pixel width. Event markers are vertical lines.
class TimeSeriesPlot : public QWidget {
  Q_OBJECT
 public:
  TimeSeriesPlot(const QString& title, const std::vector<std::string>& names, const QString& unit,
                 QWidget* parent = nullptr);
  /// One sample of every series at time t [s] (values.size() == names).
  void add(double t_s, const std::vector<double>& values);
  /// An event marker at t_s. Markers of one `kind` share a colour and one
  /// legend entry named by it ("" : grey, no legend entry).
  void addMarker(double t_s, const std::string& kind = {});
  /// Shows or hides series k (also by clicking its legend entry); a hidden
  /// series keeps its samples and leaves the y range alone.
  void setSeriesVisible(std::size_t k, bool visible);
  bool seriesVisible(std::size_t k) const { return k < visible_.size() && visible_[k]; }
  /// The time axis' range now [s].
  std::pair<double, double> timeRange() const;
  /// Drops every sample and marker (a replay that seeks starts the plot over).
  void clear();
  void setWindow(double window_s) { window_s_ = window_s; }
  /// The shared time [s]: the window ends there even when this plot's own
  /// data stopped earlier (an estimate that ended), so every plot shows the
  /// same span.
  void setNow(double t_s) { now_s_ = t_s; }
  /// Paused: the plot stops following the data and shows the whole buffer
  /// (2 minutes): the wheel zooms the time axis about the cursor, Shift +
  /// wheel scrolls back and forth, a dragged band zooms to it, a double click
  /// returns to the window; unpaused it follows the live window again.
  void setPaused(bool paused);
  /// Redraws the visible window (call on a GUI timer); a hidden plot skips
  /// the work unless even_hidden (for drawing into a file).
  void refresh(bool even_hidden = false);
  /// Writes the plot as a PNG file; false on failure.
  bool savePng(const QString& path);
  /// Writes the samples in the visible window as CSV (t_s first, a column
  /// per series); false on failure.
  bool saveCsv(const QString& path) const;
  /// A constant reference line (e.g. a threshold), drawn dashed and
  /// labelled with `name` on the plot.
  void setReference(const QString& name, double value);
  /// Renames series k (its legend entry and CSV column).
  void setSeriesName(std::size_t k, const QString& name);
  QString seriesName(std::size_t k) const { return k < names_.size() ? QString::fromStdString(names_[k]) : QString(); }
  /// The colour series k is drawn in.
  QColor seriesColour(std::size_t k) const;
  /// The visible series' values at the sample nearest t_s, one per line
  /// with the unit ("t 24.30 s\nFx  0.05 N, N m ..."): the hover tooltip.
  QString valuesAt(double t_s) const;
  /// The tooltip the cursor last showed ("" none).
  QString hoverText() const { return hover_text_; }
  /// The legend's text now: every series' name, then the markers' kinds.
  QStringList legendEntries() const;

 protected:
  void contextMenuEvent(QContextMenuEvent* e) override;
  bool eventFilter(QObject* watched, QEvent* event) override;
  size_t samples() const { return t_.size(); }

 private:
  /// Fills every series from sample `first` on, every `stride`-th, split at
  /// gaps; widens [lo, hi] to the values drawn.
  void fillSeries(long first, long stride, double& lo, double& hi);
  /// A line series on the plot's axes, for markers and references.
  QLineSeries* addLine(const QColor& colour, Qt::PenStyle style);

  QChart* chart_ = nullptr;
  QChartView* view_ = nullptr;
  std::vector<QLineSeries*> series_;
  /// Per curve, the runs after the first when the data has gaps (NaN: nothing
  /// estimated): drawn apart, with the curve's pen, not joined across the gap.
  std::vector<std::vector<QLineSeries*>> gap_runs_;
  std::vector<QLineSeries*> markers_;
  std::vector<bool> visible_;
  QValueAxis* ax_ = nullptr;
  QValueAxis* ay_ = nullptr;
  std::deque<double> t_;
  std::vector<std::deque<double>> y_;
  std::deque<std::pair<double, int>> marker_t_;  // time, index into marker_kinds_ (-1: none)
  std::vector<std::string> marker_kinds_;
  std::vector<std::string> names_;
  QLineSeries* reference_ = nullptr;
  QGraphicsSimpleTextItem* reference_label_ = nullptr;  // the reference's name on the plot
  void placeReferenceLabel();
  QString unit_;
  std::vector<QToolButton*> legend_buttons_;  // one per series: its name and colour; checked while shown
  QLabel* markers_label_ = nullptr;           // the event markers' colours by kind

  QString hover_text_;
  double reference_value_ = 0.0;
  double now_s_ = -1.0;
  double window_s_ = 30.0;
  bool paused_ = false;
  static constexpr size_t kMaxSamples = 250 * 120;  // 2 minutes at 250 Hz
  static constexpr long kPausedPoints = 4000;       // per series, when paused
};

}  // namespace capstan::widgets
