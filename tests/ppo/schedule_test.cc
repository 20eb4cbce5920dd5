// Learning-rate schedules and the bonus annealing at the ends of the run.
#include "ppo/schedule.h"

#include <gtest/gtest.h>

namespace gridppo::ppo {
namespace {

TEST(ScheduleTest, ConstantIgnoresProgress) {
  EXPECT_EQ(LearningRate(LrSchedule::kConstant, 1e-4, 1e-5, 1.0), 1e-4);
  EXPECT_EQ(LearningRate(LrSchedule::kConstant, 1e-4, 1e-5, 0.0), 1e-4);
}

TEST(ScheduleTest, LinearGoesFromLr0ToZeroAndNeverBelow) {
  EXPECT_EQ(LearningRate(LrSchedule::kLinear, 3e-4, 0.0, 1.0), 3e-4);
  EXPECT_DOUBLE_EQ(LearningRate(LrSchedule::kLinear, 3e-4, 0.0, 0.25), 7.5e-5);
  EXPECT_EQ(LearningRate(LrSchedule::kLinear, 3e-4, 0.0, 0.0), 0.0);
  EXPECT_EQ(LearningRate(LrSchedule::kLinear, 3e-4, 0.0, -0.00352), 0.0);  // SB3's rounded-up last update
}

TEST(ScheduleTest, StudyHalvesOverTheRunWithAFloor) {
  EXPECT_EQ(LearningRate(LrSchedule::kStudy, 2.5e-4, 1e-5, 1.0), 2.5e-4);
  EXPECT_EQ(LearningRate(LrSchedule::kStudy, 2.5e-4, 1e-5, 0.0), 1.25e-4);
  // The study's lambda uses p as SB3 passes it, also slightly below 0.
  EXPECT_DOUBLE_EQ(LearningRate(LrSchedule::kStudy, 2.5e-4, 1e-5, -0.01), 2.5e-4 * 0.495);
  // The floor binds only when lr0 / 2 is below it.
  EXPECT_EQ(LearningRate(LrSchedule::kStudy, 1.5e-5, 1e-5, 0.0), 1e-5);
  EXPECT_EQ(LearningRate(LrSchedule::kStudy, 1.5e-5, 1e-5, 1.0), 1.5e-5);
}

TEST(ScheduleTest, ReadsTheConfigSection) {
  PpoSection ppo;
  ppo.lr = 2.5e-4;
  ppo.lr_schedule = LrSchedule::kStudy;
  EXPECT_EQ(LearningRate(ppo, 0.0), 1.25e-4);
}

TEST(ScheduleTest, ProgressRemainingAsSb3ComputesIt) {
  EXPECT_EQ(ProgressRemaining(0, 100000), 1.0);
  EXPECT_EQ(ProgressRemaining(2048, 100000), 1.0 - 2048.0 / 100000.0);
  EXPECT_LT(ProgressRemaining(100352, 100000), 0.0);
}

TEST(ScheduleTest, BonusBetaAnnealsFromBeta0ToBeta0OverU) {
  EXPECT_EQ(BonusBeta(0.05, 0, 36), 0.05);
  EXPECT_DOUBLE_EQ(BonusBeta(0.05, 35, 36), 0.05 / 36);
  EXPECT_DOUBLE_EQ(BonusBeta(0.05, 18, 36), 0.025);
  EXPECT_EQ(BonusBeta(0.05, 0, 1), 0.05);
}

TEST(ScheduleTest, ProgressRunsOverTheWholeBudgetInOneLearnCall) {
  Config cfg;
  cfg.ppo.n_steps = 2048;
  cfg.oppo.multi_batch = 2;
  cfg.run.total_timesteps = 300000;
  // Update u has seen (u + 1) * 4096 steps: 1 - 4096 / 300000, then 1 - 8192 / 300000.
  EXPECT_EQ(UpdateProgressRemaining(cfg, 0), 1.0 - 4096.0 / 300000.0);
  EXPECT_EQ(UpdateProgressRemaining(cfg, 1), 1.0 - 8192.0 / 300000.0);
}

TEST(ScheduleTest, ProgressRestartsWithEveryLearnCallOfThePublishedLoop) {
  Config cfg;
  cfg.ppo.n_steps = 2048;
  cfg.run.loop = RunLoop::kStudy;
  cfg.run.study_rounds = 2;
  cfg.run.total_timesteps = 300000;
  // learn(4096) call c sets total = 4096 c + 4096; its two updates end at 4096 c + 2048 and 4096 c + 4096.
  EXPECT_EQ(UpdateProgressRemaining(cfg, 0), 0.5);                                 // 1 - 2048 / 4096
  EXPECT_EQ(UpdateProgressRemaining(cfg, 1), 0.0);                                 // 1 - 4096 / 4096
  EXPECT_EQ(UpdateProgressRemaining(cfg, 2), 1.0 - 6144.0 / 8192.0);               // 0.25
  EXPECT_EQ(UpdateProgressRemaining(cfg, 3), 0.0);
  EXPECT_EQ(UpdateProgressRemaining(cfg, 144), 1.0 - 296960.0 / 299008.0);         // call 72's first update
  // So phase 4's study schedule stays between 1.25e-4 and 1.875e-4 instead of running 2.5e-4 -> 1.25e-4.
  EXPECT_EQ(LearningRate(LrSchedule::kStudy, 2.5e-4, 1e-5, UpdateProgressRemaining(cfg, 0)), 1.875e-4);
  EXPECT_DOUBLE_EQ(LearningRate(LrSchedule::kStudy, 2.5e-4, 1e-5, UpdateProgressRemaining(cfg, 2)), 1.5625e-4);
  EXPECT_EQ(LearningRate(LrSchedule::kStudy, 2.5e-4, 1e-5, UpdateProgressRemaining(cfg, 3)), 1.25e-4);
}

}  // namespace
}  // namespace gridppo::ppo
