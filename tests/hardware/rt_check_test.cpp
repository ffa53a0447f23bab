// The machine check behind `capstan-run rt-check`: it paces a fixed amount of
// work at the rate asked and measures it. Whether this machine stalls is not
// asserted (that is what it reports); that it measures is.
#include "app/rt_check.h"

#include <gtest/gtest.h>

namespace capstan::app {
namespace {

TEST(RtCheck, PacesTheFixedWorkAtTheRateAndMeasuresIt) {
  const RtCheckResult r = runRtCheck(1.0, 250.0, 0.2);
  // 250 in a second: the ones run and the ones a stall passed over (a loaded
  // VM can stall the thread tens of ms; how often is what rt-check reports).
  EXPECT_LE(r.periods, 251);
  EXPECT_GE(r.periods, 1);
  EXPECT_NEAR(static_cast<double>(r.periods + r.periods_skipped), 250.0, 2.0);
  EXPECT_GT(r.work_median_ms, 0.05);  // calibrated to 0.2 ms
  EXPECT_LT(r.work_median_ms, 1.0);
  EXPECT_GE(r.work_worst_ms, r.work_median_ms);
  EXPECT_LE(r.work_over_period, r.work_over_half);
  EXPECT_GE(r.wake_worst_ms, 0.0);
}

TEST(RtCheck, ARateOfFiftyHertzGivesFiftyPeriodsASecond) {
  const RtCheckResult r = runRtCheck(0.5, 50.0, 0.1);
  EXPECT_LE(r.periods, 26);
  EXPECT_GE(r.periods + r.periods_skipped, 24);
  EXPECT_LE(r.periods + r.periods_skipped, 26);
}

}  // namespace
}  // namespace capstan::app
