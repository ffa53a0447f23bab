#pragma once

#include <malloc.h>
#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>

namespace capstan::app {

/// The control thread's priority: SCHED_FIFO 20, when the process may have
/// it (root, or CAP_SYS_NICE and RLIMIT_RTPRIO). False otherwise.
inline bool makeRealtime(pthread_t thread) {
  sched_param sp{};
  sp.sched_priority = 20;
  return pthread_setschedparam(thread, SCHED_FIFO, &sp) == 0;
}

/// For a real-time thread: no page faults and no waiting for the address
/// space while other threads map and unmap. Locks the process's memory and
/// keeps malloc from trimming or serving large blocks by mmap. Best effort:
/// false when the lock was refused (RLIMIT_MEMLOCK).
inline bool lockMemory() {
  mallopt(M_TRIM_THRESHOLD, 256 * 1024 * 1024);
  mallopt(M_MMAP_THRESHOLD, 256 * 1024 * 1024);
  return mlockall(MCL_CURRENT | MCL_FUTURE) == 0;
}

}  // namespace capstan::app
