// ShortestPath on hand-made layouts with known answers, including unreachable goals.
#include "engine/shortest_path.h"

#include <gtest/gtest.h>

namespace gridppo::engine {
namespace {

TEST(ShortestPath, OpenTenByTenNeedsFifteenActions) {
  // 7 forward, 1 turn, 7 forward.
  EXPECT_EQ(ShortestPath(EmptyLayout(10)), 15);
}

TEST(ShortestPath, SmallestGrid) {
  // 5x5: start (1,1), goal (3,3): 2 forward, turn, 2 forward.
  EXPECT_EQ(ShortestPath(EmptyLayout(5)), 5);
}

TEST(ShortestPath, DetourAroundAWall) {
  Layout l = EmptyLayout(10);
  // (8,1) walled: no single-turn path remains; best is 6F, R, 7F down column 7, L, 1F (or via column 1) = 16.
  l.SetWall(8, 1, true);
  EXPECT_EQ(ShortestPath(l), 16);
}

TEST(ShortestPath, WallDirectlyAheadCostsTwoTurns) {
  Layout l = EmptyLayout(10);
  l.SetWall(2, 1, true);  // cannot go right at all: turn down first
  // right turn (1), 7 forward to (1,8), left turn (1), 7 forward to (8,8) = 16.
  EXPECT_EQ(ShortestPath(l), 16);
}

TEST(ShortestPath, SnakeCorridor) {
  // 7x7 grid (inner 1..5), walls force a snake: row 2 walled except x=5, row 4 walled except x=1.
  Layout l = EmptyLayout(7);
  for (int x = 1; x <= 4; ++x) l.SetWall(x, 2, true);
  for (int x = 2; x <= 5; ++x) l.SetWall(x, 4, true);
  // (1,1) ->4F-> (5,1), R, 2F -> (5,3), R, 4F -> (1,3), L, 2F -> (1,5), L, 4F -> (5,5)  = 4+1+2+1+4+1+2+1+4 = 20
  EXPECT_EQ(ShortestPath(l), 20);
}

TEST(ShortestPath, GoalWalledInIsUnreachable) {
  Layout l = EmptyLayout(10);
  l.SetWall(7, 8, true);
  l.SetWall(8, 7, true);
  EXPECT_EQ(ShortestPath(l), std::nullopt);
}

TEST(ShortestPath, StartWalledInIsUnreachable) {
  Layout l = EmptyLayout(10);
  l.SetWall(2, 1, true);
  l.SetWall(1, 2, true);
  EXPECT_FALSE(ShortestPath(l).has_value());
}

TEST(ShortestPath, DiagonalWallCutsTheGrid) {
  Layout l = EmptyLayout(10);
  for (int x = 1; x <= 8; ++x) l.SetWall(x, 9 - x, true);  // anti-diagonal through (1,8)..(8,1)
  EXPECT_FALSE(ShortestPath(l).has_value());
  l.SetWall(4, 5, false);  // one gap in the line opens a way through
  EXPECT_TRUE(ShortestPath(l).has_value());
}

}  // namespace
}  // namespace gridppo::engine
