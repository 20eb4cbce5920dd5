// IQM and bootstrap intervals against hand-computed values (scipy's trim_mean(0.25) convention).
#include "tools/interval_estimates.h"

#include <gtest/gtest.h>

namespace gridppo::tools {
namespace {

TEST(IntervalEstimatesTest, IqmTrimsAQuarterFromEachEnd) {
  EXPECT_DOUBLE_EQ(InterquartileMean({5, 1, 3, 100, 2}), (2 + 3 + 5) / 3.0);     // n = 5 trims 1 each side
  EXPECT_DOUBLE_EQ(InterquartileMean({1, 2, 3, 4, 5, 6, 7, 8}), (3 + 4 + 5 + 6) / 4.0);
  EXPECT_DOUBLE_EQ(InterquartileMean({7, 9, 8}), 8.0);                           // n = 3 trims nothing
  EXPECT_THROW(InterquartileMean({}), std::invalid_argument);
}

TEST(IntervalEstimatesTest, BootstrapIntervalBracketsTheIqmAndIsReproducible) {
  const std::vector<double> scores = {72.9, 73.6, 78.7, 79.3, 80.3, 81.9};
  const IntervalEstimate a = BootstrapIqm(scores, 2000, 7);
  const IntervalEstimate b = BootstrapIqm(scores, 2000, 7);
  EXPECT_EQ(a.low, b.low);
  EXPECT_EQ(a.high, b.high);
  EXPECT_LE(a.low, a.iqm);
  EXPECT_GE(a.high, a.iqm);
  EXPECT_GE(a.low, 72.9);
  EXPECT_LE(a.high, 81.9);
  const IntervalEstimate constant = BootstrapIqm({4, 4, 4, 4});
  EXPECT_EQ(constant.low, 4);
  EXPECT_EQ(constant.high, 4);
}

}  // namespace
}  // namespace gridppo::tools
