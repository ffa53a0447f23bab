#pragma once

#include "engine/pipeline/search_behaviour.h"

#include <string>

namespace capstan::engine {

/// Algorithm 3 about a converged p_i (pipeline.motion: route): the leader
/// (the left gripper for a leg's first contact, the one whose span a chained
/// contact bent after it) aligns with p_i (E), moves towards it (B,
/// route_approach_m, never nearer than route_min_radius_m), circles it up to
/// theta_max the way A pushed the DLO (C), and circles back to the recovery
/// pose; a new contact met meanwhile (the tracker fixes p_i) or C stopping
/// sends it back at once, and the next contact is estimated when the search
/// resumes (lines 14-22).
class RouteBehaviour {
 public:
  enum class Result { kRunning, kResume, kFailed };

  explicit RouteBehaviour(const PipelineParams& pipeline) : pipeline_(pipeline) {}

  /// About the active contact of `book`.
  void start(const TickContext& ctx, const SearchBehaviour& search, ContactTracker& tracker, ContactBook& book,
             MotionPort& port);
  Result step(const TickContext& ctx, const SearchBehaviour& search, ContactTracker& tracker, ContactBook& book,
              MotionPort& port);
  /// Back at the recovery pose: with the next contact when C met one. The
  /// caller then resumes the search leg.
  void resume(const TickContext& ctx, const SearchBehaviour& search, ContactTracker& tracker, ContactBook& book);
  /// Why it failed (kFailed).
  const std::string& failure() const { return failure_; }
  std::string stateName() const;

 private:
  enum class Phase { kAlign, kApproach, kCircle, kReturn };
  Result startPhase(Phase phase, const TickContext& ctx, const SearchBehaviour& search, MotionPort& port);

  PipelineParams pipeline_;
  Phase phase_ = Phase::kAlign;
  Arm leader_ = Arm::kLeft;
  Eigen::Vector3d pivot_B_ = Eigen::Vector3d::Zero();   // p_i circled [m]
  Eigen::Vector3d start_B_ = Eigen::Vector3d::Zero();   // the leader where C began: the recovery pose [m]
  int leg_ = 1;                                         // the sweep_leg of the contact routed
  std::string failure_;
};

}  // namespace capstan::engine
