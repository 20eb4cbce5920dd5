// OPPO+ reward scaling: clip in float32, stats and division in float64, result rounded to float32.
#include "ppo/reward_scaling.h"

#include <algorithm>
#include <cassert>
#include <cmath>

namespace gridppo::ppo {

RewardScaler::RewardScaler(int n_envs, double reward_clip)
    : n_envs_(n_envs), clip_(static_cast<float>(reward_clip)), rms_(1), clipped_(static_cast<size_t>(n_envs)) {
  assert(n_envs >= 1 && reward_clip > 0);
}

void RewardScaler::Scale(const float* rewards, float* out) {
  for (int e = 0; e < n_envs_; ++e) clipped_[e] = static_cast<double>(std::clamp(rewards[e], -clip_, clip_));
  if (training_ && merge_) {
    merge_->Update(rms_, clipped_.data(), n_envs_);
  } else if (training_) {
    rms_.Update(clipped_.data(), n_envs_, 1);
  }
  const double denom = std::sqrt(rms_.var()[0]) + kStdEpsilon;
  for (int e = 0; e < n_envs_; ++e) out[e] = static_cast<float>(clipped_[e] / denom);
}

void RewardScaler::ScaleFrozen(const float* rewards, float* out, int n) const {
  const double denom = std::sqrt(rms_.var()[0]) + kStdEpsilon;
  for (int e = 0; e < n; ++e) out[e] = static_cast<float>(std::clamp(rewards[e], -clip_, clip_) / denom);
}

}  // namespace gridppo::ppo
