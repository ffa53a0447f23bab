#pragma once

#include "widgets/scene_data.h"

#include <QPointF>
#include <QRect>
#include <QSize>

#include <functional>
#include <vector>

class QPainter;

namespace capstan::widgets {

/// Where a point of {B} is drawn, in the view's logical pixels (top left
/// origin); false when it is behind the eye.
using Projector = std::function<bool(const Eigen::Vector3d& p_B, QPointF* at)>;

/// What the 3D view writes over its picture with QPainter, after the 3D
/// frame: each feature point's label (row index, class, position in mm; the
/// selected one bold), the base frame's axis names, the table grid's spacing,
/// and the legend of the class colours and of the tension scale at the top
/// left. Text is drawn by Qt, not by OSG: osgText's glyph textures stalled
/// Mesa's software renderer for seconds whenever a label changed.
/// `graph_visible` is the Graph layer's switch (the labels go with it).
/// Returns the boxes it painted, in logical pixels (the view copies only
/// these onto its GL frame).
/// `with_legend` false leaves the legend out (a view that caches it draws
/// paintSceneLegend's image instead).
std::vector<QRect> paintSceneOverlay(QPainter& painter, const SceneData& scene, const Projector& project, QSize size,
                                     bool graph_visible, bool with_legend = true);
/// The legend alone, at the top left; returns its box. The same in every
/// frame of a view where legendFits.
QRect paintSceneLegend(QPainter& painter);
/// Whether a view of `size` (logical pixels) shows the legend.
inline bool legendFits(QSize size) { return size.width() > 260 && size.height() > 200; }

/// The colour of a feature point's class in the view ('G', 'U', 'B', 'F'), RGBA 0..1.
Eigen::Vector4d classColourRgba(char cls);
/// The colour of an edge of `tension_N` on the view's scale (blue 0 to red 4 N).
Eigen::Vector4d tensionColourRgba(double tension_N);
/// The table grid's spacing [m] and the tension scale's top [N].
constexpr double kGridSpacing_m = 0.05;
constexpr double kTensionScaleTop_N = 4.0;

}  // namespace capstan::widgets
