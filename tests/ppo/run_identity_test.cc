// RunIdentity: which config keys make another run, and a checkpoint of another run refused whole on load.
#include <gtest/gtest.h>

#include <filesystem>

#include "nn/safetensors.h"
#include "ppo/checkpoint.h"
#include "temp_path.h"

namespace gridppo::ppo {
namespace {

Config Small(std::vector<std::string> extra = {}) {
  std::vector<std::string> sets = {"ppo.n_steps=64", "env.n_envs=2", "ppo.batch_size=32", "run.total_timesteps=128"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return LoadConfig("phase1", std::nullopt, sets);
}

TEST(RunIdentityTest, EveryKeyButThreadsTheBudgetAndTheRollbackRatesMakesAnotherRun) {
  const RunIdentity base = IdentityOf(Small());
  EXPECT_EQ(base.seed, 0);  // phase1's seed
  EXPECT_EQ(IdentityOf(Small({"run.threads=1"})), base);
  EXPECT_EQ(IdentityOf(Small({"ppo.lr=5e-5", "ppo.lr_floor=1e-6"})), base);
  EXPECT_NE(IdentityOf(Small({"run.seed=2"})), base);
  EXPECT_EQ(IdentityOf(Small({"run.total_timesteps=256"})), base);  // a resume may train on to a new budget
  EXPECT_NE(IdentityOf(Small({"env.wall_prob=0.2"})).config_hash, base.config_hash);
  // config.toml round trip: the identity of the file a run writes is the run's.
  Config back;
  ApplyToml(back, ToToml(Small()), "config.toml");
  EXPECT_EQ(IdentityOf(back), base);
}

TEST(RunIdentityTest, ALearnerRefusesAnotherRunsCheckpointAndTheTimesComeBack) {
  const std::string path = test::TempPath("run_identity");
  {
    Learner a(Small({"run.seed=2"}));
    a.RunUpdate();
    a.set_train_seconds(12.5);
    SaveCheckpoint(path, a);
  }
  const CheckpointProgress p = ReadCheckpointProgress(path);
  EXPECT_EQ(p.identity, IdentityOf(Small({"run.seed=2"})));
  EXPECT_EQ(p.update, 1);
  EXPECT_EQ(p.timesteps, 128);
  EXPECT_EQ(p.train_seconds, 12.5);
  Learner same(Small({"run.seed=2", "run.threads=1"}));
  LoadCheckpoint(path, same);
  EXPECT_EQ(same.train_seconds(), 12.5);
  Learner other(Small());
  try {
    LoadCheckpoint(path, other);
    ADD_FAILURE() << "another run's checkpoint was loaded";
  } catch (const nn::CheckpointError& e) {
    EXPECT_EQ(std::string(e.what()), path + ": run.identity is " + Describe(IdentityOf(Small({"run.seed=2"}))) +
                                         ", but the run's config has " + Describe(IdentityOf(Small())) +
                                         ": the checkpoint is another run's");
  }
  EXPECT_EQ(other.update(), 0) << "a refused checkpoint was partly restored";
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace gridppo::ppo
