// The config's integer formulas at their limits: the budget rounded up to whole updates, the per-update size, the
// async ring, the eval seed, and the rollout storage against the free memory. Each overflow or shortage is a
// ConfigError naming the keys (UBSan in CI runs these paths: no signed overflow may happen on the way).
#include <gtest/gtest.h>

#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "nn/input_rows.h"
#include "ppo/config.h"
#include "ppo/learner.h"
#include "ppo/memory_budget.h"

namespace gridppo::ppo {
namespace {

constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();

std::string LoadError(const std::vector<std::string>& sets) {
  try {
    LoadConfig("", std::nullopt, sets);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(ConfigOverflow, TheBudgetRoundedUpToWholeUpdatesMustFit) {
  // 2^63 - 1 steps of 2048-step updates: ceil(total / 2048) * 2048 = 2^63, one past the largest int64.
  EXPECT_EQ(LoadError({"run.total_timesteps=" + std::to_string(kMax), "ppo.n_steps=2048"}),
            "run.total_timesteps rounded up to whole updates of n_steps * n_envs * multi_batch overflows a 64-bit "
            "integer (got 9223372036854775807 and 2048)");
  // The largest budget that does fit is rounded exactly, with no wrap to 0 updates on the way.
  const Config c = LoadConfig("", std::nullopt, {"run.total_timesteps=" + std::to_string(kMax - 2047),
                                                 "ppo.n_steps=2048", "ppo.batch_size=64"});
  EXPECT_EQ(NumUpdates(c), (std::int64_t{1} << 52) - 1);
  EXPECT_EQ(TrainedTimesteps(c), kMax - 2047);
  // Any budget of one-step updates fits.
  const Config one = LoadConfig("", std::nullopt, {"run.total_timesteps=" + std::to_string(kMax), "ppo.n_steps=1",
                                                   "ppo.batch_size=1", "ppo.normalize_advantage=false"});
  EXPECT_EQ(NumUpdates(one), kMax);
  EXPECT_EQ(TrainedTimesteps(one), kMax);
}

TEST(ConfigOverflow, PerUpdateSizeAndAsyncRingAreBounded) {
  EXPECT_EQ(LoadError({"ppo.n_steps=16777216", "env.n_envs=65536", "oppo.multi_batch=1024"}),
            "n_steps * n_envs * multi_batch must be <= 2147483647 (got 1125899906842624)");
  EXPECT_EQ(LoadError({"run.max_policy_lag=2147483647"}),
            "(run.max_policy_lag + 1) * oppo.multi_batch must be <= 2147483647 (got 2147483647 and 1)");
  EXPECT_EQ(LoadError({"run.max_policy_lag=2097152", "oppo.multi_batch=1024", "ppo.batch_size=64"}),
            "(run.max_policy_lag + 1) * oppo.multi_batch must be <= 2147483647 (got 2097152 and 1024)");
}

TEST(ConfigOverflow, EvalSeedAndTypedOutOfRangeIntegers) {
  EXPECT_EQ(LoadError({"run.seed=" + std::to_string(kMax)}),
            "run.seed + run.eval_seed_offset must be <= 9223372036854775807 (got 9223372036854775807 and "
            "4294967296)");
  // Beyond 64 bits: the value as typed, not the double it would round to (1e20).
  EXPECT_EQ(LoadError({"run.seed=99999999999999999999"}),
            "run.seed must be <= 9223372036854775807 (got 99999999999999999999)");
  EXPECT_EQ(LoadError({"run.total_timesteps=-99999999999999999999"}),
            "run.total_timesteps must be >= 1 (got -99999999999999999999)");
  EXPECT_EQ(LoadError({"run.threads=99999999999999999999"}),
            "run.threads must be in [0, 1024] (got 99999999999999999999)");
  EXPECT_EQ(LoadError({"run.threads=1025"}), "run.threads must be in [0, 1024] (got 1025)");
}

TEST(MemoryBudget, RolloutStorageIsCountedFromTheSlabColumns) {
  Config c = LoadConfig("", std::nullopt, {"env.n_envs=4", "ppo.n_steps=8", "ppo.batch_size=32"});
  const std::uint64_t obs = static_cast<std::uint64_t>(c.env.ObsSize());  // 147 for the 7x7 view
  // per_sample: the learner's columns, and its copy of the obs over their live rows where it skips the others (in
  // float32; in bf16 in pair words).
  const std::uint64_t per_transition = 5 * obs + 44, per_env_end = 5 * obs + 5,
                      per_sample = 16 + (nn::kInputRowsExact ? 4 * obs : 0);
  EXPECT_EQ(RolloutBufferBytes(c), 32 * per_transition + 4 * per_env_end + 32 * per_sample);
  Config pairs = c;
  pairs.nn.precision = nn::Precision::kBf16;  // the obs copy in pair words: ceil(147 / 2) = 74 per sample
  EXPECT_EQ(RolloutBufferBytes(pairs), 32 * per_transition + 4 * per_env_end + 32 * (16 + 4 * 74));
  c.oppo.multi_batch = 3;
  EXPECT_EQ(RolloutBufferBytes(c), 3 * (32 * per_transition + 4 * per_env_end) + 96 * per_sample);
  c.run.mode = RunMode::kAsync;
  c.run.max_policy_lag = 2;  // the ring holds (2 + 1) * 3 slabs
  EXPECT_EQ(RolloutBufferBytes(c), 9 * (32 * per_transition + 4 * per_env_end) + 96 * per_sample);
}

TEST(MemoryBudget, TooLittleMemoryNamesTheKeysAndBothSizes) {
  const Config c = LoadConfig("", std::nullopt, {"env.n_envs=4", "ppo.n_steps=8", "ppo.batch_size=32"});
  const std::uint64_t need = RolloutBufferBytes(c);
  EXPECT_NO_THROW(CheckRolloutMemory(c, AvailableBytes{need, "MemAvailable"}));
  try {
    CheckRolloutMemory(c, AvailableBytes{need - 1, "MemAvailable"});
    ADD_FAILURE() << "no throw";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "env.n_envs * ppo.n_steps = 4 * 8 transitions per rollout, times oppo.multi_batch = 1 rollouts, need " +
                  std::to_string(need) + " bytes (0.0 GiB) of rollout buffers, more than the " +
                  std::to_string(need - 1) + " bytes (0.0 GiB) available (MemAvailable)");
  }
}

TEST(MemoryBudget, ALearnerTooLargeForThisMachineIsRefusedBeforeItAllocates) {
  // 2^30 transitions of 779 bytes: about 840 GB, far beyond any test machine, and valid otherwise.
  const Config c = LoadConfig("", std::nullopt, {"env.n_envs=65536", "ppo.n_steps=16384", "ppo.batch_size=65536"});
  ASSERT_TRUE(AvailableMemory().has_value());
  ASSERT_GT(RolloutBufferBytes(c), AvailableMemory()->bytes);
  try {
    Learner learner(c);
    ADD_FAILURE() << "built a learner of " << RolloutBufferBytes(c) << " bytes";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("env.n_envs * ppo.n_steps = 65536 * 16384 transitions per rollout", 0), 0u)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("available (" + AvailableMemory()->limit.substr(0, 8)), std::string::npos)
        << e.what();
  }
}

TEST(MemoryBudget, TheTightestOfMemAvailableTheAddressSpaceLimitAndTheCgroupIsTheBudget) {
  constexpr std::uint64_t kGB = 1'000'000'000;
  MemoryLimits l;
  EXPECT_FALSE(TightestLimit(l).has_value());
  l.mem_available = 10 * kGB;
  EXPECT_EQ(TightestLimit(l)->bytes, 10 * kGB);
  EXPECT_EQ(TightestLimit(l)->limit, "MemAvailable");
  // prlimit --as=2000000000 on a machine with 10 GB free: the limit less what the process maps already.
  l.address_space_limit = 2 * kGB;
  l.address_space_used = kGB / 2;
  EXPECT_EQ(TightestLimit(l)->bytes, 3 * kGB / 2);
  EXPECT_EQ(TightestLimit(l)->limit,
            "RLIMIT_AS, the address-space limit of 2000000000 bytes less the 500000000 bytes this process maps");
  l.cgroup_max = kGB;
  l.cgroup_current = kGB / 5;
  EXPECT_EQ(TightestLimit(l)->bytes, 4 * kGB / 5);
  EXPECT_EQ(TightestLimit(l)->limit,
            "the cgroup's memory.max of 1000000000 bytes less its memory.current of 200000000 bytes");
  l.cgroup_current = 2 * kGB;  // over its limit already: nothing is left
  EXPECT_EQ(TightestLimit(l)->bytes, 0u);
}

TEST(MemoryBudget, ALearnerBeyondTheAddressSpaceLimitIsRefusedNamingIt) {
  // About 1 GB of rollout buffers, under a limit of the address space this process maps now plus 256 MiB.
  const Config c = LoadConfig("", std::nullopt, {"env.n_envs=1024", "ppo.n_steps=1024", "ppo.batch_size=1024"});
  MemoryLimits l = ReadMemoryLimits();
  ASSERT_TRUE(l.mem_available.has_value());
  l.address_space_used = std::uint64_t{1} << 30;
  l.address_space_limit = *l.address_space_used + (std::uint64_t{256} << 20);
  l.cgroup_max.reset();
  try {
    CheckRolloutMemory(c, TightestLimit(l));
    ADD_FAILURE() << "no throw for " << RolloutBufferBytes(c) << " bytes";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bytes (0.2 GiB) available (RLIMIT_AS, the address-space limit of "),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace gridppo::ppo
