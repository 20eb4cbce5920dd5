// A CRC-valid checkpoint whose values are out of their domain (NaN or infinite floats, negative variances,
// second moments, lengths or times, an Adam step past 2^53) is refused on load, naming the file and the tensor,
// by the learner (resume, rollback) and by LoadPolicy (eval, render), before anything is restored.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "nn/safetensors.h"
#include "ppo/checkpoint.h"

namespace gridppo::ppo {
namespace {

Config Small() {
  return LoadConfig("phase1", std::nullopt,
                    {"ppo.n_steps=64", "env.n_envs=4", "ppo.batch_size=64", "run.total_timesteps=1024",
                     "env.max_steps=20"});
}

// The file rewritten (with a fresh CRC) with element `at` of tensor `name` set to `value`, and the metadata `set`.
template <typename T>
void Poison(const std::string& path, const std::string& name, size_t at, T value,
            const std::map<std::string, std::string>& set = {}) {
  const nn::SafetensorsFile f = nn::SafetensorsFile::Read(path);
  std::vector<std::vector<unsigned char>> keep;
  std::vector<nn::TensorToWrite> tensors;
  keep.reserve(f.entries().size());
  for (const auto& [n, e] : f.entries()) {
    std::vector<unsigned char> bytes(e.end - e.begin);
    switch (e.dtype) {
      case nn::DType::kF32: std::memcpy(bytes.data(), f.Get<float>(n).data(), bytes.size()); break;
      case nn::DType::kF64: std::memcpy(bytes.data(), f.Get<double>(n).data(), bytes.size()); break;
      case nn::DType::kI32: std::memcpy(bytes.data(), f.Get<std::int32_t>(n).data(), bytes.size()); break;
      case nn::DType::kI64: std::memcpy(bytes.data(), f.Get<std::int64_t>(n).data(), bytes.size()); break;
      case nn::DType::kU8: std::memcpy(bytes.data(), f.Get<std::uint8_t>(n).data(), bytes.size()); break;
      case nn::DType::kU64: std::memcpy(bytes.data(), f.Get<std::uint64_t>(n).data(), bytes.size()); break;
    }
    if (n == name) {
      ASSERT_EQ(e.dtype, nn::DTypeOf<T>());
      ASSERT_LT((at + 1) * sizeof(T), bytes.size() + 1);
      std::memcpy(bytes.data() + at * sizeof(T), &value, sizeof(T));
    }
    keep.push_back(std::move(bytes));
    tensors.push_back({n, e.dtype, e.shape, keep.back().data()});
  }
  std::map<std::string, std::string> metadata = f.metadata();
  metadata.erase("crc32");
  metadata.erase("format");
  for (const auto& [k, v] : set) metadata[k] = v;
  nn::WriteSafetensors(path, tensors, metadata);
}

class CheckpointDomainTest : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = testing::TempDir() + "gridppo_domain_" + std::to_string(getpid()) + ".safetensors";
    Learner learner(Small());
    while (learner.episodes().lengths().empty()) learner.RunUpdate();
    SaveCheckpoint(path_, learner);
  }
  void TearDown() override { std::filesystem::remove(path_); }

  // Loading the poisoned file fails with `<path>: <tensor><message>`, and leaves a fresh learner untouched.
  void ExpectRefused(const std::string& tensor, const std::string& message, bool policy) {
    SCOPED_TRACE(tensor);
    const std::string want = path_ + ": " + tensor + message;
    Learner fresh(Small());
    try {
      LoadCheckpoint(path_, fresh);
      ADD_FAILURE() << "accepted";
    } catch (const nn::CheckpointError& e) {
      EXPECT_EQ(std::string(e.what()), want);
    }
    EXPECT_EQ(fresh.update(), 0);
    if (policy) {
      try {
        LoadPolicy(path_);
        ADD_FAILURE() << "LoadPolicy accepted";
      } catch (const nn::CheckpointError& e) {
        EXPECT_EQ(std::string(e.what()), want);
      }
    }
  }
  std::string path_;
};

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

