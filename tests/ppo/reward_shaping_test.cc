// The collapse guard: a two-state toy (one in-grid state, and the exit, which ends the episode) fed through the
// learner's whole default reward pipeline (VecNormalize -> elliptical bonus -> ShapeRewards -> GAE -> truncation).
// No episode that stays longer may be worth more than exiting at once. The literal reading fails the same check,
// which is the collapse the README analyses.
#include "ppo/reward_shaping.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "ppo/elliptical_bonus.h"
#include "ppo/gae.h"
#include "ppo/schedule.h"
#include "ppo/truncation.h"
#include "ppo/vec_normalize.h"

namespace gridppo::ppo {
namespace {

constexpr int kMaxSteps = 400;
// Stay N steps in the grid, then exit; N = kMaxSteps means never exit (the timeout truncates the episode).
const std::vector<int> kStays = {0, 1, 2, 5, 10, 20, 50, 100, 200, kMaxSteps};

struct ToyBatch {
  std::vector<int> starts;     // first row of each episode
  std::vector<int> stays;      // its N
  std::vector<float> returns;  // discounted, shaped, truncated return from each row (V = 0: a fresh critic)
};

// Three rounds of the kStays episodes in one multi-batch at update 0, where the bonus weight is largest.
ToyBatch RunToy(const std::string& preset) {
  const Config cfg = LoadConfig(preset, std::nullopt, {});
  int T = 0;
  for (int n : kStays) T += n == kMaxSteps ? kMaxSteps : n + 1;
  T *= 3;
  TrajectorySlab slab(SlabSchema{.n_steps = T, .n_envs = 1, .obs_size = 1});
  VecNormalize vecnorm(1, 1, cfg.norm, cfg.ppo.gamma);
  const BonusSlots layout = BonusLayout(cfg.oppo, 1, 7);
  EllipticalBonus bonus(64, cfg.oppo.bonus_lambda, layout.count());
  const std::vector<float> phi(64, 0.5f);  // the in-grid state's critic features, the same at every visit
  constexpr int kStay = 0, kExit = 2;      // turn left (stays), forward (onto the exit)
  std::vector<float> rewards(T);
  ToyBatch toy;
  float obs = 0, norm_obs = 0;
  vecnorm.OnReset(&obs, &norm_obs);
  int row = 0;
  for (int round = 0; round < 3; ++round) {
    for (int n : kStays) {
      toy.starts.push_back(row);
      toy.stays.push_back(n);
      const int length = n == kMaxSteps ? kMaxSteps : n + 1;
      for (int t = 0; t < length; ++t, ++row) {
        const bool exit = n != kMaxSteps && t == n;
        const bool timeout = !exit && t + 1 == kMaxSteps;
        const float raw = exit ? static_cast<float>(1.0 - 0.9 * (t + 1) / kMaxSteps) : 0.0f;  // Minigrid's reward
        const uint8_t done = exit || timeout;
        slab.episode_start[row] = t == 0;
        slab.terminated[row] = exit;
        slab.truncated[row] = timeout;
        slab.bootstrap_value[row] = 0.0f;
        slab.action[row] = exit ? kExit : kStay;
        slab.bonus[row] = static_cast<float>(bonus.Observe(layout, 0, slab.action[row], t == 0, phi.data()));
        vecnorm.OnStep(&obs, &raw, &done, &norm_obs, &rewards[row]);
      }
    }
  }
  RewardScaler scaler(1, cfg.oppo.reward_clip);
  std::vector<float> q(1, 0.0f);
  TrajectorySlab* slabs[] = {&slab};
  ShapeRewards(cfg, 0, NumUpdates(cfg), slabs, scaler, q, rewards);
  const std::vector<float> values(T, 0.0f);
  const float last_value = 0.0f;
  const uint8_t last_done = 1;
  std::vector<float> adv(T);
  toy.returns.resize(T);
  ComputeGae(T, 1, rewards.data(), values.data(), slab.episode_start.data(), &last_value, &last_done, cfg.ppo.gamma,
             /*gae_lambda=*/1.0, adv.data(), toy.returns.data());
  if (cfg.oppo.truncate) {
    TruncateOptimisticReturns(T, values.data(), static_cast<float>(OptimisticValueCap(cfg)), adv.data(),
                              toy.returns.data());
  }
  return toy;
}

TEST(CollapseGuardTest, NoLongerEpisodeIsWorthMoreThanTheExitInTheDefaultPipeline) {
  for (const std::string preset : {"phase3", "phase4", "phase4-long"}) {
    const ToyBatch toy = RunToy(preset);
    for (size_t i = 0; i < toy.starts.size(); ++i) {
      if (toy.stays[i] == 0) continue;
      const size_t exit_now = i - i % kStays.size();  // the same round's exit-at-once episode
      EXPECT_LT(toy.returns[toy.starts[i]], toy.returns[toy.starts[exit_now]])
          << preset << ": staying " << toy.stays[i] << " steps is worth more than exiting";
    }
  }
}

TEST(CollapseGuardTest, TheLiteralReadingPaysForStaying) {
  for (const std::string preset : {"phase3-literal", "phase4-literal"}) {
    const ToyBatch toy = RunToy(preset);
    // The last round's never-exit episode against the same round's exit-at-once episode.
    const size_t never = toy.starts.size() - 1, exit_now = never + 1 - kStays.size();
    EXPECT_GT(toy.returns[toy.starts[never]], toy.returns[toy.starts[exit_now]]) << preset;
  }
}

}  // namespace
}  // namespace gridppo::ppo
