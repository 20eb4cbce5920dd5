// Layouts: purity in (seed, env, episode), the study's wall statistics over 100k draws, and ensure_solvable.
#include "engine/layout.h"

#include <gtest/gtest.h>

#include <cmath>

#include "engine/shortest_path.h"

namespace gridppo::engine {
namespace {

TEST(Layout, SetAndGetWalls) {
  Layout l = EmptyLayout(10);
  EXPECT_TRUE(l.IsWall(0, 5));
  EXPECT_TRUE(l.IsWall(9, 9));
  EXPECT_FALSE(l.IsWall(4, 4));
  l.SetWall(4, 4, true);
  EXPECT_TRUE(l.IsWall(4, 4));
  EXPECT_EQ(l.CountInnerWalls(), 1);
  l.SetWall(4, 4, false);
  EXPECT_EQ(l, EmptyLayout(10));
  Layout big = EmptyLayout(16);
  big.SetWall(14, 14, true);  // bit 238 lives in the 4th word
  EXPECT_TRUE(big.IsWall(14, 14));
  EXPECT_EQ(big.CountInnerWalls(), 1);
}

TEST(Layout, PureInSeedEnvAndEpisode) {
  EnvConfig c;
  c.wall_prob = 0.3;
  EXPECT_EQ(GenerateLayout(c, 5, 3, 9), GenerateLayout(c, 5, 3, 9));
  EXPECT_NE(GenerateLayout(c, 5, 3, 9), GenerateLayout(c, 5, 3, 10));
  EXPECT_NE(GenerateLayout(c, 5, 3, 9), GenerateLayout(c, 5, 4, 9));
  EXPECT_NE(GenerateLayout(c, 5, 3, 9), GenerateLayout(c, 6, 3, 9));
}

TEST(Layout, WallFractionWithinThreeSigmaOver100kLayouts) {
  EnvConfig c;  // the study: 10x10, p = 0.025
  constexpr int kLayouts = 100000;
  const int cells = (c.size - 2) * (c.size - 2) - 2;  // 62 candidate cells
  long walls = 0;
  for (int k = 0; k < kLayouts; ++k) {
    const Layout l = GenerateLayout(c, 12345, k % 1000, k / 1000);
    ASSERT_FALSE(l.IsWall(1, 1));
    ASSERT_FALSE(l.IsWall(8, 8));
    for (int i = 0; i < c.size; ++i) {
      ASSERT_TRUE(l.IsWall(i, 0) && l.IsWall(i, 9) && l.IsWall(0, i) && l.IsWall(9, i));
    }
    walls += l.CountInnerWalls();
  }
  const double n = static_cast<double>(kLayouts) * cells;
  const double p = c.wall_prob;
  const double sigma = std::sqrt(p * (1 - p) / n);
  EXPECT_NEAR(walls / n, p, 3 * sigma);
}

TEST(Layout, ExtremeProbabilities) {
  EnvConfig c;
  c.wall_prob = 0.0;
  EXPECT_EQ(GenerateLayout(c, 1, 2, 3), EmptyLayout(10));
  c.wall_prob = 1.0;
  EXPECT_EQ(GenerateLayout(c, 1, 2, 3).CountInnerWalls(), 62);
}

TEST(Layout, EnsureSolvableRedrawsUntilReachable) {
  EnvConfig c;
  c.wall_prob = 0.4;
  int unsolvable_plain = 0;
  EnvConfig solvable = c;
  solvable.ensure_solvable = true;
  for (int k = 0; k < 300; ++k) {
    const Layout plain = GenerateLayout(c, 9, k, 0);
    const Layout redrawn = GenerateLayout(solvable, 9, k, 0);
    ASSERT_TRUE(ShortestPath(redrawn).has_value()) << k;
    if (!ShortestPath(plain)) {
      ++unsolvable_plain;
      uint32_t r = 1;
      while (!ShortestPath(DrawLayout(c, 9, k, 0, r))) ++r;
      EXPECT_EQ(redrawn, DrawLayout(c, 9, k, 0, r));  // the first solvable redraw, by redraw index
    } else {
      EXPECT_EQ(redrawn, plain);  // the first draw is kept when it is solvable
    }
  }
  EXPECT_GT(unsolvable_plain, 10);  // p = 0.4 really produces unsolvable draws
}

}  // namespace
}  // namespace gridppo::engine
