#pragma once

namespace capstan::app {

/// What `capstan-run rt-check` measured: a fixed amount of arithmetic done
/// once a period, paced like the engine thread (SCHED_FIFO priority 20 and
/// locked memory when the process may). The work never changes, so a
/// period whose work took longer than the period is the machine's doing
/// (a hypervisor's steal, an interrupt storm, a frequency drop), not the
/// program's: no control loop can keep its deadlines on such a machine.
struct RtCheckResult {
  long periods = 0;             ///< periods whose work ran.
  long periods_skipped = 0;     ///< periods passed over after falling behind (a stall).
  bool realtime = false;        ///< SCHED_FIFO was granted.
  bool memory_locked = false;   ///< mlockall succeeded.
  double work_median_ms = 0.0;  ///< the fixed work's duration, median.
  double work_worst_ms = 0.0;
  long work_over_period = 0;    ///< periods whose work outlasted the period.
  long work_over_half = 0;      ///< periods whose work took more than half of it.
  double wake_worst_ms = 0.0;   ///< the latest wake-up after a period's start.
  long wake_late = 0;           ///< wake-ups more than a quarter period late.
};

/// Runs the check for duration_s at rate_hz with work_ms of work a period
/// (calibrated on this machine first), on a thread of its own.
RtCheckResult runRtCheck(double duration_s, double rate_hz, double work_ms);

/// `capstan-run rt-check`: runs it, prints the figures and what they mean.
/// Returns 0 when no period's work outlasted the period, 1 otherwise.
int rtCheck(double duration_s, double rate_hz);

}  // namespace capstan::app
