#pragma once

#include "engine/model/model_params.h"
#include "engine/pipeline/contact_book.h"
#include "engine/pipeline/contact_tracker.h"
#include "engine/pipeline/fixture_behaviour.h"
#include "engine/pipeline/probe_behaviour.h"
#include "engine/pipeline/route_behaviour.h"
#include "engine/pipeline/search_behaviour.h"
#include "engine/pipeline/two_peg_behaviour.h"
#include "engine/pipeline/wrist_drift.h"
#include "engine/pipeline/wrist_tare.h"

#include <optional>
#include <string>
#include <vector>

#include "engine/pipeline/pipeline_progress.h"

namespace capstan::engine {

/// The Section VI pipeline (Algorithms 1 to 3) on the engine tick, as a
/// small state machine over its behaviours: take up the slack with A; re-zero
/// the wrists on the straight DLO (WristTare, ours); the
/// fixture check and, for a fixture, Algorithm 1 (FixtureBehaviour);
/// otherwise Algorithm 2's search (SearchBehaviour, each contact estimated
/// by the ContactTracker), which hands over to Algorithm 3's two-peg
/// manoeuvre (TwoPegBehaviour) and, with pipeline.motion: route, to the
/// route about each converged contact (RouteBehaviour); both resume the
/// search. A leg ending on a chained contact not yet estimated probes it
/// first (ProbeBehaviour, ours: the active sensing). docs/method.md says where we read the paper and what we leave
/// out. The pipeline knows nothing of ground truth: it publishes each tick's
/// converged estimate, which the evaluation scores.
class Pipeline {
 public:
  /// What the pipeline reads of the params: the DLO model, the estimators,
  /// its own motions.
  Pipeline(const ModelParams& model, const EstimatorParams& estimator, const PipelineParams& pipeline,
           EstimatorKind kind = EstimatorKind::kTwoSensor);

  /// The DLO as the engine knows it: its length between the grippers [m]
  /// (0: unknown) and EA [N] (0: inextensible), which let the force be
  /// propagated along it past a fixed contact (ContactTracker), and the free
  /// DLO hanging beyond each grasp [m] (its weight in eq. (1), Algorithm 1).
  void setDlo(double between_m, double axial_stiffness_N, double hanging_right_m, double hanging_left_m) {
    tracker_.setDloLength(between_m, axial_stiffness_N);
    fixture_.setDlo(between_m, hanging_right_m, hanging_left_m);
    tare_.setDlo(between_m, hanging_right_m, hanging_left_m);
    search_.setHanging(hanging_right_m, hanging_left_m);
  }
  /// The DLO's diameter [m] (0: unknown): each contact's surface point
  /// (ContactRecord::surfaceB) lies a radius from the centre line.
  void setDloDiameter(double diameter_m) { tracker_.setDloDiameter(diameter_m); }
  /// One tick: may start or abort a primitive through the port. Never throws.
  void step(const TickContext& ctx, MotionPort& port);

  bool done() const { return state_ == State::kDone || state_ == State::kFailed; }
  bool failed() const { return state_ == State::kFailed; }
  std::string stateName() const;
  /// Where the run is among the pipeline's phases, for a progress display.
  PipelineProgress progress() const;
  const std::vector<PipelineEvent>& events() const { return book_.events.all(); }
  const std::vector<ContactRecord>& contacts() const { return book_.contacts; }
  /// The contact being estimated, or nullptr.
  const ContactRecord* active() const { return book_.activeRecord(); }
  const ContactEstimator& estimator() const { return book_.est; }
  const ConvergenceMonitor& monitor() const { return book_.mon; }
  /// The wrists' drift followed before the first contact (WristDrift).
  const WristDrift& drift() const { return drift_; }
  /// This tick's estimate of a converged contact not yet fixed (the sample
  /// the error metrics average), if the filter made one.
  const std::optional<ConvergedEstimate>& convergedEstimate() const { return book_.converged_estimate; }
  /// Events since the last call (the engine puts them into each Snapshot).
  std::vector<PipelineEvent> takeNewEvents() { return book_.events.takeNew(); }

 private:
  enum class State { kIdle, kTension, kTare, kFixture, kSearch, kTwoPegs, kRoute, kProbe, kDone, kFailed };

  void fail(const TickContext& ctx, const std::string& why);
  void finish(const TickContext& ctx);
  /// The time budget is spent: the motion stops, the contact in hand is
  /// fixed if it converged (dropped if not), what was found is classified,
  /// and the pipeline is done.
  void endOnBudget(const TickContext& ctx, MotionPort& port);
  void resumeSearch(const TickContext& ctx, MotionPort& port);
  /// Acts on what the two-peg manoeuvre's step said (the search resumes, or
  /// a hold's chained contact goes to the probe).
  void twoPegsResult(const TickContext& ctx, TwoPegBehaviour::Result r, MotionPort& port);

  PipelineParams pipeline_;
  State state_ = State::kIdle;
  long tension_ticks_ = 0;  // ticks A has held f_d waiting for the DLO to come taut
  double start_s_ = 0.0;    // when the pipeline started (its time budget runs from here)
  ContactBook book_;
  ContactTracker tracker_;
  WristTare tare_;
  WristDrift drift_;
  FixtureBehaviour fixture_;
  SearchBehaviour search_;
  TwoPegBehaviour two_pegs_;
  RouteBehaviour route_;
  ProbeBehaviour probe_;
  bool probe_for_two_pegs_ = false;  // the probe running was asked for by a two-peg hold
};

}  // namespace capstan::engine
