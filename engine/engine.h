#pragma once

#include "engine/backend/backend.h"
#include "engine/control/differential_ik.h"
#include "engine/control/robot_model.h"
#include "engine/config/params.h"
#include "engine/model/dlo_graph.h"
#include "engine/model/tool_compensation.h"
#include "engine/pipeline/motion_port.h"
#include "engine/pipeline/pipeline.h"
#include "engine/primitives/primitive.h"
#include "engine/snapshot.h"

#include <atomic>
#include <memory>
#include <string>

namespace capstan::engine {

/// Everything fixed about a run of the engine.
struct EngineConfig {
  Params params;               ///< model, estimator, pipeline, controller, IK.
  ToolParams tool_right;       ///< right wrist calibration.
  ToolParams tool_left;        ///< left wrist calibration.
  SafetyLimits safety;         ///< tension, workspace, speed limits.
  double dlo_between_grippers_m = 0.0;  ///< DLO length between the grasps [m] (0: unknown).
  double dlo_axial_stiffness_N = 0.0;   ///< the DLO's EA [N] (0: taken as inextensible).
  double dlo_diameter_m = 0.0;          ///< the DLO's diameter [m] (0: unknown; contacts at the centre line).
  double hanging_right_m = 0.0;         ///< free DLO beyond the right grasp, away from the left [m].
  double hanging_left_m = 0.0;          ///< free DLO beyond the left grasp [m].
};

/// The engine: owns the graph, the active primitive and the IK, and runs the
/// one tick every user of Capstan runs (console, headless runner, tests,
/// hardware): read the measurement -> compensate the wrenches -> update the
/// graph (eq. 1) -> step the active primitive (hybrid control, eq. 8-11) ->
/// differential IK -> write joint velocities -> publish the snapshot.
/// tick() never throws: a backend fault, a non-finite value or an exception
/// inside becomes the snapshot's status and a zero-velocity command.
class Engine {
 public:
  Engine(const RobotModel& robot, EngineConfig config);

  /// One control tick against the backend.
  const Snapshot& tick(Backend& backend);
  /// Starts a primitive at the next tick (replacing the active one).
  void run(std::unique_ptr<Primitive> primitive);
  /// Stops the active primitive with a reason.
  void abortPrimitive(const std::string& reason);
  /// The emergency stop: while set every tick commands zero velocity and the
  /// active primitive is aborted. Safe to call from any thread.
  void setEstop(bool on) { estop_.store(on); }
  bool estop() const { return estop_.load(); }

  /// Back to the state of a new engine (graph, primitive, pipeline, snapshot;
  /// the e-stop is kept): a replay seeking backwards starts over with it.
  void reset();
  /// Starts the Section VI pipeline at the next tick.
  void startPipeline(EstimatorKind estimator = EstimatorKind::kTwoSensor);
  void stopPipeline(const std::string& reason);
  Pipeline* pipeline() { return pipeline_.get(); }
  const Pipeline* pipeline() const { return pipeline_.get(); }

  Primitive* active() { return primitive_.get(); }
  const DloGraph& graph() const { return graph_; }
  DloGraph& graph() { return graph_; }
  const Snapshot& snapshot() const { return snapshot_; }
  const EngineConfig& config() const { return config_; }
  const RobotModel& robot() const { return robot_; }
  /// The context primitives see, from the last tick.
  const TickContext& context() const { return ctx_; }

 private:
  /// The engine as the pipeline's behaviours see it (MotionPort).
  class Port : public MotionPort {
   public:
    explicit Port(Engine& e) : e_(e) {}
    void run(std::unique_ptr<Primitive> primitive) override { e_.run(std::move(primitive)); }
    void abort(const std::string& reason) override { e_.abortPrimitive(reason); }
    const Primitive* active() const override { return e_.primitive_.get(); }
    DloGraph& graph() override { return e_.graph_; }
    void tare(Arm arm, const Eigen::Vector3d& force_B, const Eigen::Vector3d& torque_B) override {
      e_.tare(arm, force_B, torque_B);
    }
    void tareForce(Arm arm, const Eigen::Vector3d& force_B) override { e_.tareForce(arm, force_B); }

   private:
    Engine& e_;
  };

  void tickUnsafe(Backend& backend);
  /// MotionPort::tare on this tick's measurement: the arm's bias in {S} takes the residual.
  void tare(Arm arm, const Eigen::Vector3d& force_B, const Eigen::Vector3d& torque_B);
  /// MotionPort::tareForce: the arm's force bias in {S} takes it.
  void tareForce(Arm arm, const Eigen::Vector3d& force_B);
  /// Copies the graph, the pipeline's estimate, contacts and new events into
  /// the snapshot at the end of every tick (faulted and e-stopped ones too).
  void publish();
  void setHangingMasses();
  void writeZero(Backend& backend, EngineStatus status, const std::string& why);

  const RobotModel& robot_;
  EngineConfig config_;
  DloGraph graph_;
  DifferentialIk ik_;
  ToolParams calibrated_right_, calibrated_left_;  ///< the wrists as configured (WristTare changes config_'s).
  std::unique_ptr<Primitive> primitive_;
  std::unique_ptr<Pipeline> pipeline_;
  bool primitive_pending_ = false;
  std::atomic<bool> estop_{false};
  TickContext ctx_;
  Snapshot snapshot_;
  Port port_{*this};
  double dt_s_ = 0.004;
};

}  // namespace capstan::engine
