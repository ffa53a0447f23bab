#pragma once

#include "engine/model/feature_point.h"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace capstan::sim {

/// Physical parameters of the cable (DLO). SI units.
struct CableSpec {
  double length_m = 0.30;                ///< total length [m].
  double diameter_m = 0.006;             ///< [m].
  double mass_per_length_kg_per_m = 0.02;///< rho [kg/m].
  double bending_stiffness_Nm2 = 2e-5;   ///< EI [N m^2].
  double axial_stiffness_N = 800.0;      ///< EA [N].
  double segment_length_m = 0.01;        ///< capsule length of the simulated chain [m].
  double friction_mu = 0.1;              ///< Coulomb friction with obstacles and table [-].
};

/// One obstacle on the table. Pegs and hook posts are vertical cylinders
/// standing on the table (z = 0).
struct ObstacleSpec {
  enum class Type { kPeg, kHook, kFixture };
  Type type = Type::kPeg;
  std::string name;
  Eigen::Vector2d xy_m = Eigen::Vector2d::Zero();  ///< peg axis / hook centre (x, y) in {B} [m].
  double radius_m = 0.005;       ///< peg or post radius [m].
  double height_m = 0.08;        ///< peg or post height [m].
  // Hooks: posts on both sides of a slot the cable lies in.
  int posts = 2;                 ///< 2 = one-peg hook, 4 = two-peg hook.
  double gap_m = 0.012;          ///< free gap between the two posts of a slot [m].
  double width_m = 0.0;          ///< distance between the two slots of a two-peg hook [m].
  double slot_yaw_rad = 1.5707963267948966;  ///< direction of the slot (cable run) about z [rad].
  // Fixtures: clamp one cable end.
  bool clamps_start = false;     ///< true: the cable start (s = 0); false: its end (s = L).
  Eigen::Vector3d clamp_B_m = Eigen::Vector3d::Zero();  ///< the clamp exit point in {B} [m]; the cable
                                                       ///< leaves it towards its gripper.
};

/// The wrist FT sensors' model.
struct SensorSpec {
  double rate_hz = 1000.0;                               ///< sample rate [Hz].
  double force_noise_N = 0.01;                           ///< Gaussian std per axis [N].
  double torque_noise_Nm = 0.0005;                       ///< Gaussian std per axis [N m].
  Eigen::Vector3d force_bias_N = Eigen::Vector3d::Zero();    ///< constant offset in {S} [N].
  Eigen::Vector3d torque_bias_Nm = Eigen::Vector3d::Zero();  ///< constant offset in {S} [N m].
  double tool_mass_kg = 0.2;                             ///< gripper mass below the sensor [kg].
  Eigen::Vector3d tool_com_S_m = Eigen::Vector3d(0, 0, 0.05);  ///< its centre of mass in {S} [m].
  // The bias drifts as a random walk (thermal drift of the strain gauges),
  // independently per sensor and axis, from force_bias_N / torque_bias_Nm at
  // t = 0; optional fields, these defaults when absent. 0.0005 N/sqrt(s) is
  // 0.002 N over a 20 s estimate, 0.015 N over 15 minutes and 0.03 N over
  // an hour: about 0.1 % of a Mini40's range per hour, a warmed-up sensor
  // in a still room. The engine is not told.
  double force_drift_N_per_sqrt_s = 0.0005;    ///< random-walk intensity per axis [N/sqrt(s)].
  double torque_drift_Nm_per_sqrt_s = 0.00001; ///< [N m/sqrt(s)].
};

/// How the simulated arms answer their commands: what a YuMi over EGM does
/// and an ideal integrator does not. The scenario's optional `arms:`
/// section; these defaults when it is absent. The engine is not told.
struct ArmResponseSpec {
  int feedback_delay_cycles = 1;  ///< joint feedback (q, qdot, the TCP) read this many control cycles late.
  int command_delay_cycles = 1;   ///< a command acts this many control cycles after it was written.
  double joint_lag_s = 0.02;      ///< the joints follow the commanded velocity with this first-order time
                                  ///< constant (EGM's position loop and filter) [s]; 0 = at once.
};

/// How far what the engine is told of the cell (engine::CellKnowledge) is
/// off this world, drawn per seed by sim::operatorKnowledge: the residuals of
/// a real calibration and a data sheet's tolerances (issue "An evaluation a
/// user can trust"; docs/method.md "What the engine knows"). The scenario's
/// optional `knowledge:` section; these defaults when it is absent.
struct KnowledgeSpec {
  double force_bias_residual_N = 0.02;     ///< per sensor and axis, uniform within +- [N].
  double torque_bias_residual_Nm = 0.0005; ///< per sensor and axis, uniform within +- [N m].
  double tool_mass_rel = 0.02;             ///< tool mass within +- this fraction [-].
  double tool_com_m = 0.002;               ///< tool centre of mass within +- this per axis [m].
  double mass_per_length_factor = 1.5;     ///< data sheet's rho within a factor (log-uniform) [-].
  double bending_stiffness_factor = 1.5;   ///< data sheet's EI within a factor (log-uniform) [-].
  double axial_stiffness_rel = 0.2;        ///< data sheet's EA within +- this fraction [-].
  double friction_guess = 0.1;             ///< the operator's guess, whatever the world's [-].
  double length_m = 0.002;                 ///< cable lengths measured within +- this [m].
};

