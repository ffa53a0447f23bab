#pragma once

#include "engine/backend/backend.h"
#include "engine/model/dlo_graph.h"
#include "engine/pipeline/contact_record.h"
#include "engine/pipeline/pipeline_event.h"
#include "engine/pipeline/pipeline_progress.h"
#include "engine/primitives/primitive.h"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace capstan::engine {

/// The pipeline's active estimate after a tick: the filter's state and the
/// convergence monitor's.
struct ActiveEstimate {
  bool valid = false;                                      ///< a contact is being estimated.
  int key = -1;                                            ///< its ContactRecord::key.
  int point_id = -1;                                       ///< its graph point (-1 before convergence).
  FeatureClass cls = FeatureClass::kUnilateral;
  Eigen::Vector3d p_B = Eigen::Vector3d::Zero();           ///< p_hat as the pipeline holds it [m].
  Eigen::Matrix3d P_m2 = Eigen::Matrix3d::Zero();          ///< its covariance [m^2].
  Eigen::Vector3d eigenvalues_m2 = Eigen::Vector3d::Zero();///< the filter's P eigenvalues, ascending [m^2].
  bool converged = false;                                  ///< the record converged (Section IV's test).
  bool held = false;                                       ///< it holds as the DLO wraps it.
  bool monitor_converged = false;                          ///< the monitor's test holds this tick.
  std::optional<Eigen::Vector3d> accepted_B;               ///< the monitor's accepted estimate [m].
  double bound_m2 = 0.0;                                   ///< T_v, the eigenvalue bound [m^2].
};

/// Health of the engine this tick.
enum class EngineStatus { kOk, kEstop, kFault };

/// What one tick produced, for the GUI, the log and the tests (immutable
/// once published).
struct Snapshot {
  long tick = 0;
  double t_s = 0.0;
  Measurement measurement;                          ///< as read from the backend.
  Eigen::Vector3d f_R_B = Eigen::Vector3d::Zero();  ///< compensated DLO force on the right gripper [N].
  Eigen::Vector3d f_L_B = Eigen::Vector3d::Zero();  ///< on the left gripper [N].
  Eigen::Vector3d tau_R_B = Eigen::Vector3d::Zero();  ///< its torque about the right TCP, in {B} [N m].
  Eigen::Vector3d tau_L_B = Eigen::Vector3d::Zero();  ///< about the left TCP [N m].
  ArmTwists twists;                                 ///< the Cartesian command after the speed limits.
  Command command;                                  ///< what was written to the backend.
  std::string primitive;                            ///< active primitive name ("" none).
  std::string pipeline_state;                       ///< the pipeline's state ("" none).
  PipelineProgress pipeline_progress;               ///< its phase, leg and share of the run.
  PrimitiveStatus primitive_status;                 ///< its state, or the last one's.
  double ik_scale_R = 1.0, ik_scale_L = 1.0;        ///< velocity-limit scaling of the IK this tick.
  double ik_residual_R = 0.0, ik_residual_L = 0.0;  ///< relative twist error after limits.
  EngineStatus status = EngineStatus::kOk;
  std::string status_text;                          ///< why, when not ok.
  // What the engine knows after the tick (observers read only this):
  DloGraph graph = DloGraph(ModelParams{});         ///< the semantic graph.
  bool pipeline_running = false;                    ///< a pipeline runs (or ran to its end).
  bool pipeline_done = false;                       ///< it ended (done or failed).
  bool pipeline_failed = false;                     ///< it failed (the last event says why).
  ActiveEstimate estimate;                          ///< the contact being estimated.
  /// The estimate of a converged contact not yet fixed, if the filter made
  /// one this tick: what the evaluation scores.
  std::optional<ConvergedEstimate> converged_estimate;
  std::vector<ContactRecord> contacts;              ///< every contact the pipeline keeps.
  std::vector<PipelineEvent> events;                ///< the pipeline's events of this tick.
};


}  // namespace capstan::engine
