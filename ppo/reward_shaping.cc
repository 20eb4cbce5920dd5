// OPPO+ reward terms and the timeout bootstrap, in the learner's order.
#include "ppo/reward_shaping.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "ppo/gae.h"
#include "ppo/schedule.h"

namespace gridppo::ppo {

void ShapeRewards(const Config& cfg, std::int64_t update, std::int64_t num_updates,
                  std::span<TrajectorySlab* const> slabs, RewardScaler& scaler, std::span<float> q,
                  std::span<float> rewards, RankMoments* ranks) {
  const int multi_batch = static_cast<int>(slabs.size());
  const int n_envs = slabs[0]->schema.n_envs;
  const size_t per_slab = slabs[0]->transitions();
  const size_t samples = rewards.size();
  assert(samples == per_slab * slabs.size() && q.size() == static_cast<size_t>(n_envs));
  const OppoSection& op = cfg.oppo;
  if (op.reward_scale) {
    for (size_t row = 0; row < samples; row += n_envs) scaler.Scale(&rewards[row], &rewards[row]);
  }
  const double beta = BonusBeta(op.beta0, update, num_updates);
  if (op.bonus == BonusKind::kStudy) {
    // The paper's bonus: beta_u * std(rewards of this multi-batch), the same shift for every transition.
    double var = 0;
    if (ranks != nullptr) {
      ranks->Gather(rewards.data(), static_cast<int>(samples));
      var = ranks->var()[0];
    } else {
      double mean = 0;
      for (float r : rewards) mean += r;
      mean /= static_cast<double>(samples);
      for (float r : rewards) var += (r - mean) * (r - mean);
      var /= static_cast<double>(samples);
    }
    const float shift = static_cast<float>(beta * std::sqrt(var));
    for (float& r : rewards) r += shift;
  } else if (op.bonus == BonusKind::kElliptical) {
    for (int k = 0; k < multi_batch; ++k) {
      const float* b = slabs[k]->bonus.data();
      for (size_t i = 0; i < per_slab; ++i) rewards[k * per_slab + i] += static_cast<float>(beta) * b[i];
    }
  }
  if (op.q_reward) {
    // q_t = r_t + gamma * q_{t-1}, added to r_t; reset at episode starts ("episode") or only per update.
    const float gamma = static_cast<float>(cfg.ppo.gamma);
    if (op.q_reward_scope == QRewardScope::kMultiBatch) std::fill(q.begin(), q.end(), 0.0f);
    for (int k = 0; k < multi_batch; ++k) {
      const TrajectorySlab& slab = *slabs[k];
      for (size_t i = 0; i < per_slab; ++i) {
        const int env = static_cast<int>(i % n_envs);
        if (op.q_reward_scope == QRewardScope::kEpisode && slab.episode_start[i]) q[env] = 0.0f;
        float& r = rewards[k * per_slab + i];
        q[env] = r + gamma * q[env];
        r += q[env];
      }
    }
  }
  // SB3's timeout fix: a truncation that is not a termination bootstraps through the reward.
  const float gamma = static_cast<float>(cfg.ppo.gamma);
  for (int k = 0; k < multi_batch; ++k) {
    const TrajectorySlab& slab = *slabs[k];
    for (size_t i = 0; i < per_slab; ++i) {
      if (slab.truncated[i] && !slab.terminated[i]) {
        float& r = rewards[k * per_slab + i];
        r = BootstrapTimeout(r, slab.bootstrap_value[i], gamma);
      }
    }
  }
}

}  // namespace gridppo::ppo
