#pragma once

#include "sim/scenario.h"
#include "widgets/scene_data.h"

namespace capstan::app {

/// The static part of the 3D scene from a scenario: pegs and hook posts as
/// cylinders, fixtures as blocks (the same layout as the simulated cell).
/// Here, not in ui/: the console draws what it is given and links no sim.
widgets::SceneData cellScene(const sim::Scenario& scenario);

}  // namespace capstan::app
