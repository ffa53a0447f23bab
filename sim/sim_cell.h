#pragma once

#include "engine/backend/backend.h"
#include "sim/scenario.h"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <memory>
#include <vector>

namespace capstan::sim {

/// The simulated cell on ODE (double precision): a table at z = 0, pegs and
/// hook posts (vertical cylinders), fixtures clamping a cable end, the cable
/// as a chain of capsules, and two kinematic grippers holding it through
/// fixed joints whose feedback is each wrist's force-torque sensor.
///
/// The cable (README "The simulated cable"): N = round(L / segment_length)
/// capsules of length l = L/N and radius d/2, mass rho l each, an isotropic
/// rotational inertia equal to the transverse moment times `inertia_scale`
/// (PLATFORM.md: with the true inertia the chain explodes above ~0.7 N; the
/// axial moment is raised to the transverse one so that twist cannot leak
/// into the bending dampers and destabilise the explicit step). Neighbours are joined by ball joints made a
/// spring-damper along the chain by ERP = h k / (h k + c), CFM = 1 / (h k + c)
/// with k = EA / l and c = 2 sqrt(k m) (critical); bending and twist are
/// explicit angular springs k_b = EI / l, k_t = EI / (1.3 l) (GJ ~ EI/1.3 for
/// a solid round section, nu ~ 0.3) with critical damping, each capped so that
/// sqrt(k / I) h <= 0.5 keeps the explicit step stable. Contacts with
/// obstacles and the table use Coulomb friction mu; neighbouring segments do
/// not collide and the cable does not collide with itself.
///
/// Not thread-safe; one per thread (ODE is initialised per thread).
class SimCell {
 public:
  /// Builds the cell for a scenario with the grippers at the given TCP poses
  /// (the cable is laid out through them). Throws engine::ConfigError when
  /// ODE lacks double precision or the layout is impossible.
  SimCell(const Scenario& scenario, const Eigen::Isometry3d& X_BT_right, const Eigen::Isometry3d& X_BT_left);
  ~SimCell();
  SimCell(const SimCell&) = delete;
  SimCell& operator=(const SimCell&) = delete;

  /// One physics step of 1/physics_hz: the grippers move to the given poses
  /// at the end of the step with the given twists [m/s; rad/s] in {B}.
  void step(const Eigen::Isometry3d& X_BT_right, const engine::Vector6d& V_right,
            const Eigen::Isometry3d& X_BT_left, const engine::Vector6d& V_left);

  double time_s() const { return time_s_; }
  double dt_s() const { return dt_s_; }
  int segments() const;
  const Scenario& scenario() const { return scenario_; }

  /// The latest sample of a wrist sensor, in its frame {S} at the sensor
  /// origin (tool weight, bias and noise included), given the sensor pose
  /// X_TS relative to the TCP. Samples are taken at the scenario's rate.
  const engine::Wrench& sensorWrench(engine::Arm arm) const;
  /// The mean of the sensor's samples since the previous call (the latest
  /// sample when none came since), what a tick reads: the hardware backend's
  /// Net F/T client gives the mean of the records since the last tick too
  /// (FtAlignment::kMeanSinceLastTick), 4 samples a tick at 1 kHz and 250 Hz.
  engine::Wrench takeSensorMean(engine::Arm arm);
  double sensorTime_s(engine::Arm arm) const;
  /// How far the sensor's bias has drifted from the scenario's (force [N],
  /// torque [N m] in {S}): sensor.force_drift_N_per_sqrt_s's random walk.
  engine::Wrench sensorBiasDrift(engine::Arm arm) const;
  long sensorSequence(engine::Arm arm) const;
  /// Sets the pose of the sensor frame relative to the TCP (default: identity)
  /// and takes a fresh sample with it (the cell starts with one at t = 0).
  void setSensorOffset(engine::Arm arm, const Eigen::Isometry3d& X_TS);

  /// The true force the cable exerts on a gripper, in {B} [N] (no tool, bias, noise).
  Eigen::Vector3d trueCableForce_B(engine::Arm arm) const;
  /// The true torque the cable exerts on a gripper about its TCP, in {B} [N m].
  Eigen::Vector3d trueCableTorque_B(engine::Arm arm) const;
  /// True tension of the chain link nearest to arc length s_m along the cable
  /// (0 where the node is a grasp or clamp) [N].
  double linkTension_N(double s_m) const;
  /// Ground truth: contacts per post / clamp, cable nodes, tensions, gaps.
  engine::GroundTruth truth() const;
  /// True if any body state is NaN or infinite.
  bool diverged() const;
  /// True if a cable node lies inside a peg or post (deeper than 1 mm).
  bool cablePenetratesObstacle(double tolerance_m = 1e-3) const;

  struct Impl;  ///< the ODE state (opaque; public for the collision callback).

 private:
  void sampleSensors(const Eigen::Isometry3d& X_BT_right, const Eigen::Isometry3d& X_BT_left);

  Scenario scenario_;
  double time_s_ = 0.0;
  double dt_s_ = 1e-3;
  std::unique_ptr<Impl> impl_;
};

/// The conventional TCP orientation of a gripper holding the cable: z_T
/// down (-z_B), y_T along the horizontal part of `cable_dir_B`, x_T = y x z.
Eigen::Quaterniond graspOrientation(const Eigen::Vector3d& cable_dir_B);

}  // namespace capstan::sim
