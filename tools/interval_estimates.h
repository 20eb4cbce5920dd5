// rliable-style aggregate of a few runs: per-run scores -> interquartile mean (IQM) -> percentile bootstrap 95% CI.
//
// IQM = the mean of the middle 50% of the sorted scores, trimming floor(n / 4) runs from each end (scipy's
// trim_mean(0.25), which rliable uses). The CI resamples the runs with replacement `resamples` times from a fixed
// seed (so reports are reproducible) and takes the 2.5th and 97.5th percentiles of the resampled IQMs.
//
// Threading: pure functions.
#pragma once

#include <cstdint>
#include <vector>

namespace gridppo::tools {

struct IntervalEstimate {
  double iqm = 0;
  double low = 0;   // 2.5th percentile of the bootstrap IQMs
  double high = 0;  // 97.5th percentile
};

double InterquartileMean(std::vector<double> scores);
IntervalEstimate BootstrapIqm(const std::vector<double>& scores, int resamples = 2000, uint64_t seed = 1);

}  // namespace gridppo::tools
