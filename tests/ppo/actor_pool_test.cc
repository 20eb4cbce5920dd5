// Asynchronous actor-learner pipeline: the actor pool's slabs (versions, continuity, every step written), the fixed
// policy lag, thread-count determinism of async training, shutdown from any state within 1 s, and a tiny async run
// that learns as well as sync. Run the *Async* and *ActorPool* tests under ThreadSanitizer too.
#include "ppo/actor_pool.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "nn/safetensors.h"
#include "ppo/checkpoint.h"
#include "ppo/evaluate.h"
#include "ppo/learner.h"
#include "trained_checkpoint.h"

namespace gridppo::ppo {
namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

Config AsyncConfig(std::vector<std::string> extra) {
  std::vector<std::string> o = {"run.mode=async", "env.n_envs=300", "ppo.n_steps=8", "ppo.batch_size=300",
                                "ppo.n_epochs=2", "run.total_timesteps=12000", "run.seed=5"};
  o.insert(o.end(), extra.begin(), extra.end());
  return LoadConfig("phase1", std::nullopt, o);
}

TEST(AsyncLearnerTest, SameSeedGivesIdenticalCheckpointBytesWithOneAndTwoThreads) {
  const Config cfg = AsyncConfig({});
  const std::string one = TrainAndCheckpoint(cfg, 1, "a1");
  const std::string two = TrainAndCheckpoint(cfg, 2, "a2");
  ASSERT_GT(one.size(), 100000u);
  EXPECT_TRUE(one == two) << "async checkpoints differ between 1 and 2 threads";
  Config sync = cfg;
  sync.run.mode = RunMode::kSync;
  EXPECT_FALSE(TrainAndCheckpoint(sync, 2, "s2") == two) << "async trained exactly like sync despite the lag";
  Config other = cfg;
  other.run.seed = 6;
  EXPECT_FALSE(TrainAndCheckpoint(other, 2, "a3") == two) << "the seed changes nothing";
}

// An async checkpoint holds the env where the last trained update left it (the resume point its last slab carries),
// not where the actors started and not where they are now; resuming from it continues that very trajectory.
TEST(AsyncLearnerTest, CheckpointHoldsTheEnvWhereTheLastTrainedUpdateEnded) {
  const Config cfg = AsyncConfig({"run.max_policy_lag=2", "oppo.multi_batch=2", "run.total_timesteps=48000"});
  Learner a(cfg);
  for (int u = 0; u < 3; ++u) a.RunUpdate();
  const std::string path = test::TempPath("resume");
  SaveCheckpoint(path, a);
  const nn::SafetensorsFile f = nn::SafetensorsFile::Read(path);
  // 3 updates x K = 2 slabs x n_steps = 8 vector steps, although the actors have run up to two updates further.
  EXPECT_EQ(f.Get<int64_t>("rollout.vector_steps")[0], 3 * 2 * 8);
  EXPECT_FALSE(f.Has("oppo.bonus_inverse"));
  Learner b(cfg);
  LoadCheckpoint(path, b);
  std::filesystem::remove(path);
  // b's actors start from the resume point: its step counts and obs are a's after update 3, not a fresh reset's.
  Learner fresh(cfg);
  const auto step_counts = [](Learner& l) {
    for (const engine::StateColumn& c : l.rollout().CheckpointState().env) {
      if (c.name == "step_count") return std::vector<std::byte>(c.bytes.begin(), c.bytes.end());
    }
    return std::vector<std::byte>();
  };
  ASSERT_FALSE(step_counts(b).empty());
  EXPECT_EQ(step_counts(b), step_counts(a));
  EXPECT_NE(step_counts(b), step_counts(fresh));
  b.RunUpdate();
  EXPECT_EQ(b.update(), 4);
}

// What an async resume replays (README "Async mode", ppo/checkpoint.h): the env from the checkpoint's resume point,
// the learner's state, and a fresh actor pool whose first L updates are collected with the checkpoint's own policy
// (version r, lag 0), then r + 1, ...: max(r, u - L). So a resume is deterministic (two resumes of one checkpoint
// end bit-identical) but not the uninterrupted run, whose updates r..r+L-1 trained on versions r-L..r-1.
TEST(AsyncLearnerTest, ResumeReplaysTheDocumentedScheduleDeterministically) {
  const Config cfg = AsyncConfig({"run.max_policy_lag=2", "run.total_timesteps=19200"});  // 8 updates of 2400 steps
  const std::string at3 = test::TempPath("async_at3");
  Learner a(cfg);
  for (int u = 0; u < 3; ++u) a.RunUpdate();
  SaveCheckpoint(at3, a);
  std::vector<uint32_t> uninterrupted;
  while (!a.Done()) {
    a.RunUpdate();
    uninterrupted.push_back(a.policy_version_min());
  }
  const std::string end_a = test::TempPath("async_end_a");
  SaveCheckpoint(end_a, a);
  const auto resume = [&](const std::string& name, std::vector<uint32_t>* versions) {
    Learner b(cfg);
    LoadCheckpoint(at3, b);
    while (!b.Done()) {
      b.RunUpdate();
      EXPECT_EQ(b.policy_version_min(), b.policy_version_max());
      versions->push_back(b.policy_version_min());
    }
    const std::string path = test::TempPath("async_" + name);
    SaveCheckpoint(path, b);
    std::string bytes = RunStateBytes(path);
    std::filesystem::remove(path);
    return bytes;
  };
  std::vector<uint32_t> v1, v2;
  const std::string b1 = resume("b1", &v1), b2 = resume("b2", &v2);
  EXPECT_TRUE(b1 == b2) << "two resumes of one async checkpoint differ";
  EXPECT_EQ(v1, (std::vector<uint32_t>{3, 3, 3, 4, 5}));
  EXPECT_EQ(v2, v1);
  EXPECT_EQ(uninterrupted, (std::vector<uint32_t>{1, 2, 3, 4, 5}));
  // The documented deviation: the resumed run is not the uninterrupted one (if this starts to hold, async resume
  // became bit-exact: update the README and this test).
  EXPECT_FALSE(b1 == RunStateBytes(end_a));
  std::filesystem::remove(at3);
  std::filesystem::remove(end_a);
}

// Every transition of update u was collected with version max(0, u - L); the lag shows up in the diagnostics.
void ExpectFixedLag(int lag, int multi_batch) {
  const Config cfg = AsyncConfig({"run.max_policy_lag=" + std::to_string(lag),
                                  "oppo.multi_batch=" + std::to_string(multi_batch), "run.total_timesteps=14400"});
  Learner learner(cfg);
  ASSERT_NE(learner.actor_pool(), nullptr);
  EXPECT_EQ(learner.actor_pool()->ring_size(), (lag + 1) * multi_batch);
  EXPECT_EQ(learner.update_size(), static_cast<size_t>(multi_batch) * 8 * 300);
  int64_t updates = 0;
  while (!learner.Done()) {
    const int64_t u = learner.update();
    learner.RunUpdate();
    ++updates;
    const uint32_t want = static_cast<uint32_t>(std::max<int64_t>(0, u - lag));
    EXPECT_EQ(learner.policy_version_min(), want) << "update " << u;
    EXPECT_EQ(learner.policy_version_max(), want) << "update " << u;
    EXPECT_EQ(learner.diagnostics().at("train/policy_lag_mean"), static_cast<double>(u - want)) << "update " << u;
    EXPECT_EQ(learner.diagnostics().at("train/policy_lag_max"), static_cast<double>(u - want)) << "update " << u;
    // The actors never run more than L updates ahead of the learner's next update: at most update() + L has its
    // policy taken (acquired_updates counts updates, so that is update() + L + 1).
    EXPECT_LE(learner.actor_pool()->acquired_updates(), learner.update() + lag + 1) << "update " << u;
  }
  EXPECT_EQ(learner.num_timesteps(), updates * multi_batch * 8 * 300);
}

TEST(AsyncLearnerTest, EveryTransitionOfUpdateUWasCollectedWithVersionUMinusLag) {
  ExpectFixedLag(1, 1);
  ExpectFixedLag(2, 1);
}

TEST(AsyncLearnerTest, MultiBatchTakesKSlabsPerUpdateWithOneVersion) {
  ExpectFixedLag(1, 3);
}

TEST(AsyncLearnerTest, SyncReportsZeroLag) {
  Config cfg = AsyncConfig({});
  cfg.run.mode = RunMode::kSync;
  Learner learner(cfg);
  EXPECT_EQ(learner.actor_pool(), nullptr);
  learner.RunUpdate();
  learner.RunUpdate();
  EXPECT_EQ(learner.diagnostics().at("train/policy_lag_mean"), 0.0);
  EXPECT_EQ(learner.diagnostics().at("train/policy_lag_max"), 0.0);
  EXPECT_EQ(learner.policy_version_min(), 1u);
}

TEST(AsyncLearnerTest, ZeroLagIsRejectedInAsyncMode) {
  try {
    Learner learner(AsyncConfig({"run.max_policy_lag=0"}));
    FAIL() << "async with max_policy_lag 0 was accepted";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "run.max_policy_lag must be >= 1 when run.mode = \"async\" (got 0)");
  }
}

