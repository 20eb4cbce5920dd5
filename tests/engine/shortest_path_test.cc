// ShortestPath on hand-made layouts with known answers, including unreachable goals, and on the Minigrid task
// traces against the plan lengths Minigrid's own BFS recorded.
#include "engine/shortest_path.h"

#include <gtest/gtest.h>

#include <cstring>
#include <optional>
#include <string>

#include "engine/batched_env.h"
#include "engine/cell.h"
#include "engine/trace.h"
#include "golden_traces.h"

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

namespace gridppo::engine {
namespace {

// A "plan_len" or "final_plan_len" number out of a trace's compact seeds JSON; -1 when absent.
int PlanLength(const std::string& seeds_json) {
  for (const char* key : {"\"plan_len\":", "\"final_plan_len\":"}) {
    const size_t at = seeds_json.find(key);
    if (at != std::string::npos) return std::stoi(seeds_json.substr(at + std::strlen(key)));
  }
  return -1;
}

// Minigrid's own BFS (real MiniGridEnv.step on deep copies) planned the tail of every goal and interaction trace;
// after replaying the head, the engine's BFS must find a path of exactly that length, pickup and toggle included.
TEST(TaskShortestPath, MatchesThePlansRecordedFromMinigrid) {
  int checked = 0;
  for (const char* id : {"MiniGrid-Empty-8x8-v0", "MiniGrid-FourRooms-v0", "MiniGrid-SimpleCrossingS9N1-v0",
                         "MiniGrid-LavaGapS7-v0", "MiniGrid-DoorKey-8x8-v0"}) {
    for (const Trace& t : ReadGoldenTraces(std::string(GRIDPPO_SHARED_DIR) + "/golden_more/" + id + "_public.jsonl")) {
      const int plan = PlanLength(t.seeds_json);
      if (plan < 0 || t.kind == std::optional<std::string>("lava")) continue;  // lava traces plan into the lava
      BatchedEnv env(TraceConfig(t), 1, 0);
      env.SetTaskLayout(0, t.initial);
      for (size_t k = 0; k + plan < t.actions.size(); ++k) env.Step(std::span<const uint8_t>(&t.actions[k], 1));
      EXPECT_EQ(env.OptimalActions(0), std::optional<int>(plan)) << id << " " << t.id;
      ++checked;
    }
  }
  EXPECT_EQ(checked, 12);
}

TaskLayout DoorKeyByHand() {
  // Split at x = 3, door at (3, 2), key at (1, 3), agent at (1, 1) facing right, goal (6, 6).
  TaskLayout l = BorderedTaskLayout(8);
  for (int y = 0; y < 8; ++y) l.Set(3, y, kCellWall);
  l.Set(3, 2, DoorCell(kColorYellow, kDoorLocked));
  l.Set(1, 3, KeyCell(kColorYellow));
  l.Set(6, 6, kCellGoal);
  return l;
}

TEST(TaskShortestPath, DoorKeyCountsPickupAndToggle) {
  // Turn down 1, forward to (1,2) 2, pickup the key at (1,3) 3, turn right-facing 4, forward to (2,2) 5,
  // toggle (unlock and open) 6, forward through the door to (6,2) 10, turn down 11, forward onto the goal 15.
  EXPECT_EQ(ShortestPath(DoorKeyByHand()), std::optional<int>(15));
}

TEST(TaskShortestPath, WrongColouredKeyOrNoKeyMeansUnreachable) {
  TaskLayout l = DoorKeyByHand();
  l.Set(1, 3, KeyCell(kColorRed));
  EXPECT_EQ(ShortestPath(l), std::nullopt);
  l.Set(1, 3, kCellEmpty);
  EXPECT_EQ(ShortestPath(l), std::nullopt);
  // An unlocked door needs no key: forward, turn, forward to (2,2), turn, toggle 5, then the same 9 as above.
  l.Set(3, 2, DoorCell(kColorYellow, kDoorClosed));
  EXPECT_EQ(ShortestPath(l), std::optional<int>(14));
}

TEST(TaskShortestPath, LavaIsNotAPath) {
  TaskLayout l = BorderedTaskLayout(7);
  for (int y = 1; y <= 5; ++y) l.Set(3, y, kCellLava);
  l.Set(5, 5, kCellGoal);
  EXPECT_EQ(ShortestPath(l), std::nullopt);
  // The gap straight ahead: forward to (5,1) 4, turn down 5, forward onto the goal (5,5) 9.
  l.Set(3, 1, kCellEmpty);
  EXPECT_EQ(ShortestPath(l), std::optional<int>(9));
}

}  // namespace
}  // namespace gridppo::engine