TEST_F(CheckpointDomainTest, NonFiniteWeightsAndStatisticsAreRefused) {
  Poison<float>(path_, "action_net.bias", 2, static_cast<float>(kNaN));
  ExpectRefused("action_net.bias", "[2] = nan is not finite", true);
}

TEST_F(CheckpointDomainTest, InfiniteObsMeanIsRefused) {
  Poison<double>(path_, "vecnorm.obs_mean", 0, kInf);
  ExpectRefused("vecnorm.obs_mean", "[0] = inf is not finite", true);
}

TEST_F(CheckpointDomainTest, NegativeObsVarIsRefusedByName) {
  Poison<double>(path_, "vecnorm.obs_var", 5, -1.0);
  ExpectRefused("vecnorm.obs_var", "[5] = -1 must be >= 0", true);
}

TEST_F(CheckpointDomainTest, NaNRolloutObsIsRefused) {
  Poison<float>(path_, "rollout.obs", 3, static_cast<float>(kNaN));
  ExpectRefused("rollout.obs", "[3] = nan is not finite", false);
}

TEST_F(CheckpointDomainTest, NegativeSecondMomentIsRefused) {
  Poison<float>(path_, "adam.exp_avg_sq.action_net.weight", 1, -0.5f);
  ExpectRefused("adam.exp_avg_sq.action_net.weight", "[1] = -0.5 must be >= 0", false);
}

TEST_F(CheckpointDomainTest, AnAdamStepPastTwoToThe53IsRefused) {
  Poison<std::int64_t>(path_, "adam.step", 0, std::numeric_limits<std::int64_t>::max());
  ExpectRefused("adam.step", "[0] = 9223372036854775807 is outside 0..9007199254740992", false);
}

TEST_F(CheckpointDomainTest, NegativeEpisodeLengthsAndNaNReturnsAreRefused) {
  Poison<std::int32_t>(path_, "episodes.lengths", 0, -3);
  ExpectRefused("episodes.lengths", "[0] = -3 is negative", false);
}

TEST_F(CheckpointDomainTest, NaNEpisodeReturnsAreRefused) {
  Poison<double>(path_, "episodes.returns", 0, kNaN);
  ExpectRefused("episodes.returns", "[0] = nan is not finite", false);
}

TEST_F(CheckpointDomainTest, NaNOrNegativeTrainSecondsAreRefused) {
  Poison<double>(path_, "learner.seconds", 0, kNaN);
  ExpectRefused("learner.seconds", "[0] = nan is not finite", false);
  Poison<double>(path_, "learner.seconds", 1, -2.0);
  ExpectRefused("learner.seconds", "[0] = nan is not finite", false);  // the first bad value is named
}

TEST_F(CheckpointDomainTest, NegativeTrainSecondsAreRefused) {
  Poison<double>(path_, "learner.seconds", 1, -2.0);
  ExpectRefused("learner.seconds", "[1] = -2 must be >= 0", false);
}

TEST_F(CheckpointDomainTest, ARankCountThatIsNoCountIsRefusedAsSuch) {
  // "-1" was read as -1 ranks and the message said "use mpirun -np -1"; "2x" was read as 2.
  for (const std::string text : {"-1", "0", "2x", " 2", "99999999999"}) {
    SCOPED_TRACE(text);
    Poison<float>(path_, "", 0, 0.0f, {{kRanksMetadata, text}});
    Learner fresh(Small());
    try {
      LoadCheckpoint(path_, fresh);
      ADD_FAILURE() << "accepted";
    } catch (const nn::CheckpointError& e) {
      EXPECT_EQ(std::string(e.what()), path_ + ": metadata 'data_parallel_ranks' is '" + text +
                                           "', not a rank count (a whole number, 1 or more)");
    }
  }
}

}  // namespace
}  // namespace gridppo::ppo
