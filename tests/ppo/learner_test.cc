// Learner end to end: a tiny run learns, the first minibatch's ratio is exactly 1, results do not depend on the
// thread count, multi-batch updates hold the policy fixed, and a resumed run ends bit-identical to an uninterrupted
// one (phase 1 and phase 4 shapes on small budgets).
#include "ppo/learner.h"
#include "trained_checkpoint.h"

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "nn/precision.h"
#include "ppo/checkpoint.h"
#include "ppo/evaluate.h"

namespace gridppo::ppo {
namespace {

using test::TempPath;

Config TinyEmptyGrid() {
  return LoadConfig("phase1", std::nullopt,
                    std::vector<std::string>{"env.size=5", "env.wall_prob=0", "env.n_envs=16", "ppo.n_steps=64",
                                             "ppo.batch_size=256", "ppo.n_epochs=4", "ppo.lr=1e-3",
                                             "run.total_timesteps=16384", "run.seed=3"});
}

// CheckTrainable, the front-ends' check before they touch a run directory, refuses what the learner's constructor
// refuses (the one function behind both), without allocating: the split over ranks, the elliptical bonus on several
// ranks in sync mode, the async lag, and a rollout larger than any memory.
TEST(LearnerTest, CheckTrainableRefusesWhatTheLearnerRefuses) {
  const auto refusal = [](const Config& cfg, int ranks) -> std::string {
    try {
      CheckTrainable(cfg, ranks);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(refusal(TinyEmptyGrid(), 1), "");
  EXPECT_EQ(refusal(TinyEmptyGrid(), 2), "");
  EXPECT_NE(refusal(TinyEmptyGrid(), 3).find("env.n_envs = 16 cannot be split over 3 ranks"), std::string::npos);
  EXPECT_NE(refusal(LoadConfig("phase3", std::nullopt, {"env.n_envs=4"}), 2)
                .find("oppo.bonus = \"elliptical\" with run.mode = \"sync\""),
            std::string::npos);
  Config lagless = TinyEmptyGrid();
  lagless.run.mode = RunMode::kAsync;
  lagless.run.max_policy_lag = 0;
  EXPECT_NE(refusal(lagless, 1).find("run.max_policy_lag must be >= 1"), std::string::npos);
  const Config huge = LoadConfig("phase1", std::nullopt,
                                 {"env.n_envs=65536", "ppo.n_steps=16384", "ppo.batch_size=65536"});
  EXPECT_NE(refusal(huge, 1).find("env.n_envs * ppo.n_steps = 65536 * 16384"), std::string::npos);
  EXPECT_THROW(Learner learner(huge, nullptr), ConfigError);  // the constructor's own check, before it allocates
}

TEST(LearnerTest, TinyRunSolvesAnEmptyFiveByFiveGrid) {
  const Config cfg = TinyEmptyGrid();
  Learner learner(cfg);
  while (!learner.Done()) learner.RunUpdate();
  EXPECT_EQ(learner.num_timesteps(), 16384);
  EvalOptions eo;
  eo.episodes = 500;
  eo.seed = static_cast<uint64_t>(EvalSeed(cfg));
  const EvalResult r = Evaluate(learner.net(), learner.net().params(), learner.vecnorm(), cfg.env, eo);
  EXPECT_GE(r.success_rate, 0.95);
  EXPECT_EQ(r.episodes, 500);
  EXPECT_DOUBLE_EQ(r.solvable_fraction, 1.0);
}

TEST(LearnerTest, RatioIsExactlyOneOnTheFirstMinibatchOfEveryUpdate) {
  // 300 envs = two inference blocks of different widths, minibatches of 64: the rollout's and the update's forward
  // passes must still agree to the bit.
  Config cfg = LoadConfig("phase1", std::nullopt,
                          std::vector<std::string>{"env.n_envs=300", "ppo.n_steps=16", "run.total_timesteps=14400"});
  Learner learner(cfg);
  while (!learner.Done()) {
    learner.RunUpdate();
    EXPECT_EQ(learner.first_minibatch_ratio_deviation(), 0.0) << "update " << learner.update();
  }
  Config single = LoadConfig("phase1", std::nullopt, std::vector<std::string>{"run.total_timesteps=4096"});
  Learner one_env(single);
  while (!one_env.Done()) {
    one_env.RunUpdate();
    EXPECT_EQ(one_env.first_minibatch_ratio_deviation(), 0.0) << "update " << one_env.update();
  }
}

// The update's net skips the input rows that are zero in all of its K slabs (nn/input_rows.h). In DoorKey with raw
// obs and slabs of 16 steps, which rows are live changes from slab to slab (a door's state is nonzero only while a
// door is in view), and a row live in any slab must not be skipped: the first minibatch draws from every slab, so
// its ratio is exactly 1 only if the update's forward saw every nonzero row the rollout's did.
TEST(LearnerTest, RatioIsExactlyOneWhenTheSlabsOfAnUpdateSeeDifferentRows) {
  Config cfg = LoadConfig("doorkey8-ppo", std::nullopt,
                          std::vector<std::string>{"env.n_envs=1", "ppo.n_steps=16", "ppo.batch_size=16",
                                                   "oppo.multi_batch=4", "norm.norm_obs=false",
                                                   "run.total_timesteps=3200", "run.seed=4"});
  Learner learner(cfg);
  int skipping = 0;
  std::set<int> counts;
  while (!learner.Done()) {
    learner.RunUpdate();
    EXPECT_EQ(learner.first_minibatch_ratio_deviation(), 0.0) << "update " << learner.update();
    skipping += learner.input_rows().count() < cfg.env.ObsSize() ? 1 : 0;
    counts.insert(learner.input_rows().count());
  }
  if (!nn::kInputRowsExact) {
    EXPECT_EQ(skipping, 0) << "a build whose backward has no fixed order skips nothing";
    return;
  }
  EXPECT_EQ(skipping, learner.update()) << "every update skips the rows no slab uses";
  EXPECT_GT(counts.size(), 1u) << "the live rows should change between updates in this config";
}

// In bf16 the learner converts the update's obs to pair words once (PrepareTrainingObs) and the minibatches gather
// those: the first minibatch's ratio is exactly 1 only if every gathered column holds the words of the very obs the
// rollout's Infer acted on (floats, converted inside the product), over K slabs of several envs each.
TEST(LearnerTest, Bf16RatioIsExactlyOneOnObsPairedOncePerUpdate) {
  if (!nn::CpuHasBf16()) GTEST_SKIP() << "this CPU lacks AVX512_BF16: bf16 training cannot run here";
  Config cfg = LoadConfig("phase3", std::nullopt,
                          std::vector<std::string>{"env.n_envs=3", "ppo.n_steps=16", "ppo.batch_size=24",
                                                   "nn.precision=bf16", "run.total_timesteps=1920", "run.seed=5"});
  ASSERT_GT(cfg.oppo.multi_batch, 1);
  Learner learner(cfg);
  while (!learner.Done()) {
    learner.RunUpdate();
    EXPECT_EQ(learner.first_minibatch_ratio_deviation(), 0.0) << "update " << learner.update();
  }
  EXPECT_EQ(learner.update(), 10);
}

TEST(LearnerTest, SameSeedGivesIdenticalCheckpointBytesWithOneAndTwoThreads) {
  // 3 shards of 200 columns: the update's shards run on both threads (phase 1's own 2 shards, and 1, below).
  const Config cfg = LoadConfig(
      "phase1", std::nullopt,
      std::vector<std::string>{"env.n_envs=600", "ppo.n_steps=8", "ppo.batch_size=600", "ppo.n_epochs=2",
                               "ppo.shards=3", "run.total_timesteps=14400", "run.seed=11"});
  const std::string one = TrainAndCheckpoint(cfg, 1, "t1.safetensors");
  const std::string two = TrainAndCheckpoint(cfg, 2, "t2.safetensors");
  ASSERT_GT(one.size(), 100000u);
  EXPECT_TRUE(one == two) << "checkpoints differ between 1 and 2 threads";
  Config other = cfg;
  other.run.seed = 12;
  EXPECT_FALSE(TrainAndCheckpoint(other, 2, "t3.safetensors") == two) << "the seed changes nothing";
  for (const int shards : {1, 2}) {
    Config c = cfg;
    c.ppo.shards = shards;
    const std::string name = "s" + std::to_string(shards);
    const std::string s1 = TrainAndCheckpoint(c, 1, name + "t1.safetensors");
    EXPECT_TRUE(s1 == TrainAndCheckpoint(c, 2, name + "t2.safetensors"))
        << "checkpoints differ between 1 and 2 threads with " << shards << " shards";
    // The shard count is part of the config: it moves the float summation order, so the bytes.
    EXPECT_FALSE(s1 == one) << shards << " shards train bit-identically to 3";
  }
}

TEST(LearnerTest, MultiBatchTrainsOnTheUnionOfKRolloutsWithOnePolicyVersion) {
  const Config cfg = LoadConfig("phase1", std::nullopt,
                                std::vector<std::string>{"env.n_envs=4", "ppo.n_steps=32", "ppo.batch_size=64",
                                                         "oppo.multi_batch=3", "run.total_timesteps=1152"});
  Learner learner(cfg);
  EXPECT_EQ(learner.update_size(), 3u * 32 * 4);
  EXPECT_EQ(learner.num_updates(), 3);
  while (!learner.Done()) {
    learner.RunUpdate();
    const uint32_t version = static_cast<uint32_t>(learner.update() - 1);
    for (int k = 0; k < 3; ++k) {
      for (uint32_t v : learner.slab(k).policy_version) ASSERT_EQ(v, version) << "slab " << k;
    }
  }
  EXPECT_EQ(learner.num_timesteps(), 3 * 384);
  // (3 slabs * 128) / 64 = 6 minibatches per epoch, 10 epochs: train/n_updates counts epochs as SB3 does.
  EXPECT_EQ(learner.n_gradient_epochs(), 3 * 10);
}

// Runs `cfg` to the end, once straight through and once stopped after `stop_after` updates, checkpointed, rebuilt
// from the checkpoint and continued; the two final checkpoints must be byte-identical.
void ExpectResumeIsBitExact(const Config& cfg, int stop_after, const std::string& name) {
  Learner straight(cfg);
  while (!straight.Done()) straight.RunUpdate();
  const std::string a = TempPath(name + "_a");
  SaveCheckpoint(a, straight);

  const std::string mid = TempPath(name + "_mid");
  {
    Learner first(cfg);
    for (int u = 0; u < stop_after; ++u) first.RunUpdate();
    SaveCheckpoint(mid, first);
  }
  Learner resumed(CheckpointConfig(mid));
  LoadCheckpoint(mid, resumed);
  EXPECT_EQ(resumed.update(), stop_after);
  while (!resumed.Done()) resumed.RunUpdate();
  const std::string b = TempPath(name + "_b");
  SaveCheckpoint(b, resumed);
  EXPECT_TRUE(RunStateBytes(a) == RunStateBytes(b)) << name << ": resumed run differs from the uninterrupted one";
  for (const auto& p : {a, b, mid}) std::filesystem::remove(p);
}

TEST(LearnerTest, ResumeIsBitExactForAPhaseOneRun) {
  ExpectResumeIsBitExact(
      LoadConfig("phase1", std::nullopt, std::vector<std::string>{"ppo.n_steps=256", "run.total_timesteps=2048"}), 3,
      "phase1");
}

TEST(LearnerTest, ResumeIsBitExactForAPhaseFourRun) {
  ExpectResumeIsBitExact(LoadConfig("phase4", std::nullopt,
                                    std::vector<std::string>{"ppo.n_steps=512", "run.total_timesteps=4096"}),
                         2, "phase4");
}

TEST(LearnerTest, ResumeIsBitExactWithTheEpisodeScopedEllipticalBonus) {
  ExpectResumeIsBitExact(
      LoadConfig("phase4", std::nullopt,
                 std::vector<std::string>{"ppo.n_steps=256", "env.n_envs=2", "oppo.bonus_scope=episode",
                                          "run.total_timesteps=2048"}),
      2, "phase4e");
}

TEST(LearnerTest, CheckpointOfAnotherShapeIsRejected) {
  const Config cfg = LoadConfig("phase1", std::nullopt, std::vector<std::string>{"run.total_timesteps=2048"});
  Learner learner(cfg);
  const std::string path = TempPath("shape");
  SaveCheckpoint(path, learner);
  Config wider = cfg;
  wider.policy.pi = {32, 32};
  Learner other(wider);
  try {
    LoadCheckpoint(path, other);
    FAIL() << "loaded a checkpoint of another shape";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("mlp_extractor.policy_net.0.weight"), std::string::npos) << e.what();
  }
  std::filesystem::remove(path);
}

TEST(EvaluateTest, ResultsDoNotDependOnTheThreadCount) {
  const Config cfg = LoadConfig("phase1", std::nullopt, std::vector<std::string>{"run.total_timesteps=2048"});
  Learner learner(cfg);
  learner.RunUpdate();
  EvalOptions eo;
  eo.episodes = 700;
  eo.deterministic = false;
  eo.seed = 99;
  EvalResult r1, r2;
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
    r1 = Evaluate(learner.net(), learner.net().params(), learner.vecnorm(), cfg.env, eo);
  }
  {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 2);
    r2 = Evaluate(learner.net(), learner.net().params(), learner.vecnorm(), cfg.env, eo);
  }
  EXPECT_EQ(r1.episodes, 700);
  EXPECT_EQ(r1.mean_steps, r2.mean_steps);
  EXPECT_EQ(r1.success_rate, r2.success_rate);
  EXPECT_EQ(r1.optimality_ratio, r2.optimality_ratio);
  EXPECT_GT(r1.solvable_fraction, 0.98);  // 0.125% of layouts are unsolvable (BFS over 100k layouts)
}

TEST(EvaluateTest, StudyProtocolSumsNormalizedRewardsAndSamples) {
  const Config cfg = LoadConfig("phase1", std::nullopt, std::vector<std::string>{"run.total_timesteps=2048"});
  Learner learner(cfg);
  EvalOptions eo;
  eo.episodes = 128;
  eo.study_protocol = true;
  eo.seed = 5;
  const EvalResult r = Evaluate(learner.net(), learner.net().params(), learner.vecnorm(), cfg.env, eo);
  EXPECT_TRUE(r.study_protocol);
  EXPECT_FALSE(r.deterministic);
  EXPECT_EQ(r.episodes, 128);
  EXPECT_TRUE(std::isfinite(r.study_avg_reward));
  // Only goal entries are rewarded, so the normalized sum is zero exactly when no episode succeeded.
  EXPECT_EQ(r.study_avg_reward > 0, r.success_rate > 0);
}

}  // namespace
}  // namespace gridppo::ppo
