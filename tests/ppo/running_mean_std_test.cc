// RunningMeanStd: the merge formula by hand, and numpy's summation order (row by row for several columns,
// pairwise for one column) on values where the order changes the result.
#include "ppo/running_mean_std.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace gridppo::ppo {
namespace {

TEST(RunningMeanStdTest, StartsAtSb3Prior) {
  RunningMeanStd rms(3);
  EXPECT_EQ(rms.mean(), std::vector<double>(3, 0.0));
  EXPECT_EQ(rms.var(), std::vector<double>(3, 1.0));
  EXPECT_EQ(rms.count(), 1e-4);
}

TEST(RunningMeanStdTest, MergeByHand) {
  RunningMeanStd rms(1);
  const double batch[2] = {1.0, 3.0};  // mean 2, population var 1
  rms.Update(batch, 2, 1);
  EXPECT_DOUBLE_EQ(rms.mean()[0], 2.0 * 2 / 2.0001);
  EXPECT_DOUBLE_EQ(rms.var()[0], (1e-4 * 1 + 1.0 * 2 + 4.0 * 1e-4 * 2 / 2.0001) / 2.0001);
  EXPECT_EQ(rms.count(), 2.0001);
}

TEST(RunningMeanStdTest, OneColumnIsSummedPairwiseLikeNumpy) {
  // 2^53 followed by eight 1s: a running sum never leaves 2^53 (each +1 ties to even), numpy's pairwise sum
  // ((2^53+1)+(1+1)) + ((1+1)+(1+1)) + 1 = 2^53 + 8.
  const double big = 9007199254740992.0;
  std::vector<double> batch(9, 1.0);
  batch[0] = big;
  RunningMeanStd rms(1);
  rms.Update(batch.data(), 9, 1);
  const double bm = (big + 8.0) / 9.0;
  EXPECT_EQ(rms.mean()[0], 0.0 + (bm - 0.0) * 9.0 / (1e-4 + 9.0));
}

TEST(RunningMeanStdTest, SeveralColumnsAreSummedRowByRow) {
  // The same nine values down a column of a two-column batch: numpy adds row after row, which stays at 2^53.
  const float big = 16777216.0f;  // 2^24: float32's version of the same tie
  std::vector<float> batch(18, 1.0f);
  batch[0] = big;
  RunningMeanStd rms(2);
  rms.Update(batch.data(), 9, 2);
  const double bm = static_cast<double>(static_cast<float>(big / 9.0f));
  EXPECT_EQ(rms.mean()[0], 0.0 + (bm - 0.0) * 9.0 / (1e-4 + 9.0));
  EXPECT_EQ(rms.mean()[1], 0.0 + (1.0 - 0.0) * 9.0 / (1e-4 + 9.0));
}

TEST(RunningMeanStdTest, OneRowMergesItsValuesWithZeroVariance) {
  // numpy's moments of one row are the row itself (divided by 1) and 0: the one-row update must be that merge, bit
  // for bit, step after step (the study's single env updates its obs statistics so on every rollout step).
  RunningMeanStd one(5), merged(5);
  for (int step = 0; step < 40; ++step) {
    float row[5];
    double mean[5], var[5];
    for (int d = 0; d < 5; ++d) {
      row[d] = d == 2 ? 0.0f : static_cast<float>(step % 7) / 3.0f - static_cast<float>(d) * 1.7f;
      mean[d] = static_cast<double>(row[d]);
      var[d] = 0.0;
    }
    one.Update(row, 1, 5);
    merged.UpdateFromMoments(mean, var, 1.0);
    for (int d = 0; d < 5; ++d) {
      ASSERT_EQ(one.mean()[d], merged.mean()[d]) << "step " << step << " dim " << d;
      ASSERT_EQ(one.var()[d], merged.var()[d]) << "step " << step << " dim " << d;
    }
    ASSERT_EQ(one.count(), merged.count());
  }
}

TEST(RunningMeanStdTest, SetStateChecksSizes) {
  RunningMeanStd rms(2);
  const double mean[2] = {1, 2}, var[2] = {3, 4};
  rms.SetState(mean, var, 5.0);
  EXPECT_EQ(rms.var()[1], 4.0);
  EXPECT_EQ(rms.count(), 5.0);
  EXPECT_THROW(rms.SetState(std::span<const double>(mean, 1), var, 5.0), std::invalid_argument);
  EXPECT_THROW(rms.SetState(mean, var, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace gridppo::ppo
