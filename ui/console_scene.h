#pragma once

#include "engine/control/robot_model.h"
#include "ui/console_bridge.h"
#include "widgets/scene_data.h"

namespace capstan::ui {

/// What the 3D view draws of one console state: the cell, the cable and the
/// ground truth (sim), both arms from the measured joints, the wrist forces,
/// the graph's points and edges, the active estimate with its covariance.
widgets::SceneData sceneOf(const ConsoleState& s, const engine::RobotModel& robot, const widgets::SceneData& cell);

}  // namespace capstan::ui
