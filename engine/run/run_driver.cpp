#include "engine/run/run_driver.h"

#include <algorithm>

namespace capstan::engine {

void RunDriver::removeObserver(RunObserver& observer) {
  observers_.erase(std::remove(observers_.begin(), observers_.end(), &observer), observers_.end());
}

const Snapshot& RunDriver::tick() {
  const Snapshot& s = engine_.tick(backend_);
  for (RunObserver* o : observers_) o->onSnapshot(s);
  return s;
}

}  // namespace capstan::engine
