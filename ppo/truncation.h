// OPPO+'s truncation of optimistic estimates: GAE's lambda-returns (the optimistic Q-estimates, since the bonus is in
// the reward) and advantages [n] -> returns clamped to [0, v_max], advantages re-derived where a return moved.
//
// The theory (Zhong & Zhang 2023) sets Q_h = min(phi^T w + beta ||phi||_{Lambda^-1}, H - h + 1)^+: the optimism
// bonus may raise an estimate only up to the largest return any policy can get. Here rewards are >= 0 and an episode
// pays at most one goal reward, so that bound is the largest single (normalized) reward: norm.clip_reward with
// reward normalization, else 1. Only clamped entries change (advantage = f32(return - value)); the others keep
// their bits, so with no bonus the update is the same computation as without truncation.
//
// Threading: pure function.
#pragma once

#include <cstddef>

#include "ppo/config.h"

namespace gridppo::ppo {

// The upper bound of an optimistic return: see above.
double OptimisticValueCap(const Config& cfg);

// Returns the number of clamped entries.
size_t TruncateOptimisticReturns(size_t n, const float* values, float v_max, float* advantages, float* returns);

}  // namespace gridppo::ppo
