#include "app/rt_check.h"

#include "app/realtime.h"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <sys/mman.h>
#include <thread>
#include <vector>

namespace capstan::app {
namespace {

using Clock = std::chrono::steady_clock;

double msSince(Clock::time_point t0) { return std::chrono::duration<double, std::milli>(Clock::now() - t0).count(); }

// A fixed amount of arithmetic the compiler cannot drop.
double spin(long iterations) {
  volatile double acc = 0.0;
  for (long k = 0; k < iterations; ++k) acc = acc + static_cast<double>(k) * 1e-9;
  return acc;
}

// Iterations for work_ms on this machine: the fastest of a few trials, so a
// stall during calibration does not shrink the work.
long calibrate(double work_ms) {
  const long trial = 200000;
  double best_ms = 1e9;
  for (int i = 0; i < 5; ++i) {
    const auto t0 = Clock::now();
    spin(trial);
    best_ms = std::min(best_ms, msSince(t0));
  }
  return std::max(1L, static_cast<long>(trial * work_ms / std::max(best_ms, 1e-6)));
}

}  // namespace

RtCheckResult runRtCheck(double duration_s, double rate_hz, double work_ms) {
  RtCheckResult r;
  const double period_ms = 1e3 / rate_hz;
  std::vector<double> work;
  work.reserve(static_cast<std::size_t>(duration_s * rate_hz) + 16);
  std::thread t([&] {
    r.realtime = makeRealtime(pthread_self());  // as the console's engine thread
    r.memory_locked = lockMemory();
    const long iterations = calibrate(work_ms);
    const auto period = std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double, std::milli>(period_ms));
    const auto start = Clock::now();
    auto next = start;
    while (std::chrono::duration<double>(next - start).count() < duration_s) {
      next += period;
      std::this_thread::sleep_until(next);
      const double late_ms = msSince(next);
      r.wake_worst_ms = std::max(r.wake_worst_ms, late_ms);
      if (late_ms > 0.25 * period_ms) ++r.wake_late;
      const auto t0 = Clock::now();
      spin(iterations);
      const double ms = msSince(t0);
      work.push_back(ms);
      if (ms > period_ms) ++r.work_over_period;
      if (ms > 0.5 * period_ms) ++r.work_over_half;
      r.work_worst_ms = std::max(r.work_worst_ms, ms);
      const auto now = Clock::now();
      if (now > next + period) {  // fell behind: do not try to catch up, count what was passed over
        r.periods_skipped += static_cast<long>((now - next) / period);
        next = now;
      }
    }
    if (r.memory_locked) munlockall();
  });
  t.join();
  r.periods = static_cast<long>(work.size());
  if (!work.empty()) {
    std::nth_element(work.begin(), work.begin() + static_cast<long>(work.size() / 2), work.end());
    r.work_median_ms = work[work.size() / 2];
  }
  return r;
}

int rtCheck(double duration_s, double rate_hz) {
  const double work_ms = 0.25;  // about what an engine tick costs with the simulated cell
  std::printf("rt-check: %.0f s at %.0f Hz, %.2f ms of fixed work a period\n", duration_s, rate_hz, work_ms);
  const RtCheckResult r = runRtCheck(duration_s, rate_hz, work_ms);
  std::printf("  thread: %s, memory %s\n", r.realtime ? "SCHED_FIFO 20" : "normal priority (no CAP_SYS_NICE?)",
              r.memory_locked ? "locked" : "not locked");
  if (r.periods_skipped > 0) std::printf("  %ld periods passed over after a stall\n", r.periods_skipped);
  std::printf("  %ld periods; work median %.3f ms, worst %.2f ms; over half the period %ld, over the period %ld\n",
              r.periods, r.work_median_ms, r.work_worst_ms, r.work_over_half, r.work_over_period);
  std::printf("  wake-up: worst %.2f ms late, %ld more than a quarter period late\n", r.wake_worst_ms, r.wake_late);
  if (r.work_over_period > 0) {
    std::printf("  this machine stretched a fixed %.2f ms of work past the %.1f ms period %ld times: the engine will\n"
                "  miss deadlines here whatever it does (a VM's steal, SMIs, power management). On the cell's PC use\n"
                "  a PREEMPT_RT kernel, an isolated core and no power saving.\n",
                work_ms, 1e3 / rate_hz, r.work_over_period);
    return 1;
  }
  std::printf("  no period's work outlasted the period\n");
  return 0;
}

}  // namespace capstan::app
