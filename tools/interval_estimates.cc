// IQM and its stratified (single-task) percentile bootstrap, with a counter-based resampler.
#include "tools/interval_estimates.h"

#include <Random123/philox.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ppo/random_stream.h"

namespace gridppo::tools {

double InterquartileMean(std::vector<double> s) {
  if (s.empty()) throw std::invalid_argument("IQM of no scores");
  std::sort(s.begin(), s.end());
  const size_t cut = s.size() / 4;
  double sum = 0;
  for (size_t i = cut; i < s.size() - cut; ++i) sum += s[i];
  return sum / static_cast<double>(s.size() - 2 * cut);
}

IntervalEstimate BootstrapIqm(const std::vector<double>& scores, int resamples, uint64_t seed) {
  IntervalEstimate e;
  e.iqm = InterquartileMean(scores);
  const size_t n = scores.size();
  std::vector<double> iqms, sample(n);
  iqms.reserve(resamples);
  r123::Philox4x64 rng;
  for (int b = 0; b < resamples; ++b) {
    for (size_t i = 0; i < n; ++i) {
      const uint64_t w = rng({{0x1b007u, static_cast<uint64_t>(b), i, 0}}, {{seed, 0}})[0];
      sample[i] = scores[static_cast<size_t>(ppo::MulShift(w, n))];
    }
    iqms.push_back(InterquartileMean(sample));
  }
  std::sort(iqms.begin(), iqms.end());
  auto pct = [&](double q) {
    const double pos = q * (iqms.size() - 1);
    const size_t lo = static_cast<size_t>(std::floor(pos));
    const size_t hi = std::min(lo + 1, iqms.size() - 1);
    return iqms[lo] + (pos - lo) * (iqms[hi] - iqms[lo]);
  };
  e.low = pct(0.025);
  e.high = pct(0.975);
  return e;
}

}  // namespace gridppo::tools
