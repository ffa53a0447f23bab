#pragma once

#include "sim/pipeline_run.h"

#include <string>

namespace capstan::app {

/// Writes the run's estimation error per axis over time, with the events
/// marked (the paper's Figs. 7 and 8), as a PNG at `path`, drawn by the
/// console's TimeSeriesPlot without a display (Qt's offscreen platform).
/// Returns false when the plot could not be written.
bool writeErrorPlot(const runner::RunResult& run, const std::string& path);

}  // namespace capstan::app
