// The learner's reward pipeline after VecNormalize: K slabs' VecNormalize-scaled rewards [K][n_steps][n_envs] ->
// OPPO+ reward terms in time order -> SB3's timeout bootstrap -> the rewards GAE reads.
//
//   reward_scale: clip(r, +-reward_clip) / running reward std        (the literal reading only)
//   bonus study:  + beta_u * std(rewards of the multi-batch), one shift for every transition   (literal only)
//   bonus elliptical: + beta_u * slab.bonus                           (the theory's optimism, shrinks with density)
//   q_reward:     q = r + gamma * q_prev; r += q                      (literal only)
//   timeout:      r = r + gamma * V(terminal obs) where truncated and not terminated
//
// Truncation of the optimistic targets happens after GAE (ppo/truncation.h). The learner and the collapse guard
// test both call this one function, so the test sees exactly what training sees.
//
// Threading: pure function of its arguments; the caller owns scaler and q.
#pragma once

#include <cstdint>
#include <span>

#include "ppo/trajectory_slab.h"
#include "ppo/config.h"
#include "ppo/rank_moments.h"
#include "ppo/reward_scaling.h"

namespace gridppo::ppo {

// rewards: [slabs.size()][n_steps][n_envs]; q: [n_envs], the q_reward carried between updates (episode scope).
// ranks: data-parallel only (else nullptr): the study bonus's reward std is then the whole multi-batch's over every
// rank (a collective, so every rank calls ShapeRewards at the same point).
void ShapeRewards(const Config& cfg, std::int64_t update, std::int64_t num_updates,
                  std::span<TrajectorySlab* const> slabs, RewardScaler& scaler, std::span<float> q,
                  std::span<float> rewards, RankMoments* ranks = nullptr);

}  // namespace gridppo::ppo
