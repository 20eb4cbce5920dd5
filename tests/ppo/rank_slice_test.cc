// SliceOf: equal contiguous slices in rank order, and the refusals that name the key and value.
#include "ppo/rank_slice.h"

#include <gtest/gtest.h>

#include <string>

namespace gridppo::ppo {
namespace {

Config WithEnvs(int n) { return LoadConfig("phase2", std::nullopt, {"env.n_envs=" + std::to_string(n)}); }

TEST(RankSliceTest, RanksHoldEqualContiguousSlicesInRankOrder) {
  const Config cfg = WithEnvs(12);
  for (int r = 0; r < 3; ++r) {
    const RankSlice s = SliceOf(cfg, r, 3);
    EXPECT_EQ(s.first_env, 4 * r);
    EXPECT_EQ(s.n_envs, 4);
    EXPECT_TRUE(s.data_parallel());
  }
  const RankSlice one = SliceOf(cfg, 0, 1);
  EXPECT_EQ(one.first_env, 0);
  EXPECT_EQ(one.n_envs, 12);
  EXPECT_FALSE(one.data_parallel());
}

std::string Refusal(const Config& cfg, int ranks) {
  try {
    SliceOf(cfg, 0, ranks);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(RankSliceTest, WhatRanksCannotSplitIsRefusedByKeyAndValue) {
  EXPECT_NE(Refusal(WithEnvs(10), 3).find("env.n_envs = 10 cannot be split over 3 ranks"), std::string::npos);
  EXPECT_NE(Refusal(LoadConfig("phase3", std::nullopt, {"env.n_envs=4"}), 2)
                .find("oppo.bonus = \"elliptical\" with run.mode = \"sync\""),
            std::string::npos);
  EXPECT_EQ(Refusal(LoadConfig("phase3", std::nullopt, {"env.n_envs=4", "run.mode=async"}), 2), "");
  EXPECT_EQ(Refusal(LoadConfig("phase3-published", std::nullopt, {}), 1), "");  // one rank: never refused
  // The study loop trains its one env: any split of it is refused as one env over several ranks.
  EXPECT_NE(Refusal(LoadConfig("phase3-published", std::nullopt, {}), 2).find("env.n_envs = 1 cannot be split"),
            std::string::npos);
}

}  // namespace
}  // namespace gridppo::ppo