/// The simulator's numerics.
struct SimSpec {
  double physics_hz = 1000.0;    ///< ODE step rate [Hz].
  double control_hz = 250.0;     ///< engine tick rate [Hz]; physics_hz must be a multiple.
  bool exact_solver = false;     ///< dWorldStep (exact) instead of dWorldQuickStep.
  int iterations = 30;           ///< QuickStep iterations.
  double inertia_scale = 10.0;   ///< rotational inertia scale of the cable segments (PLATFORM.md).
};

/// A feature point the pipeline must find, with its class.
struct ExpectedContact {
  std::string obstacle;
  engine::FeatureClass cls = engine::FeatureClass::kUnilateral;
  int points = 1;                ///< feature points it yields (U 1, one-peg hook 2, two-peg hook 4, F 1).
};

/// A whole simulated cell: cable, grasps, start, obstacles, sensors, noise,
/// seed and the expected classification (resources/scenarios/*.yaml).
struct Scenario {
  std::string name;
  std::string description;
  std::string file;                      ///< where it was loaded from.
  unsigned seed = 1;
  CableSpec cable;
  double grasp_right_s_m = 0.0;          ///< arc length of the right grasp along the cable [m].
  double grasp_left_s_m = 0.30;          ///< arc length of the left grasp [m].
  Eigen::Vector3d start_right_tcp_B_m = Eigen::Vector3d(0.40, -0.14, 0.15);  ///< [m]
  Eigen::Vector3d start_left_tcp_B_m = Eigen::Vector3d(0.40, 0.14, 0.15);    ///< [m]
  Eigen::Vector3d workspace_min_B_m = Eigen::Vector3d(0.15, -0.45, 0.0);     ///< safety box [m]
  Eigen::Vector3d workspace_max_B_m = Eigen::Vector3d(0.70, 0.45, 0.45);     ///< [m]
  double max_tension_N = 6.0;            ///< safety limit for primitives [N].
  double desired_tension_N = 2.0;        ///< f_d the primitives hold [N].
  double pull_drop_m = 0.0;              ///< scripted pull (TautScript): lower by this [m] ...
  double pull_push_m = 0.0;              ///< ... then move +x by this [m].
  SensorSpec sensor;
  KnowledgeSpec knowledge;               ///< `knowledge:` (optional): the engine's errors.
  ArmResponseSpec arms;                  ///< `arms:` (optional): delays and tracking lag.
  SimSpec sim;
  std::vector<ObstacleSpec> obstacles;
  std::vector<ExpectedContact> expected;
};

/// One vertical post of a peg or hook, where the cell stands it.
struct PostSpec {
  Eigen::Vector2d xy_m = Eigen::Vector2d::Zero();  ///< axis (x, y) in {B} [m].
  std::string element;                             ///< "peg", or "post1".."post4".
  int bilateral_index = 0;                         ///< j for hook posts, 0 for a peg.
};
/// The posts of an obstacle (none for a fixture). A hook's slot runs along
/// slot_yaw with its two posts across it, gap apart; a two-peg hook has a
/// second slot `width` further along. j = 1 (3) is the post the cable meets
/// when pulled along +across, j = 2 (4) the other.
std::vector<PostSpec> obstaclePosts(const ObstacleSpec& obstacle);

/// The simulated cable's chain: its segment count and length [m] (the
/// scenario's segment_length_m, fitted to the cable's length).
struct CableChain {
  int segments = 0;
  double segment_m = 0.0;
  /// The node a grasp at arc length s holds: the nearest (each grasp snaps
  /// to a node, within half a segment of the scenario's s).
  int node(double s_m) const;
};
CableChain cableChain(const CableSpec& cable);
/// Where the simulated grippers really hold the cable [m of arc length]:
/// the scenario's grasps snapped to their nodes. What an operator of the
/// simulated cell measures (the world as it is, sim/engine_setup).
struct GraspArcs {
  double right_s_m = 0.0, left_s_m = 0.0;
};
GraspArcs simulatedGrasps(const Scenario& scenario);

/// A scenario given by name (resources/scenarios/NAME.yaml) or by file
/// (anything with a '/' or ending in .yaml): the file's path.
std::string resolveScenario(const std::string& name_or_file);

/// The ablation of the world's imperfections (`--ideal-world`): no sensor
/// drift, no EGM delays, joints that follow their command at once.
void makeIdealWorld(Scenario& scenario);

/// Loads and validates a scenario. Every field is required except where the
/// README's schema says otherwise; a missing or unknown field, a bad value
/// (negative length, unknown obstacle type, grasps outside the cable, cable
/// or obstacles outside the workspace, ...) throws engine::ConfigError naming
/// the file, the field and the value.
Scenario loadScenario(const std::string& file);
/// The same from YAML text; `name` stands for the file.
Scenario parseScenario(const std::string& text, const std::string& name);
/// resources/scenarios/<name>.yaml of this build.
std::string scenarioPath(const std::string& name);

}  // namespace capstan::sim
