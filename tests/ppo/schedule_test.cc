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

}  // namespace
}  // namespace gridppo::ppo
