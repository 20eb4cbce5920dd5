// RunningMeanStd: the merge formula by hand, and numpy's summation order (row by row for several columns,
// pairwise for one column) on values where the order changes the result.
#include "ppo/running_mean_std.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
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
  // numpy's moments of one row in its float32 dtype: the mean is the row divided by 1 (the row itself), the variance
  // (x - mean)^2 divided by 1 (0, or NaN where x is infinite or NaN). The one-row update must be the merge of those,
  // bit for bit, step after step (the study's single env updates its obs statistics so on every rollout step),
  // with -0, infinite and NaN values too.
  constexpr int kDim = 8;
  RunningMeanStd one(kDim), merged(kDim);
  const auto bits = [](double v) { return std::bit_cast<std::uint64_t>(v); };
  for (int step = 0; step < 40; ++step) {
    float row[kDim];
    double mean[kDim], var[kDim];
    for (int d = 0; d < kDim; ++d) {
      row[d] = static_cast<float>(step % 7) / 3.0f - static_cast<float>(d) * 1.7f;
    }
    row[2] = step % 2 == 0 ? 0.0f : -0.0f;
    if (step == 30) row[5] = std::numeric_limits<float>::infinity();
    if (step == 35) row[6] = std::numeric_limits<float>::quiet_NaN();
    for (int d = 0; d < kDim; ++d) {
      const float m = row[d] / 1.0f, dev = row[d] - m;
      mean[d] = static_cast<double>(m);
      var[d] = static_cast<double>(dev * dev / 1.0f);
    }
    one.Update(row, 1, kDim);
    merged.UpdateFromMoments(mean, var, 1.0);
    for (int d = 0; d < kDim; ++d) {
      ASSERT_EQ(bits(one.mean()[d]), bits(merged.mean()[d])) << "step " << step << " dim " << d;
      ASSERT_EQ(bits(one.var()[d]), bits(merged.var()[d])) << "step " << step << " dim " << d;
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
