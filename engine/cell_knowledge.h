#pragma once

#include "engine/engine.h"

namespace capstan::engine {

/// What the operator of a cell knows of it, and all the engine may know
/// (DESIGN.md "World and knowledge are apart"): the cable as measured from
/// the grasps and as its data sheet gives it, a friction guess, the wrists'
/// tool calibration and the safety limits. A real cell reads it from its
/// hardware YAML (`cable:` and the calibration file); in simulation
/// sim::operatorKnowledge draws it from the scenario with the errors the
/// scenario's `knowledge:` section states.
struct CellKnowledge {
  double between_grippers_m = 0.30;     ///< DLO length between the grasps, measured [m].
  double hanging_right_m = 0.0;         ///< DLO beyond the right grasp, away from the left, measured [m].
  double hanging_left_m = 0.0;          ///< beyond the left grasp [m].
  double diameter_m = 0.006;            ///< the cable's diameter [m].
  double mass_per_length_kg_per_m = 0.02;  ///< nominal (data sheet) [kg/m].
  double bending_stiffness_Nm2 = 2e-5;  ///< nominal EI (data sheet) [N m^2].
  double axial_stiffness_N = 0.0;       ///< nominal EA [N]; 0: taken as inextensible.
  double friction_mu = 0.1;             ///< a guess [-].
  ToolParams tool_right;                ///< right wrist calibration.
  ToolParams tool_left;                 ///< left wrist calibration.
  SafetyLimits safety;                  ///< tension, workspace limits.
};

/// The engine's configuration from what the operator knows and the params:
/// the params' model section takes the cable's nominal mass per length,
/// EI and friction guess.
EngineConfig engineConfig(const CellKnowledge& knowledge, const Params& params);

}  // namespace capstan::engine
