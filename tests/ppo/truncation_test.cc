// OPPO+ truncation: lambda-returns clamped to [0, v_max] by hand-worked values; advantages move only where a
// return moved; the cap follows the reward normalization.
#include "ppo/truncation.h"

#include <gtest/gtest.h>

#include <cstring>
#include <vector>

namespace gridppo::ppo {
namespace {

TEST(TruncationTest, ClampsReturnsToZeroAndTheCapAndRederivesThoseAdvantages) {
  const std::vector<float> values = {0.5f, 1.0f, 2.0f, -0.5f, 3.0f};
  std::vector<float> returns = {0.75f, 6.5f, -0.25f, 1.5f, 5.0f};
  std::vector<float> adv = {0.25f, 5.5f, -2.25f, 2.0f, 2.0f};
  EXPECT_EQ(TruncateOptimisticReturns(values.size(), values.data(), 5.0f, adv.data(), returns.data()), 2u);
  // 6.5 -> 5 (advantage 5 - 1 = 4), -0.25 -> 0 (advantage 0 - 2 = -2); 5.0 sits on the cap and is kept.
  EXPECT_EQ(returns, (std::vector<float>{0.75f, 5.0f, 0.0f, 1.5f, 5.0f}));
  EXPECT_EQ(adv, (std::vector<float>{0.25f, 4.0f, -2.0f, 2.0f, 2.0f}));
  // Untouched entries keep their exact bits (a non-representable advantage stays as GAE computed it).
  std::vector<float> r2 = {0.1f}, a2 = {0.1f - 0.3f};
  const std::vector<float> v2 = {0.3f};
  const float bits = a2[0];
  EXPECT_EQ(TruncateOptimisticReturns(1, v2.data(), 5.0f, a2.data(), r2.data()), 0u);
  EXPECT_EQ(std::memcmp(&a2[0], &bits, sizeof bits), 0);
}

TEST(TruncationTest, CapIsTheLargestSingleRewardTheLearnerCanSee) {
  Config cfg;
  cfg.norm.norm_reward = true;
  cfg.norm.clip_reward = 5.0;
  EXPECT_EQ(OptimisticValueCap(cfg), 5.0);  // VecNormalize clips every reward to +-5; one goal reward per episode
  cfg.norm.norm_reward = false;
  EXPECT_EQ(OptimisticValueCap(cfg), 1.0);  // Minigrid's reward 1 - 0.9 t / T is at most 1
}

}  // namespace
}  // namespace gridppo::ppo
