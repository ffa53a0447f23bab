#pragma once

#include "engine/model/model_params.h"
#include "engine/pipeline/contact_book.h"

#include <optional>
#include <string>

namespace capstan::engine {

/// The wrists re-zeroed in the cell (ours; docs/method.md "The wrists are
/// re-zeroed in the cell"). After `hw-calibrate` a real wrist keeps a bias
/// residual (0.02 N per axis in the benchmark) and a tool-weight residual
/// (2 % of the tool's mass, 2 mm of its centre of mass: 0.05 N and 5 mN m at
/// the search's orientation), which turn eq. (5)'s lines by a degree at 2 N
/// and move them millimetres. Once A has taken up the slack the DLO hangs
/// straight between the grippers, a load whose every component but one is
/// known: no force across the gripper line but the DLO's weight (half its
/// span and the end hanging beyond the grasp), no torque about the TCP. The
/// arms hold still PipelineParams::tare_s; the mean wrench's part across
/// the line, minus that weight, and its torque are taken off each wrist
/// from then on (MotionPort::tare). The pull along the line is the unknown
/// tension and stays as measured: its bias turns a line only by its sine at
/// the bend (a third at 20 deg). A DLO already bent (a contact at the start,
/// the wrists' pulls off the line by more than the contact angle) is left
/// as calibrated, and said.
class WristTare {
 public:
  enum class Result { kRunning, kDone };
  /// Where the wrists were re-zeroed: the TCPs and the gripper line then,
  /// and the pull taken for each end hanging beyond its grasp (a free end:
  /// its weight, straight down).
  struct Taken {
    Eigen::Isometry3d X_R = Eigen::Isometry3d::Identity(), X_L = Eigen::Isometry3d::Identity();
    Eigen::Vector3d u = Eigen::Vector3d::UnitY();  ///< from the right TCP to the left
    Eigen::Vector3d hanging_R_N = Eigen::Vector3d::Zero(), hanging_L_N = Eigen::Vector3d::Zero();
    const Eigen::Isometry3d& pose(Arm arm) const { return arm == Arm::kLeft ? X_L : X_R; }
    /// The axis of an arm's fingers pointing out of its grasp away from the
    /// other gripper, in {B} with its TCP at orientation R_BT_now: the
    /// gripper line here (the DLO straight through the fingers), turned with
    /// the TCP since.
    Eigen::Vector3d fingersAxisOut(Arm arm, const Eigen::Matrix3d& R_BT_now) const {
      const Eigen::Vector3d out = arm == Arm::kLeft ? u : Eigen::Vector3d(-u);
      return R_BT_now * pose(arm).linear().transpose() * out;
    }
    /// What should also have been taken off a wrist, in {B} at the tare,
    /// had its end been known to pull `hanging_pull_B` [N]: the difference
    /// across the gripper line (along it nothing was taken off).
    Eigen::Vector3d missedOff(Arm arm, const Eigen::Vector3d& hanging_pull_B) const {
      const Eigen::Vector3d& taken_for = arm == Arm::kLeft ? hanging_L_N : hanging_R_N;
      return (Eigen::Matrix3d::Identity() - u * u.transpose()) * (taken_for - hanging_pull_B);
    }
  };

  WristTare(const ModelParams& model, const PipelineParams& pipeline) : model_(model), pipeline_(pipeline) {}
  /// The DLO between the grippers and hanging beyond each [m] (their weight).
  void setDlo(double between_m, double hanging_right_m, double hanging_left_m) {
    dlo_length_m_ = between_m;
    hanging_right_m_ = hanging_right_m;
    hanging_left_m_ = hanging_left_m;
  }
  void start();
  /// One tick with the arms still (no primitive runs).
  Result step(const TickContext& ctx, ContactBook& book, MotionPort& port);
  std::string stateName() const { return "re-zero the wrists (still)"; }
  /// Where the wrists were re-zeroed; empty before, or when they were left
  /// as calibrated.
  const std::optional<Taken>& taken() const { return taken_; }

 private:
  ModelParams model_;
  PipelineParams pipeline_;
  double dlo_length_m_ = 0.0;
  double hanging_right_m_ = 0.0, hanging_left_m_ = 0.0;
  std::optional<Taken> taken_;
  long ticks_ = 0;
  long n_ = 0;
  Eigen::Vector3d f_R_ = Eigen::Vector3d::Zero(), f_L_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d tau_R_ = Eigen::Vector3d::Zero(), tau_L_ = Eigen::Vector3d::Zero();
};

}  // namespace capstan::engine