TEST(AsyncLearnerTest, TinyRunSolvesAnEmptyFiveByFiveGrid) {
  // The same budget the sync learner solves to >= 95% (LearnerTest.TinyRunSolvesAnEmptyFiveByFiveGrid).
  const Config cfg = LoadConfig("phase1", std::nullopt,
                                std::vector<std::string>{"env.size=5", "env.wall_prob=0", "env.n_envs=16",
                                                         "ppo.n_steps=64", "ppo.batch_size=256", "ppo.n_epochs=4",
                                                         "ppo.lr=1e-3", "run.total_timesteps=16384", "run.seed=3",
                                                         "run.mode=async"});
  Learner learner(cfg);
  while (!learner.Done()) learner.RunUpdate();
  EXPECT_EQ(learner.num_timesteps(), 16384);
  EXPECT_EQ(learner.diagnostics().at("train/policy_lag_mean"), 1.0);
  EvalOptions eo;
  eo.episodes = 500;
  eo.seed = static_cast<uint64_t>(EvalSeed(cfg));
  const EvalResult r = Evaluate(learner.net(), learner.net().params(), learner.vecnorm(), cfg.env, eo);
  EXPECT_GE(r.success_rate, 0.95);
}

TEST(AsyncLearnerTest, FirstUpdateIsBitIdenticalToSyncWithoutObsNormalization) {
  // Update 0 is collected with version 0 in both modes. With norm_obs off the actors' normalization is the identity,
  // exactly as VecNormalize's, so the actions, the trajectory, the replayed reward normalization and the trained
  // weights must all agree with sync to the bit; update 1 differs (async trains on version 0 data again).
  Config cfg = AsyncConfig({"norm.norm_obs=false", "env.max_steps=6"});
  Learner a(cfg);
  cfg.run.mode = RunMode::kSync;
  Learner s(cfg);
  a.RunUpdate();
  s.RunUpdate();
  EXPECT_EQ(a.first_minibatch_ratio_deviation(), 0.0);
  EXPECT_EQ(a.vecnorm().ret_rms().var()[0], s.vecnorm().ret_rms().var()[0]);
  EXPECT_EQ(a.vecnorm().returns(), s.vecnorm().returns());
  EXPECT_EQ(a.episodes().returns(), s.episodes().returns());
  ASSERT_FALSE(a.episodes().empty());
  EXPECT_TRUE(std::equal(a.net().params().begin(), a.net().params().end(), s.net().params().begin()))
      << "the first async update differs from sync";
  a.RunUpdate();
  s.RunUpdate();
  EXPECT_FALSE(std::equal(a.net().params().begin(), a.net().params().end(), s.net().params().begin()));
}

