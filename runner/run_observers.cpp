#include "runner/run_observers.h"

#include <cmath>

namespace capstan::runner {

void ErrorTrace::onSnapshot(const engine::Snapshot& s) {
  const Eigen::Vector3d err = scorer_.activeErrorMm(s);
  const bool scored = s.estimate.valid && s.estimate.converged;
  out_.push_back({s.t_s, scored ? err.x() : std::nan(""), scored ? err.y() : std::nan(""),
                  scored ? err.z() : std::nan("")});
}

}  // namespace capstan::runner
