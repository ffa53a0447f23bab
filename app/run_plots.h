#pragma once

#include "eval/campaign.h"
#include "sim/pipeline_run.h"

#include <string>
#include <vector>

namespace capstan::app {

/// One QApplication for the process, on Qt's offscreen platform unless one
/// exists already or QT_QPA_PLATFORM names another (PLATFORM.md). Qt Charts
/// and the screenshots' QPainter overlay (labels, legend: fonts) need it.
void ensureOffscreenApp();

/// Writes the run's estimation error per axis over time, with the events
/// marked (the paper's Figs. 7 and 8), as a PNG at `path`, drawn by the
/// console's TimeSeriesPlot without a display (Qt's offscreen platform).
/// Returns false when the plot could not be written.
bool writeErrorPlot(const runner::RunResult& run, const std::string& path);

/// The campaign report's plots, one pair per drawn parameter, into out_dir:
/// `success_vs_<parameter>.png` (the success rate in quartile bins of the
/// runs that drew it, with its 95 % Wilson interval, as the report's table)
/// and `error_vs_<parameter>.png` (each matched contact's error against the
/// contacted surface, |e| in mm, over the parameter, coloured by class;
/// failed runs' contacts hollow). Returns the files written.
std::vector<std::string> writeCampaignPlots(const std::vector<eval::RunRecord>& runs, const std::string& out_dir);

}  // namespace capstan::app