// ---- The pool on its own ----

struct PoolFixture {
  explicit PoolFixture(const Config& c)
      : cfg(c),
        net(PolicyConfig(cfg), 1),
        vecnorm(cfg.env.ObsSize(), cfg.env.n_envs, cfg.norm, 0.99),
        rollout(cfg, net, vecnorm),
        policy(net, cfg.norm) {
    rollout.Reset();
    policy.Set(net.params(), vecnorm);
    pool = std::make_unique<ActorPool>(cfg, rollout, policy);
  }
  Config cfg;
  nn::ActorCritic net;
  VecNormalize vecnorm;
  Rollout rollout;
  Policy policy;
  std::unique_ptr<ActorPool> pool;
};

TEST(ActorPoolTest, SlabsAreContinuousAndCarryTheirVersion) {
  PoolFixture f(AsyncConfig({"env.n_envs=600", "ppo.n_steps=16", "env.max_steps=12"}));
  ActorPool& pool = *f.pool;
  pool.Start(0, f.policy);
  const int n_envs = 600, obs = f.cfg.env.ObsSize(), T = 16;
  std::vector<uint8_t> prev_last_raw, prev_last_start;
  int64_t episodes = 0;
  for (int64_t u = 0; u < 5; ++u) {
    TrajectorySlab* slab = pool.Acquire(u, 0);
    ASSERT_NE(slab, nullptr);
    const uint32_t want = static_cast<uint32_t>(std::max<int64_t>(0, u - 1));
    for (uint32_t v : slab->policy_version) ASSERT_EQ(v, want) << "update " << u;
    if (u > 0) {
      // Nothing lost or duplicated between slabs: each starts where the previous one ended.
      ASSERT_TRUE(std::equal(prev_last_raw.begin(), prev_last_raw.end(), slab->raw_obs.begin())) << "update " << u;
      ASSERT_TRUE(std::equal(prev_last_start.begin(), prev_last_start.end(), slab->episode_start.begin()));
    } else {
      for (int e = 0; e < n_envs; ++e) ASSERT_EQ(slab->episode_start[e], 1);
    }
    for (int t = 0; t < T; ++t) {
      for (int e = 0; e < n_envs; ++e) {
        const size_t i = slab->Index(t, e);
        const uint8_t done = slab->terminated[i] | slab->truncated[i];
        const uint8_t next_start = t + 1 < T ? slab->episode_start[slab->Index(t + 1, e)] : slab->last_episode_start[e];
        ASSERT_EQ(next_start, done);
        ASSERT_LT(slab->action[i], 7);
        ASSERT_LE(slab->log_prob[i], 0.f);
        if (done) {
          ++episodes;
          ASSERT_GE(slab->episode_length[i], 1);
          ASSERT_LE(slab->episode_length[i], 12);
        } else {
          ASSERT_EQ(slab->episode_length[i], 0);
        }
        // max_steps = 12 and no goal reached means truncation, which needs a bootstrap value.
        if (!(slab->truncated[i] && !slab->terminated[i])) {
          ASSERT_EQ(slab->bootstrap_value[i], 0.f);
        }
      }
    }
    prev_last_raw = slab->last_raw_obs;
    prev_last_start = slab->last_episode_start;
    ASSERT_EQ(prev_last_raw.size(), static_cast<size_t>(n_envs) * obs);
    pool.Release(u, 0);
    ASSERT_TRUE(pool.Publish(f.policy, static_cast<uint32_t>(u + 1)));
  }
  EXPECT_GT(episodes, n_envs * 5);  // 80 steps with 12-step episodes: at least 6 episodes per env
  pool.Stop();
}

