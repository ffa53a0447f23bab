#pragma once

#include <cstdlib>
#include <string>
#include <sys/stat.h>
#include <unistd.h>

namespace capstan::app {

/// Qt wants XDG_RUNTIME_DIR and warns on every start without it (root
/// shells and CI have none): a private /tmp/runtime-<uid> (0700), as Qt's
/// own fallback, set before the first Qt application.
inline void ensureXdgRuntimeDir() {
  if (std::getenv("XDG_RUNTIME_DIR") != nullptr) return;
  const std::string dir = "/tmp/runtime-" + std::to_string(getuid());
  struct stat st {};
  if (mkdir(dir.c_str(), 0700) != 0 && (stat(dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode) || st.st_uid != getuid())) {
    return;  // not ours: leave it to Qt's warning
  }
  chmod(dir.c_str(), 0700);
  setenv("XDG_RUNTIME_DIR", dir.c_str(), 0);
}

}  // namespace capstan::app
