#pragma once

#include "engine/backend/backend.h"
#include "engine/control/robot_model.h"
#include "sim/scenario.h"
#include "sim/sim_cell.h"

#include <array>
#include <deque>
#include <memory>

namespace capstan::sim {

/// The simulated cell behind engine::Backend: the two YuMi arms integrate
/// the commanded joint velocities (clamped to their velocity and position
/// limits) at the physics rate, the grippers follow forward kinematics, and
/// each write() advances the cell by one control period (physics_hz /
/// control_hz ODE steps). A Cartesian twist command is mapped to joint
/// velocities by damped least squares on the arm Jacobian. Deterministic for
/// a given scenario and seed.
///
/// The arms answer as a YuMi over EGM does (the scenario's `arms:`): a
/// command acts command_delay_cycles after it was written, the joints follow
/// it with a first-order lag of joint_lag_s, and read() reports the joints
/// (and the TCP poses and twists from them) of feedback_delay_cycles ago.
/// The wrist sensors are not delayed (the Net F/T streams on its own, at
/// 1 kHz), so force and position disagree by those cycles as on the cell.
class SimBackend : public engine::Backend {
 public:
  /// Places both TCPs at the scenario's start (IK from the model's home, the
  /// grippers pointing down with their y axis along the cable) and builds the
  /// cell. Throws engine::ConfigError when a start is out of reach.
  SimBackend(const Scenario& scenario, const engine::RobotModel& robot);

  engine::BackendCapabilities capabilities() const override;
  engine::Measurement read() override;
  void write(const engine::Command& command) override;
  void stop() override;

  SimCell& cell() { return *cell_; }
  const SimCell& cellConst() const { return *cell_; }
  const Scenario& scenario() const { return scenario_; }
  const engine::RobotModel& robot() const { return robot_; }
  /// Ticks in which a commanded joint velocity exceeded its limit and was clamped.
  long saturatedTicks() const { return saturated_ticks_; }

 private:
  struct ArmState {
    Eigen::VectorXd q, qdot;
  };
  void fillArm(engine::Arm arm, engine::ArmMeasurement* out);  // takes the sensor mean
  const ArmState& reported(int a) const;  // the state feedback_delay_cycles ago

  Scenario scenario_;
  const engine::RobotModel& robot_;
  ArmState arm_[2];  // 0 right, 1 left: the true joints
  std::deque<std::array<ArmState, 2>> feedback_;      // the last feedback_delay + 1 states, newest last
  std::deque<std::array<Eigen::VectorXd, 2>> pending_;  // commands written, not yet acting, oldest first
  Eigen::VectorXd acting_[2];                          // the joint velocity command acting now
  std::unique_ptr<SimCell> cell_;
  engine::Wrench wrench_[2];        // per arm (0 right, 1 left): the sensor mean the last reads gave
  long wrench_seq_[2] = {-1, -1};   // the cell's sample sequence when it was taken
  int substeps_ = 4;
  bool stopped_ = false;
  bool fault_ = false;
  std::string fault_text_;
  long saturated_ticks_ = 0;
};

}  // namespace capstan::sim