TEST(ActorPoolTest, StopJoinsWithinOneSecondMidFilling) {
  // Large slabs so that Stop lands while blocks are stepping, and at other moments: before the first slab,
  // with the ring full and the driver waiting, with the learner holding a slab.
  for (int delay_ms : {0, 1, 3, 10, 30}) {
    for (bool hold : {false, true}) {
      PoolFixture f(AsyncConfig({"env.n_envs=1024", "ppo.n_steps=64", "ppo.batch_size=1024"}));
      f.pool->Start(0, f.policy);
      if (hold) {
        ASSERT_NE(f.pool->Acquire(0, 0), nullptr);
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
      const auto t0 = Clock::now();
      f.pool.reset();
      EXPECT_LT(SecondsSince(t0), 1.0) << "delay " << delay_ms << " ms, holding " << hold;
    }
  }
}

TEST(ActorPoolTest, PublishAndAcquireReturnOnceStopped) {
  PoolFixture f(AsyncConfig({}));
  f.pool->Start(0, f.policy);
  std::thread stopper([&] {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    f.pool->RequestStop();
  });
  // Version 5 needs the actors to reach update 5, which they cannot without the learner: only Stop ends the wait.
  EXPECT_FALSE(f.pool->Publish(f.policy, 5));
  stopper.join();
  EXPECT_EQ(f.pool->Acquire(7, 0), nullptr);
  const auto t0 = Clock::now();
  f.pool->Stop();
  EXPECT_LT(SecondsSince(t0), 1.0);
}

TEST(AsyncLearnerTest, ShutdownMidLearningJoinsWithinOneSecond) {
  for (int delay_ms : {0, 2, 7, 25, 60}) {
    auto learner = std::make_unique<Learner>(AsyncConfig({"env.n_envs=512", "ppo.n_steps=32",
                                                          "ppo.batch_size=512", "run.total_timesteps=100000000"}));
    std::thread trainer([&] {
      while (!learner->stop_requested() && !learner->Done()) learner->RunUpdate();
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    const auto t0 = Clock::now();
    learner->RequestStop();
    trainer.join();
    learner.reset();
    EXPECT_LT(SecondsSince(t0), 1.0) << "delay " << delay_ms << " ms";
  }
}

TEST(AsyncLearnerTest, DestroyingBetweenUpdatesJoinsWithinOneSecond) {
  for (int updates : {0, 1, 3}) {
    auto learner = std::make_unique<Learner>(AsyncConfig({"env.n_envs=512", "ppo.n_steps=32", "ppo.batch_size=512",
                                                          "run.max_policy_lag=2", "run.total_timesteps=65536"}));
    for (int u = 0; u < updates; ++u) learner->RunUpdate();
    const auto t0 = Clock::now();
    learner.reset();  // the actors are filling the slabs ahead, or waiting for a free one
    EXPECT_LT(SecondsSince(t0), 1.0) << "after " << updates << " updates";
  }
}

}  // namespace
}  // namespace gridppo::ppo
