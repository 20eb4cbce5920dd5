// The Philox domain tags of every module are distinct: nn cannot include engine's table (the floors never see each
// other), so nn keeps its own tag for network initialization; ppo sees both and fails here if two domains collide.
#include "engine/rng_domains.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <set>

#include "nn/init.h"

namespace gridppo::ppo {
namespace {

TEST(RngDomainsTest, EveryModulesDomainTagIsDistinct) {
  const std::uint64_t tags[] = {engine::kRngLayout,       engine::kRngBenchActions, engine::kRngPolicySample,
                                engine::kRngNnInit,       engine::kRngShuffle,      engine::kRngTaskLayout,
                                nn::kInitDomainTag};
  // engine's table reserves kRngNnInit for nn; nn's own constant must be that one and no other module's.
  EXPECT_EQ(nn::kInitDomainTag, engine::kRngNnInit);
  const std::set<std::uint64_t> engine_tags = {engine::kRngLayout, engine::kRngBenchActions, engine::kRngPolicySample,
                                               engine::kRngNnInit, engine::kRngShuffle,
                                               engine::kRngTaskLayout};
  EXPECT_EQ(engine_tags.size(), 6u) << "two engine domains share a tag";
  EXPECT_EQ(std::set<std::uint64_t>(std::begin(tags), std::end(tags)).size(), 6u);
}

}  // namespace
}  // namespace gridppo::ppo
