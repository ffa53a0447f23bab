#pragma once

#include "engine/backend/backend.h"
#include "sim/scenario.h"

namespace capstan::sim {

class SimBackend;

/// The scripted motion that brings a scenario's cable taut on its obstacles
/// (the scenario's `pull:` section): both grippers lower by drop_m over 2 s,
/// then move +x by push_m over 2 s; from t = 2 s on each gripper also moves
/// along its span to hold the scenario's f_d on it, with a tension loop on the
/// simulator's true cable force next to the grasp (k_f ~ 1 / stiffness as in
/// eq. (10), taking up slack at 3 cm/s first). The right gripper tensions the
/// span towards the left one, or its fixture span if a fixture clamps the
/// cable start; likewise the left gripper. Used by the scenario tests, the
/// benchmarks and the demo as ground-truth-driven motion, not as the product's
/// controller (that is engine/control).
class TautScript {
 public:
  explicit TautScript(const SimBackend& backend);
  /// The Cartesian command for the measurement m (at time m.t_s).
  engine::Command command(const engine::Measurement& m) const;
  /// Arc length of the chain link whose tension each gripper holds [m] (0 right, 1 left).
  double spanLink_s(int arm) const { return span_s_[arm]; }
  /// When the spans have settled at f_d after the start [s].
  static constexpr double kSettleTime_s = 11.0;

 private:
  const SimBackend& backend_;
  double span_s_[2] = {0, 0};
  double aim_s_[2] = {0, 0};
  double k_f_ = 0.0;
};

/// A backend whose arms follow a TautScript, whatever the engine commands:
/// the engine ticks on it as on any backend (compensation, graph, snapshot)
/// while the script holds the cable taut (the demo).
class ScriptedArms : public engine::Backend {
 public:
  explicit ScriptedArms(SimBackend& backend);
  engine::BackendCapabilities capabilities() const override;
  engine::Measurement read() override;
  /// Writes the script's command for the last measurement, not `command`.
  void write(const engine::Command& command) override;
  void stop() override;

 private:
  SimBackend& backend_;
  TautScript script_;
  engine::Measurement last_;
};

}  // namespace capstan::sim
