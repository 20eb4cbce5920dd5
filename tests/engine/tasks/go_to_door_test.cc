// GoToDoor's generator (engine/tasks/layouts/go_to_door.cc) against envs/gotodoor.py: each layout's invariants (checked on
// the real Minigrid's layouts of the golden traces too: a walled room of 5..size from (0, 0) with one closed door
// per side, distinct colours, nothing outside it), and over 20,000 layouts per id the shares that follow from
// _gen_grid (room sizes, door positions along each wall, colours, target side, agent cell and direction, the agent
// next to the target), and the last against the real Minigrid's.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <map>
#include <string>

#include "engine/mission.h"
#include "gen_test_util.h"

namespace gridppo::engine::go_to_door_test {
namespace {

using namespace gen_test;

constexpr std::array<std::string_view, 3> kIds = {"MiniGrid-GoToDoor-5x5-v0", "MiniGrid-GoToDoor-6x6-v0",
                                                   "MiniGrid-GoToDoor-8x8-v0"};

// Episodes (of 100,000 reset seeds of the real Minigrid) that start 4-adjacent to the target door:
//   PYTHONPATH=<minigrid 2.3.1 and gymnasium 0.29.1> python3 -c "import gymnasium as gym,minigrid;
//   minigrid.register_minigrid_envs();e=gym.make('MiniGrid-GoToDoor-5x5-v0').unwrapped;print(sum(bool(e.reset(seed=s)
//   and abs(e.agent_pos[0]-e.target_pos[0])+abs(e.agent_pos[1]-e.target_pos[1])==1) for s in range(100000)))"
// (one line; the same for the other ids).
constexpr int kRefSeeds = 100000;
constexpr std::array<int, 3> kRefAdjacent = {11291, 8487, 5589};

struct DoorRoom {
  int w = 0, h = 0;
  std::array<int, 4> door_at{};  // top x, bottom x, left y, right y
  std::array<int, 4> color{};    // the same order
  int target_side = -1;
};

// Minigrid's layout, read back: the room's size from the walled run along row 0 and column 0, its rim walls but
// one closed door per side (never at a corner or next to one), doors of distinct colours, empty cells inside and
// outside it, the agent inside, the target one of the doors with the mission naming its colour.
DoorRoom CheckGoToDoor(Task task, const TaskLayout& l) {
  const int size = Spec(task).params.size;
  DoorRoom r;
  EXPECT_EQ(l.width, size);
  EXPECT_EQ(l.height, size);
  while (r.w < size && l.At(r.w, 0) != kCellEmpty) ++r.w;
  while (r.h < size && l.At(0, r.h) != kCellEmpty) ++r.h;
  EXPECT_GE(r.w, 5);
  EXPECT_GE(r.h, 5);
  if (r.w < 5 || r.h < 5) return r;
  int doors = 0;
  for (int y = 0; y < size; ++y) {
    for (int x = 0; x < size; ++x) {
      const uint8_t c = l.At(x, y);
      const bool inside = x < r.w && y < r.h, rim = inside && (x == 0 || y == 0 || x == r.w - 1 || y == r.h - 1);
      if (!rim) {
        EXPECT_EQ(c, kCellEmpty) << x << "," << y;
        continue;
      }
      if (c == kCellWall) continue;
      EXPECT_TRUE(IsDoorCell(c) && DoorState(c) == kDoorClosed) << x << "," << y;
      const int side = y == 0 ? 0 : y == r.h - 1 ? 1 : x == 0 ? 2 : 3;
      const int along = side < 2 ? x : y, length = side < 2 ? r.w : r.h;
      EXPECT_GE(along, 2);
      EXPECT_LE(along, length - 3);
      r.door_at[side] = along;
      r.color[side] = CellColor(c);
      ++doors;
      if (l.state.target_x == x && l.state.target_y == y) r.target_side = side;
    }
  }
  EXPECT_EQ(doors, 4);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < i; ++j) EXPECT_NE(r.color[i], r.color[j]);
  EXPECT_TRUE(AgentOnEmptyCell(l));
  EXPECT_TRUE(l.agent_x >= 1 && l.agent_x <= r.w - 2 && l.agent_y >= 1 && l.agent_y <= r.h - 2);
  EXPECT_GE(r.target_side, 0);
  if (r.target_side < 0) return r;
  const auto& m = l.state.mission;
  EXPECT_EQ(m, (std::array<uint8_t, kMissionInts>{kObjDoor, static_cast<uint8_t>(r.color[r.target_side]), 0, 0}));
  EXPECT_EQ(MissionText(task, l.state), "go to the " + std::string(ColorName(m[1])) + " door");
  EXPECT_EQ(l.state.other_x, 0);
  EXPECT_EQ(l.state.other_y, 0);
  EXPECT_EQ(l.state.obstacles, TaskState{}.obstacles);
  return r;
}

TEST(GoToDoorLayout, GoldenLayoutsPassTheChecks) {
  for (std::string_view id : kIds) {
    const Task task = TaskNamed(id);
    for (const TaskLayout& l : GoldenInitialLayouts(task)) CheckGoToDoor(task, l);
  }
}

TEST(GoToDoorLayout, PureAndVaried) {
  for (std::string_view id : kIds) ExpectPureAndVaried(TaskNamed(id));
}

TEST(GoToDoorLayout, InvariantsAndShares) {
  for (size_t k = 0; k < kIds.size(); ++k) {
    const Task task = TaskNamed(kIds[k]);
    SCOPED_TRACE(kIds[k]);
    const int failures = FailureCount();
    const int size = Spec(task).params.size, sizes = size - 4;  // room sides 5..size, each 1 / sizes
    std::map<int, int> widths, heights;
    std::map<std::pair<int, int>, int> door_at[4];  // (room side length, position) per side
    int target_side[4] = {}, top_color[kNumColors] = {}, mission_color[kNumColors] = {}, dirs[4] = {};
    int agent_x[32] = {}, agent_y[32] = {}, adjacent = 0;
    for (int i = 0; i < kDraws; ++i) {
      const TaskLayout l = DrawLayout(task, i);
      const DoorRoom r = CheckGoToDoor(task, l);
      if (FailureCount() > failures) return;
      ++widths[r.w];
      ++heights[r.h];
      for (int s = 0; s < 4; ++s) ++door_at[s][{s < 2 ? r.w : r.h, r.door_at[s]}];
      ++target_side[r.target_side];
      ++top_color[r.color[0]];
      ++mission_color[l.state.mission[1]];
      ++dirs[l.agent_dir];
      ++agent_x[l.agent_x];
      ++agent_y[l.agent_y];
      adjacent += std::abs(l.agent_x - l.state.target_x) + std::abs(l.agent_y - l.state.target_y) == 1;
    }
    double mean_inv = 0;  // E[1 / (side - 2)] over the uniform room side
    for (int s = 5; s <= size; ++s) {
      ExpectShareNear(widths[s], kDraws, 1.0 / sizes, "room width " + std::to_string(s));
      ExpectShareNear(heights[s], kDraws, 1.0 / sizes, "room height " + std::to_string(s));
      // A door of a side of length s is uniform over 2..s-3.
      for (int side = 0; side < 4; ++side) {
        for (int a = 2; a <= s - 3; ++a) {
          ExpectShareNear(door_at[side][{s, a}], kDraws, 1.0 / sizes / (s - 4),
                          "side " + std::to_string(side) + " of length " + std::to_string(s) + ": door at " +
                              std::to_string(a));
        }
      }
      mean_inv += 1.0 / sizes / (s - 2);
    }
    for (int s = 0; s < 4; ++s) ExpectShareNear(target_side[s], kDraws, 0.25, "target side " + std::to_string(s));
    for (int d = 0; d < 4; ++d) ExpectShareNear(dirs[d], kDraws, 0.25, "agent dir " + std::to_string(d));
    for (int c = 0; c < kNumColors; ++c) {
      ExpectShareNear(top_color[c], kDraws, 1.0 / 6, "top door colour " + std::to_string(c));
      ExpectShareNear(mission_color[c], kDraws, 1.0 / 6, "target colour " + std::to_string(c));
    }
    // The agent is uniform over the (w - 2) x (h - 2) inside: column x (and row) with P = sum over w >= x + 2 of
    // 1 / sizes / (w - 2).
    for (int x = 1; x <= size - 2; ++x) {
      double p = 0;
      for (int s = std::max(5, x + 2); s <= size; ++s) p += 1.0 / sizes / (s - 2);
      ExpectShareNear(agent_x[x], kDraws, p, "agent column " + std::to_string(x));
      ExpectShareNear(agent_y[x], kDraws, p, "agent row " + std::to_string(x));
    }
    // One inside cell touches each door (its neighbours along the wall are walls): E[1 / ((w - 2)(h - 2))].
    ExpectShareNear(adjacent, kDraws, mean_inv * mean_inv, "agent next to the target door");
    ExpectSameShare(adjacent, kDraws, kRefAdjacent[k], kRefSeeds, "agent next to the target door");
  }
}

}  // namespace
}  // namespace gridppo::engine::go_to_door_test
