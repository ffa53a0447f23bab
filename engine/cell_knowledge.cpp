#include "engine/cell_knowledge.h"

namespace capstan::engine {

EngineConfig engineConfig(const CellKnowledge& k, const Params& params) {
  EngineConfig c;
  c.params = params;
  c.params.model.mass_per_length_kg_per_m = k.mass_per_length_kg_per_m;
  // A params file with EI 0 asks for the paper's straight spans (an
  // ablation); otherwise the lines move by the cable's nominal EI.
  if (params.model.bending_stiffness_Nm2 > 0.0) c.params.model.bending_stiffness_Nm2 = k.bending_stiffness_Nm2;
  c.params.model.friction_mu = k.friction_mu;
  c.tool_right = k.tool_right;
  c.tool_left = k.tool_left;
  c.safety = k.safety;
  c.dlo_between_grippers_m = k.between_grippers_m;
  c.dlo_axial_stiffness_N = k.axial_stiffness_N;
  c.dlo_diameter_m = k.diameter_m;
  c.hanging_right_m = k.hanging_right_m;
  c.hanging_left_m = k.hanging_left_m;
  return c;
}

}  // namespace capstan::engine
