#pragma once

namespace capstan::engine {

/// Fixed parameters of the DLO graph model (loaded from the `model:` section
/// of the params YAML). SI units.
struct ModelParams {
  double mass_per_length_kg_per_m = 0.02;  ///< rho: DLO mass per unit length [kg/m].
  double sag_threshold_m = 0.005;          ///< s_bar: above it d_i is unreliable [m].
  double taut_tension_N = 0.3;             ///< below this a span is not taut [N].
  double friction_mu = 0.1;                ///< mu, DLO-peg static friction (capstan ratio) [-].
  double elasticity_forgetting = 0.995;    ///< per-tick forgetting factor of the f-over-d fit, (0, 1].
  double gravity_m_per_s2 = 9.81;          ///< |g|; g = (0, 0, -|g|) in {B} [m/s^2].
  /// EI, the DLO's bending stiffness [N m^2] (ours): eq. (5)'s lines are moved
  /// onto the contact by the elastica's offset (elasticaLineShift). 0: the
  /// paper's straight spans.
  double bending_stiffness_Nm2 = 2.0e-5;

  /// rho g, the DLO's weight per unit length [N/m].
  double weightPerLength_N_per_m() const { return mass_per_length_kg_per_m * gravity_m_per_s2; }
};

}  // namespace capstan::engine
