#pragma once

#include "engine/model/model_params.h"
#include "engine/pipeline/contact_book.h"
#include "engine/pipeline/wrist_tare.h"

#include <optional>
#include <string>
#include <vector>

namespace capstan::engine {

/// The fixture check and Algorithm 1. The check moves each arm in turn away
/// from the other with B, the other following (PipelineParams::
/// fixture_check_m): an extra force on the mover means a DLO end clamped
/// beyond the gripper its pull points past, classified F. Algorithm 1 then
/// circles it with D, the leader about the guess then about the estimate,
/// counterclockwise up to theta_max and back clockwise by 2 theta_max,
/// estimating it with eq. (3) from the fixture span's pull (both sensors,
/// eq. 1); the follower span going slack (its force turning by alpha_max
/// between ticks, low-passed over fixture_filter_s, or under a third of
/// f_d) ends a direction early. Ours (pipeline.fixture_slack_tare): the
/// wrists were re-zeroed with the end beyond the leader taken for a free
/// end hanging straight down, while it hung slack to the fixture, which
/// carries part of its weight and pulls it sideways (slackSpanPull). Once
/// the fixture's estimate converges, the leader's wrist is re-zeroed again
/// for that load, and the estimate is moved by what the same correction
/// moves the lines' least-squares crossing over the ticks until then.
class FixtureBehaviour {
 public:
  enum class Result { kRunning, kNoFixture, kDone };

  FixtureBehaviour(const ModelParams& model, const PipelineParams& pipeline) : model_(model), pipeline_(pipeline) {
    samples_.reserve(kMaxSamples);  // the control tick never allocates
  }
  /// The DLO between the grippers and hanging beyond each [m] (their weight in eq. 1).
  void setDlo(double between_m, double hanging_right_m, double hanging_left_m) {
    dlo_length_m_ = between_m;
    hanging_right_m_ = hanging_right_m;
    hanging_left_m_ = hanging_left_m;
  }

  /// Where the wrists were re-zeroed (WristTare), if they were.
  void setTare(const std::optional<WristTare::Taken>& taken) { tare_ = taken; }

  /// Starts the check with the left arm.
  void start(const TickContext& ctx, MotionPort& port);
  Result step(const TickContext& ctx, ContactBook& book, MotionPort& port);
  /// D's failures are its own (a direction ends, the other follows); the
  /// check's B failing fails the pipeline.
  /// The fixture is being circled (D), not checked (B).
  bool circling() const { return phase_ == Phase::kCircleCcw || phase_ == Phase::kCircleCw; }
  bool handlesPrimitiveFailure() const { return phase_ == Phase::kCircleCcw || phase_ == Phase::kCircleCw; }
  std::string stateName() const;

 private:
  enum class Phase { kCheckLeft, kCheckRight, kCircleCcw, kCircleCw };
  void enter(Phase phase, const TickContext& ctx, MotionPort& port);
  Result stepCircle(const TickContext& ctx, ContactBook& book, MotionPort& port);
  /// The fixture's estimate with the leader's re-zeroing corrected for the
  /// slack end (see the class); empty when there is nothing to correct.
  struct SlackTare {
    Eigen::Vector3d estimate_B;
    Eigen::Vector3d rezero_tare_B;  ///< taken off the leader's wrist in addition, in {B} at the tare
  };
  std::optional<SlackTare> slackTare(const Eigen::Vector3d& estimate_B) const;
  /// As the fixture converges: the leader's wrist re-zeroed again and the
  /// estimate moved (slackTare), said.
  void correctSlackTare(const TickContext& ctx, ContactBook& book, MotionPort& port, ContactRecord& rec) const;

  /// The DLO beyond an arm's grasp [m] (the leader's: the slack end to the
  /// fixture; the follower's: its free end).
  double hangingBeyond(Arm arm) const { return arm == Arm::kLeft ? hanging_left_m_ : hanging_right_m_; }

  ModelParams model_;
  PipelineParams pipeline_;
  double dlo_length_m_ = 0.0;
  double hanging_right_m_ = 0.0, hanging_left_m_ = 0.0;
  Phase phase_ = Phase::kCheckLeft;
  double phase_t0_ = 0.0;
  Arm leader_ = Arm::kLeft;
  Eigen::Vector3d center_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d f_prev_ = Eigen::Vector3d::Zero();  // the follower's force, low-passed
  int fixture_id_ = -1;
  std::optional<WristTare::Taken> tare_;
  /// eq. (3)'s inputs on each tick it ran until the estimate converged (the
  /// first kMaxSamples: 16 s at 250 Hz, longer than both circles): the
  /// fixture span's pull, the leader's TCP and its orientation.
  static constexpr std::size_t kMaxSamples = 4096;
  struct Sample {
    Eigen::Vector3d f_B, p_B;
    Eigen::Matrix3d R_BT;
  };
  std::vector<Sample> samples_;
};

}  // namespace capstan::engine
