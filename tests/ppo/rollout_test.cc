// The published scripts' outer loop (run.loop = "study"), step by step on a short run against a hand-written trace of
// what SB3 2.3.2 does with phase4.py: env.reset(); K collection episodes, each followed by env.reset(); learn(n_steps
// * K, reset_num_timesteps=False), whose first call alone resets (_last_obs is None), whose later calls act first
// on the _last_obs of the previous call, and whose progress_remaining restarts with every call.
// And the one-env rollout's value lane: its values and bonuses against a replay of the finished slabs.
#include "ppo/rollout.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cstring>
#include <vector>

#include "ppo/learner.h"

namespace gridppo::ppo {
namespace {

// n_steps 4, K = 2, max_steps 3 (the goal is at least 14 moves away, so every episode times out after 3 steps).
Config TinyPublishedPhase4() {
  return LoadConfig("phase4-published", std::nullopt,
                    {"ppo.n_steps=4", "ppo.batch_size=4", "env.max_steps=3", "run.total_timesteps=16",
                     "run.checkpoint_every=0"});
}

struct After {
  uint64_t episode;       // env 0's episode index: one per auto-reset and one per env.reset()
  int64_t vector_steps;   // every env step, counted or not (action sampling is keyed by it)
  double obs_count;       // VecNormalize's obs_rms count - 1e-4: one per reset obs and per step obs
  int64_t num_timesteps;  // SB3's num_timesteps: learn()'s steps only
  double lr;
};

TEST(StudyLoopTest, FollowsSb3sOrderOfOperationsStepByStep) {
  // The trace, worked by hand:
  //   it 0: reset (ep 0, +1 obs) | collect: 3 steps, timeout -> ep 1, env.reset() -> ep 2 (+4) | again -> ep 4 (+4)
  //         learn: _last_obs None -> env.reset() -> ep 5 (+1)
  //         update 0: ep 5 x3 -> ep 6, ep 6 x1 (+4), progress 1 - 4/8 = 0.5  -> lr 2.5e-4 * 0.75
  //         update 1: ep 6 x2 -> ep 7, ep 7 x2 (+4), progress 1 - 8/8 = 0    -> lr 2.5e-4 * 0.5
  //   it 1: reset -> ep 8 (+1) | collect -> ep 9, reset -> ep 10 (+4) | -> ep 12 (+4) | no learn reset
  //         update 2: acts on update 1's last obs while the env is at ep 12; ep 12 x3 -> ep 13, ep 13 x1 (+4),
  //                   progress 1 - 12/16 = 0.25 -> lr 2.5e-4 * 0.625
  //         update 3: ep 13 x2 -> ep 14, ep 14 x2 (+4), progress 0 -> lr 2.5e-4 * 0.5
  const std::vector<After> want = {{6, 10, 14, 4, 1.875e-4},
                                   {7, 14, 18, 8, 1.25e-4},
                                   {13, 24, 31, 12, 1.5625e-4},
                                   {14, 28, 35, 16, 1.25e-4}};
  const Config cfg = TinyPublishedPhase4();
  Learner learner(cfg);
  ASSERT_EQ(learner.num_updates(), 4);
  std::vector<float> last_obs_of_update_1;
  uint8_t last_start_of_update_1 = 2;
  for (int u = 0; u < 4; ++u) {
    learner.RunUpdate();
    const After& w = want[u];
    Rollout& ro = learner.rollout();
    EXPECT_EQ(ro.env().episode_index(0), w.episode) << "update " << u;
    EXPECT_EQ(ro.vector_steps(), w.vector_steps) << "update " << u;
    EXPECT_NEAR(learner.vecnorm().obs_rms().count() - 1e-4, w.obs_count, 1e-9) << "update " << u;
    EXPECT_EQ(learner.num_timesteps(), w.num_timesteps) << "update " << u;
    EXPECT_DOUBLE_EQ(learner.diagnostics().at("train/learning_rate"), w.lr) << "update " << u;
    const TrajectorySlab& slab = learner.slab(0);
    // Episodes time out at their step 3: row 2 of updates 0 and 2 (fresh episodes), row 1 of updates 1 and 3.
    for (int t = 0; t < 4; ++t) {
      EXPECT_EQ(slab.truncated[t], t == (u % 2 == 0 ? 2 : 1)) << "update " << u << " row " << t;
    }
    if (u == 0) {
      EXPECT_EQ(slab.episode_start[0], 1);  // learn()'s reset
    }
    if (u == 1) {
      last_obs_of_update_1 = slab.last_obs;
      last_start_of_update_1 = slab.last_episode_start[0];
    }
    if (u == 2) {
      // _last_obs carry-over: the first action of the second learn() call is chosen on the obs that ended the first
      // one (normalized with the statistics of that time), not on the env's freshly reset obs.
      EXPECT_EQ(std::vector<float>(slab.obs.begin(), slab.obs.begin() + slab.schema.obs_size), last_obs_of_update_1);
      EXPECT_EQ(slab.episode_start[0], last_start_of_update_1);
      EXPECT_EQ(slab.episode_start[0], 0);  // update 1 ended mid-episode
    }
  }
  EXPECT_TRUE(learner.Done());
}

TEST(StudyLoopTest, CollectionEpisodesTrainNothing) {
  // Against the same config in one learn() call: the same initial weights, and after the collection loop the
  // weights are still those (the update follows it), while VecNormalize and the step counter have moved on.
  const Config cfg = TinyPublishedPhase4();
  Learner published(cfg);
  Config plain = cfg;
  plain.run.loop = RunLoop::kLearn;
  Learner learn(plain);
  auto weights = [](const Learner& l) { return std::vector<float>(l.net().params().begin(), l.net().params().end()); };
  EXPECT_EQ(weights(published), weights(learn));
  published.rollout().StudyReset(true);
  Policy policy(published.net(), cfg.norm);
  policy.Set(published.net().params(), published.vecnorm());
  published.rollout().StudyEpisode(policy);
  EXPECT_EQ(weights(published), weights(learn));
  EXPECT_EQ(published.rollout().vector_steps(), 3);
  EXPECT_NEAR(published.vecnorm().obs_rms().count() - 1e-4, 5, 1e-9);  // the reset obs, 3 steps, env.reset()
  EXPECT_EQ(published.rollout().env().episode_index(0), 2u);
}

struct LaneRun {
  std::vector<float> values, bonuses, log_probs;
  std::vector<uint8_t> actions;
};

// Two slabs of one update of phase 3's shape (one env, the shared state-action bonus), on `threads` threads; each
// row's value and bonus are checked against the value branch and a fresh EllipticalBonus replayed over the slabs.
LaneRun CollectAndReplay(const Config& cfg, int threads) {
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
  const nn::ActorCritic net(PolicyConfig(cfg), static_cast<uint64_t>(cfg.run.seed));
  VecNormalize vecnorm(cfg.env.ObsSize(), 1, cfg.norm, cfg.ppo.gamma);
  Rollout rollout(cfg, net, vecnorm);
  rollout.Reset();
  rollout.BeginUpdate();
  Policy policy(net, cfg.norm);
  policy.Set(net.params(), vecnorm);
  const int T = cfg.ppo.n_steps, obs = cfg.env.ObsSize(), phi_dim = cfg.policy.vf.back();
  const BonusSlots slots = BonusLayout(cfg.oppo, 1, net.config().n_actions);
  EllipticalBonus replay(phi_dim, cfg.oppo.bonus_lambda, slots.count());
  nn::InferenceWorkspace ws;
  nn::Matrix logits(net.config().n_actions, T), values(1, T), latent(phi_dim, T);
  LaneRun run;
  int timeouts = 0;
  for (int k = 0; k < 2; ++k) {
    TrajectorySlab slab(SlabSchema{.n_steps = T, .n_envs = 1, .obs_size = obs});
    std::vector<float> rewards(slab.transitions());
    rollout.CollectInline(policy, 0, slab, rewards);
    net.Infer(policy.weights(), nn::ConstMatrixMap(slab.obs.data(), obs, T), ws, logits, values, latent);
    for (int t = 0; t < T; ++t) {
      EXPECT_EQ(slab.value[t], values(0, t)) << "slab " << k << " row " << t;
      const auto b = static_cast<float>(replay.Observe(slots, 0, slab.action[t], slab.episode_start[t] != 0,
                                                       latent.col(t).data()));
      EXPECT_EQ(slab.bonus[t], b) << "slab " << k << " row " << t;
      timeouts += slab.truncated[t];
    }
    run.values.insert(run.values.end(), slab.value.begin(), slab.value.end());
    run.bonuses.insert(run.bonuses.end(), slab.bonus.begin(), slab.bonus.end());
    run.log_probs.insert(run.log_probs.end(), slab.log_prob.begin(), slab.log_prob.end());
    run.actions.insert(run.actions.end(), slab.action.begin(), slab.action.end());
  }
  EXPECT_GT(timeouts, 0) << "no timeout: the bootstraps beside the lane went untested";
  return run;
}

TEST(RolloutTest, ValueLaneGivesEveryRowTheValueAndBonusOfAReplayOnOneAndTwoThreads) {
  // 300 rows (two full passes of the lane and a part), episodes of at most 40 steps.
  const Config cfg = LoadConfig("phase3", std::nullopt,
                                {"ppo.n_steps=300", "ppo.batch_size=100", "env.max_steps=40", "run.seed=5"});
  const LaneRun one = CollectAndReplay(cfg, 1);
  const LaneRun two = CollectAndReplay(cfg, 2);
  const auto same_bits = [](const std::vector<float>& a, const std::vector<float>& b) {
    return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
  };
  EXPECT_TRUE(same_bits(one.values, two.values));
  EXPECT_TRUE(same_bits(one.bonuses, two.bonuses));
  EXPECT_TRUE(same_bits(one.log_probs, two.log_probs));
  EXPECT_EQ(one.actions, two.actions);
}

}  // namespace
}  // namespace gridppo::ppo
