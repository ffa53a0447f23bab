#include "engine/pipeline/pipeline_event.h"

#include <cmath>
#include <cstdio>

namespace capstan::engine {

std::string_view toString(PipelineEvent::Kind k) {
  using K = PipelineEvent::Kind;
  switch (k) {
    case K::kStarted: return "started";
    case K::kContactDetected: return "contact_detected";
    case K::kContactLost: return "contact_lost";
    case K::kConverged: return "converged";
    case K::kNewContact: return "new_contact";
    case K::kTwoPegs: return "two_pegs";
    case K::kFixed: return "fixed";
    case K::kClassified: return "classified";
    case K::kFixtureDetected: return "fixture_detected";
    case K::kRecovery: return "recovery";
    case K::kDone: return "done";
    case K::kFailed: return "failed";
    case K::kHeld: return "held";
    case K::kTared: return "tared";
  }
  return "?";
}

double roundedMm(double v_m) {
  const double v = std::round(v_m * 1e4) / 10.0;
  return v == 0.0 ? 0.0 : v;  // no "-0.0"
}

std::string mmText(const Eigen::Vector3d& p) {
  char buf[80];
  std::snprintf(buf, sizeof buf, "[%.1f %.1f %.1f] mm", roundedMm(p.x()), roundedMm(p.y()), roundedMm(p.z()));
  return buf;
}

bool marksTheEstimate(PipelineEvent::Kind k) {
  using K = PipelineEvent::Kind;
  return k == K::kContactDetected || k == K::kConverged || k == K::kHeld || k == K::kFixed || k == K::kNewContact ||
         k == K::kTwoPegs || k == K::kRecovery || k == K::kClassified;
}

}  // namespace capstan::engine
