// OPPO+ truncation of the optimistic lambda-returns to [0, v_max].
#include "ppo/truncation.h"

#include <algorithm>

namespace gridppo::ppo {

double OptimisticValueCap(const Config& cfg) { return cfg.norm.norm_reward ? cfg.norm.clip_reward : 1.0; }

size_t TruncateOptimisticReturns(size_t n, const float* values, float v_max, float* advantages, float* returns) {
  size_t clamped = 0;
  for (size_t i = 0; i < n; ++i) {
    const float r = std::clamp(returns[i], 0.0f, v_max);
    if (r == returns[i]) continue;
    returns[i] = r;
    advantages[i] = r - values[i];
    ++clamped;
  }
  return clamped;
}

}  // namespace gridppo::ppo
