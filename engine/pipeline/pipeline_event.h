#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace capstan::engine {

/// Something the pipeline noticed, time-stamped.
struct PipelineEvent {
  enum class Kind { kStarted, kContactDetected, kContactLost, kConverged, kNewContact, kTwoPegs, kFixed,
                    kClassified, kFixtureDetected, kRecovery, kDone, kFailed,
                    kHeld,    ///< p_i holds as the DLO wraps it (EstimatorParams::hold_bend_rad)
                    kTared };  ///< a wrist re-zeroed: on the straight DLO or why not (WristTare), for the fixture's slack end, the drift (WristDrift)
  Kind kind = Kind::kStarted;
  double t_s = 0.0;
  int point_id = -1;       ///< the graph point it concerns, -1 none.
  std::string text;        ///< for a person.
};
std::string_view toString(PipelineEvent::Kind k);
/// The events that mark an estimate's course on a time plot (the console's
/// plots and the run PNGs): detected, converged, held, fixed, new contact,
/// two pegs, recovery, classified.
bool marksTheEstimate(PipelineEvent::Kind k);
/// A length in {B} [m] as mm rounded to 0.1, never -0.0: how positions are
/// shown (event texts, the console's table).
double roundedMm(double v_m);
/// A position in {B} [m] as "[x y z] mm" with roundedMm (the event texts).
std::string mmText(const Eigen::Vector3d& p_B);

/// The pipeline's events in the order they happened, with a cursor for the
/// ones not yet handed out (the engine puts each tick's into its Snapshot).
class EventLog {
 public:
  void push(PipelineEvent::Kind k, double t_s, int point_id, std::string text) {
    events_.push_back({k, t_s, point_id, std::move(text)});
  }
  const std::vector<PipelineEvent>& all() const { return events_; }
  /// The events since the last call.
  std::vector<PipelineEvent> takeNew() {
    std::vector<PipelineEvent> out(events_.begin() + static_cast<long>(taken_), events_.end());
    taken_ = events_.size();
    return out;
  }

 private:
  std::vector<PipelineEvent> events_;
  std::size_t taken_ = 0;
};

}  // namespace capstan::engine
