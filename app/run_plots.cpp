#include "app/run_plots.h"

#include "app/qt_env.h"

#include "widgets/time_series_plot.h"

#include <QApplication>

#include <cmath>
#include <memory>

namespace capstan::app {
namespace {

// One QApplication for the process, on the offscreen platform unless one
// exists already (Qt Charts render there; PLATFORM.md).
void ensureApp() {
  if (QCoreApplication::instance()) return;
  if (qEnvironmentVariableIsEmpty("QT_QPA_PLATFORM")) qputenv("QT_QPA_PLATFORM", "offscreen");
  ensureXdgRuntimeDir();
  static int argc = 1;
  static char name[] = "capstan-run";
  static char* argv[] = {name, nullptr};
  static auto* app = new QApplication(argc, argv);
  (void)app;
}

}  // namespace

bool writeErrorPlot(const runner::RunResult& run, const std::string& path) {
  ensureApp();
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
