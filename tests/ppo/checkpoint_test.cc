// LoadPolicy: a checkpoint's network and frozen statistics without a learner evaluate exactly as the learner that
// wrote it; a foreign file is refused.
#include "ppo/checkpoint.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>

#include "ppo/trainer.h"

namespace gridppo::ppo {
namespace {

TEST(LoadPolicyTest, EvaluatesExactlyAsTheLearnerThatWroteIt) {
  const Config cfg = LoadConfig("phase1", std::nullopt, {"ppo.n_steps=256", "run.total_timesteps=512"});
  Learner learner(cfg);
  learner.RunUpdate();
  const std::string path = testing::TempDir() + "gridppo_load_policy_" + std::to_string(getpid()) + ".safetensors";
  SaveCheckpoint(path, learner);
  const LoadedPolicy p = LoadPolicy(path);
  EXPECT_TRUE(SameValues(p.config, cfg));
  EXPECT_FALSE(p.vecnorm.training());
  EvalResult c1, s1, c2, s2;
  EvaluateBoth(learner.net(), learner.vecnorm(), cfg, 200, true, c1, s1);
  EvaluateBoth(p.net, p.vecnorm, p.config, 200, true, c2, s2);
  EXPECT_EQ(c1.success_rate, c2.success_rate);
  EXPECT_EQ(c1.mean_steps, c2.mean_steps);
  EXPECT_EQ(s1.study_avg_reward, s2.study_avg_reward);
  EXPECT_EQ(s1.mean_steps, s2.mean_steps);
  std::filesystem::remove(path);
}

TEST(LoadPolicyTest, RefusesAFileThatIsNotACheckpoint) {
  const std::string path = testing::TempDir() + "gridppo_not_a_checkpoint_" + std::to_string(getpid());
  WriteRunFile(path, "not safetensors at all");
  EXPECT_THROW(LoadPolicy(path), nn::CheckpointError);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace gridppo::ppo
