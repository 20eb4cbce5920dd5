// RunIdentity: which config keys make another run, and a checkpoint of another run refused whole on load.
#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string_view>
#include <variant>

#include "nn/safetensors.h"
#include "ppo/checkpoint.h"
#include "ppo/config_keys.h"
#include "temp_path.h"

namespace gridppo::ppo {
namespace {

Config Small(std::vector<std::string> extra = {}) {
  std::vector<std::string> sets = {"ppo.n_steps=64", "env.n_envs=2", "ppo.batch_size=32", "run.total_timesteps=128"};
  sets.insert(sets.end(), extra.begin(), extra.end());
  return LoadConfig("phase1", std::nullopt, sets);
}

TEST(RunIdentityTest, EveryKeyButThreadsAndTheBudgetMakesAnotherRun) {
  const RunIdentity base = IdentityOf(Small());
  EXPECT_EQ(base.seed, 0);  // phase1's seed
  EXPECT_EQ(IdentityOf(Small({"run.threads=1"})), base);
  EXPECT_NE(IdentityOf(Small({"ppo.lr=5e-5"})), base);
  EXPECT_NE(IdentityOf(Small({"ppo.lr_floor=1e-6"})), base);
  EXPECT_NE(IdentityOf(Small({"run.seed=2"})), base);
  EXPECT_EQ(IdentityOf(Small({"run.total_timesteps=256"})), base);  // a resume may train on to a new budget
  EXPECT_NE(IdentityOf(Small({"env.wall_prob=0.2"})).config_hash, base.config_hash);
  // config.toml round trip: the identity of the file a run writes is the run's.
  Config back;
  ApplyToml(back, ToToml(Small()), "config.toml");
  EXPECT_EQ(IdentityOf(back), base);
}

// Every registered key, changed from phase1's value, changes the identity, except the two a resume may change: a
// key added to the registry is in the identity unless it is named here. (ppo.lr_rollbacks alone changes it too: the
// same rates with one more halving counted were other rates before it.)
TEST(RunIdentityTest, TheRegistryHasNoKeyOutsideTheIdentity) {
  const Config base_cfg = Small();
  const RunIdentity base = IdentityOf(base_cfg);
  const std::set<std::string_view> exempt = {"run.threads", "run.total_timesteps"};
  for (const KeySpec& spec : ConfigKeys()) {
    SCOPED_TRACE(std::string(spec.key));
    Config c = base_cfg;
    KeyValue v = spec.get(c);
    if (auto* b = std::get_if<bool>(&v)) {
      *b = !*b;
    } else if (auto* i = std::get_if<std::int64_t>(&v)) {  // an enum's value is its index into choices
      const auto n = static_cast<std::int64_t>(spec.choices.size());
      *i = spec.type == KeyType::kEnum ? (*i + 1) % n : (*i < spec.type_max ? *i + 1 : *i - 1);
    } else if (auto* d = std::get_if<double>(&v)) {
      *d = *d == 0 ? 0.5 : *d * 0.75;
    } else if (auto* str = std::get_if<std::string>(&v)) {
      *str += "x";
    } else if (auto* list = std::get_if<std::vector<std::int64_t>>(&v)) {
      list->push_back(8);
    }
    spec.set(c, v);
    ASSERT_NE(FormatKeyValue(spec, spec.get(c)), FormatKeyValue(spec, spec.get(base_cfg))) << "not changed";
    if (exempt.contains(spec.key)) {
      EXPECT_EQ(IdentityOf(c), base);
    } else {
      EXPECT_NE(IdentityOf(c), base);
    }
  }
}

// A rollback's halved rates, counted in ppo.lr_rollbacks, are the same run; the same rates without the count are
// another one (reproduce and resume then refuse them).
TEST(RunIdentityTest, RollbackHalvingsAreTheSameRun) {
  const Config c = Small({"ppo.lr=4e-4", "ppo.lr_floor=2e-5"});
  EXPECT_EQ(IdentityOf(Small({"ppo.lr=1e-4", "ppo.lr_floor=5e-6", "ppo.lr_rollbacks=2"})), IdentityOf(c));
  EXPECT_NE(IdentityOf(Small({"ppo.lr=1e-4", "ppo.lr_floor=5e-6"})), IdentityOf(c));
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
