// The evaluation's metric on one contact: mean |p_hat - p_true| per axis over
// the scored window, p_true the mean contacted point over that window; and
// the running-mean reading beside it.
#include "eval/contact_scorer.h"

#include <gtest/gtest.h>

namespace capstan::eval {
namespace {

TEST(ContactScore, WindowTruthIsTheMeanContactedPointOverTheScoredTicks) {
  ContactScore rec;
  // The estimate sits still at x = 1 mm while the contacted point slides
  // from 0 to 2 mm: against its window mean (1 mm) the error is zero.
  for (int k = 0; k <= 20; ++k) {
    rec.scored_estimates_B.push_back(Eigen::Vector3d(1e-3, 0.0, 0.0));
    rec.window_truth_sum_m += Eigen::Vector3d(k * 1e-4, 2e-3, 0.0);
    ++rec.window_truth_samples;
  }
  const Eigen::Vector3d e = rec.windowMeanAbsErrorM();
  EXPECT_NEAR(e.x(), 0.0, 1e-12);
  EXPECT_NEAR(e.y(), 2e-3, 1e-12);  // the estimate is 2 mm off in y all along
  EXPECT_NEAR(e.z(), 0.0, 1e-12);
}

TEST(ContactScore, AbsoluteErrorsDoNotCancel) {
  ContactScore rec;
  rec.scored_estimates_B = {Eigen::Vector3d(-1e-3, 0, 0), Eigen::Vector3d(1e-3, 0, 0)};
  rec.window_truth_sum_m = Eigen::Vector3d::Zero();
  rec.window_truth_samples = 2;
  EXPECT_NEAR(rec.windowMeanAbsErrorM().x(), 1e-3, 1e-12);
}

TEST(ContactScore, NoSamplesIsMinusOneNotZero) {
  ContactScore rec;
  EXPECT_EQ(rec.windowMeanAbsErrorM(), Eigen::Vector3d::Constant(-1.0));
  EXPECT_EQ(rec.runningMeanAbsErrorM(), Eigen::Vector3d::Constant(-1.0));
  rec.scored_estimates_B.push_back(Eigen::Vector3d::Zero());  // estimated, but the truth never touched
  EXPECT_EQ(rec.windowMeanAbsErrorM(), Eigen::Vector3d::Constant(-1.0));
  rec.error_sum_m = Eigen::Vector3d(3e-3, 0, 0);
  rec.error_samples = 3;
  EXPECT_NEAR(rec.runningMeanAbsErrorM().x(), 1e-3, 1e-12);
}

}  // namespace
}  // namespace capstan::eval
