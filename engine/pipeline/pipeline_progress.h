#pragma once

#include <string>

namespace capstan::engine {

/// Where a pipeline run is among its phases (Section VI's order: tension,
/// re-zero the wrists, fixture check, then either the fixture's circle or the
/// search legs with their two-peg manoeuvre and routes, and the end), for an
/// operator's display; what each phase does in words is Pipeline::stateName.
struct PipelineProgress {
  enum class Phase { kNone, kTension, kTare, kFixtureCheck, kFixtureCircle, kSearch, kTwoPegs, kRoute, kDone, kFailed };
  Phase phase = Phase::kNone;
  int leg = 0;            ///< the search leg under way, 1-based (0 outside the search).
  int legs = 0;           ///< the search's legs (0 outside the search).
  double fraction = 0.0;  ///< of the whole run, 0 to 1, by phase (not by time).
};

/// The phase in a word or two ("search", "fixture check", ...).
const char* toString(PipelineProgress::Phase p);

}  // namespace capstan::engine
