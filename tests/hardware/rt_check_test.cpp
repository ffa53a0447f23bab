// The machine check behind `capstan-run rt-check`: it paces a fixed amount of
// work at the rate asked and measures it. Whether this machine stalls is not
// asserted (that is what it reports); that it measures is.
#include "app/rt_check.h"

#include <gtest/gtest.h>

namespace capstan::app {
namespace {

TEST(RtCheck, PacesTheFixedWorkAtTheRateAndMeasuresIt) {
  const RtCheckResult r = runRtCheck(1.0, 250.0, 0.2);
  EXPECT_GE(r.periods, 240);  // 250 in a second, less a few if the machine fell behind
  EXPECT_LE(r.periods, 251);
  EXPECT_GT(r.work_median_ms, 0.05);  // calibrated to 0.2 ms
  EXPECT_LT(r.work_median_ms, 1.0);
  EXPECT_GE(r.work_worst_ms, r.work_median_ms);
  EXPECT_LE(r.work_over_period, r.work_over_half);
  EXPECT_GE(r.wake_worst_ms, 0.0);
}

TEST(RtCheck, ARateOfFiftyHertzGivesFiftyPeriodsASecond) {
  const RtCheckResult r = runRtCheck(0.5, 50.0, 0.1);
  EXPECT_GE(r.periods, 23);
  EXPECT_LE(r.periods, 26);
}

}  // namespace
}  // namespace capstan::app
