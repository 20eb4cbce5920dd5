// RankMoments::Merge: per-rank (count, mean, M2) merged in rank order equal the whole batch's moments; a rank with
// no rows changes nothing. Single process (the collective itself runs in data_parallel_mpi_tests).
#include "ppo/rank_moments.h"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

namespace gridppo::ppo {
namespace {

// Rank r's part of one column of a batch: rows r*7 .. r*7+rows-1 of a skewed series.
double Value(int row) { return 1e3 + std::pow(1.37, row % 23) - 0.5 * row; }

TEST(RankMomentsTest, TheMergeInRankOrderIsTheWholeBatchsMeanAndPopulationVariance) {
  const std::vector<int> rows = {7, 0, 5, 11};  // rank 1 holds nothing
  std::vector<double> gathered;
  std::vector<double> whole;
  int row = 0;
  for (int n : rows) {
    double mean = 0, m2 = 0;
    for (int i = 0; i < n; ++i) mean += Value(row + i);
    if (n > 0) mean /= n;
    for (int i = 0; i < n; ++i) m2 += (Value(row + i) - mean) * (Value(row + i) - mean);
    for (int i = 0; i < n; ++i) whole.push_back(Value(row + i));
    row += n;
    gathered.insert(gathered.end(), {static_cast<double>(n), mean, m2});
  }
  std::vector<double> mean(1), var(1);
  const double count = RankMoments::Merge(gathered, static_cast<int>(rows.size()), 1, mean, var);
  double m = 0, v = 0;
  for (double x : whole) m += x;
  m /= static_cast<double>(whole.size());
  for (double x : whole) v += (x - m) * (x - m);
  v /= static_cast<double>(whole.size());
  EXPECT_EQ(count, 23.0);
  EXPECT_NEAR(mean[0], m, 1e-12 * std::fabs(m));
  EXPECT_NEAR(var[0], v, 1e-10 * v);
}

TEST(RankMomentsTest, OneProcessMergesItsOwnBatchIntoTheRunningStatistics) {
  auto comm = MakeSingleProcessCommunicator();
  RankMoments merge(*comm, 2);
  RunningMeanStd merged(2), direct(2);
  const std::vector<double> batch = {1, 10, 2, 20, 4, 40};  // 3 rows of 2
  merge.Update(merged, batch.data(), 3);
  direct.Update(batch.data(), 3, 2);
  for (int d = 0; d < 2; ++d) {
    EXPECT_NEAR(merged.mean()[d], direct.mean()[d], 1e-12);
    EXPECT_NEAR(merged.var()[d], direct.var()[d], 1e-12);
  }
  EXPECT_EQ(merged.count(), direct.count());
}

}  // namespace
}  // namespace gridppo::ppo
