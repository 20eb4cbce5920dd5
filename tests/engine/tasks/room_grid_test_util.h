// What the RoomGrid families' tests share: a task's draws (the generator with its loop report, checked against
// GenerateTaskLayout) and Minigrid's own reset layouts from the golden traces, share tests (exact binomial and
// two-sample against Minigrid's measured frequencies), the features the reference one-liner counts, and the
// wall/door/agent/target invariants of every RoomGrid.
//
// The reference counts in the family tests are Minigrid 2.3.1's own, measured by resetting the real env with seeds
// 0..N-1 and counting these features (the same for every id):
//   PYTHONPATH=<minigrid 2.3.1 and gymnasium 0.29.1> python3 -c "import sys,collections as C,gymnasium as gym,minigrid;minigrid.register_minigrid_envs();e=gym.make(sys.argv[1]).unwrapped;c=C.Counter();T=lambda o:o.type if o else 'empty';[(e.reset(seed=s),c.update([('dir',e.agent_dir),('front',T(e.grid.get(*e.front_pos))),('x',int(e.agent_pos[0])),('y',int(e.agent_pos[1])),('doors',sum(T(o)=='door' for o in e.grid.grid)),('keys',sum(T(o)=='key' or T(o)=='box' and T(o.contains)=='key' for o in e.grid.grid))])) for s in range(int(sys.argv[2]))];print(sorted(c.items()))" MiniGrid-KeyCorridorS3R3-v0 40000
// (agent direction, the type of the cell in front of the agent, agent x and y, the number of doors, the number of
// keys in the grid or in a box).
#pragma once
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/cell.h"
#include "engine/golden_traces.h"
#include "engine/direction.h"
#include "engine/mission.h"
#include "engine/task.h"
#include "engine/task_layout.h"
#include "engine/tasks/layouts/draws.h"
#include "engine/tasks/room_grid/room_grid.h"

namespace gridppo::engine::room_grid_testing {

inline constexpr int kRoomDraws = 20000;
inline constexpr uint64_t kRoomSeed = 12345, kRoomEpisode = 3;

// One (feature, value) count of the reference one-liner, e.g. {"front", "wall", 30817}.
struct RefCount {
  std::string_view feature, value;
  int count;
};
struct RoomReference {
  std::string_view task;
  int resets;
  std::vector<RefCount> counts;
};

using RoomGenerator = TaskLayout (*)(const TaskSpec&, Draws&, RoomGridLoops&);

// The kRoomDraws layouts of a task (env index i, one episode), each with its loop report. Every one must be the
// layout GenerateTaskLayout gives, and no loop may run out.
struct RoomDrawn {
  std::vector<TaskLayout> layouts;
  int max_connect_all_picks = 0;
};
inline RoomDrawn RoomDrawAll(Task task, RoomGenerator generate) {
  RoomDrawn out;
  out.layouts.reserve(kRoomDraws);
  int exhausted = 0, differ = 0;
  for (int i = 0; i < kRoomDraws; ++i) {
    Draws d(kRoomSeed, static_cast<uint64_t>(i), kRoomEpisode);
    RoomGridLoops loops;
    out.layouts.push_back(generate(Spec(task), d, loops));
    exhausted += loops.exhausted;
    out.max_connect_all_picks = std::max(out.max_connect_all_picks, loops.connect_all_picks);
    differ += !(out.layouts.back() == GenerateTaskLayout(task, kRoomSeed, static_cast<uint64_t>(i), kRoomEpisode));
  }
  EXPECT_EQ(exhausted, 0) << TaskName(task) << ": a bounded loop ran out";
  EXPECT_LT(out.max_connect_all_picks, kConnectAllMaxPicks) << TaskName(task);
  EXPECT_EQ(differ, 0) << TaskName(task) << ": GenerateTaskLayout differs from the family's generator";
  return out;
}

// |count - n p| within 5 standard deviations of a binomial(n, p) count.
inline void RoomExpectShare(int count, int n, double p, const std::string& what) {
  const double sd = std::sqrt(n * p * (1 - p));
  EXPECT_LE(std::abs(count - n * p), 5 * sd + 1e-9) << what << ": " << count << " of " << n << ", expected share " << p;
}

// Two samples of the same share: |a/n - b/m| within 5 pooled binomial standard deviations.
inline void RoomExpectSameShare(int a, int n, int b, int m, const std::string& what) {
  const double p = static_cast<double>(a + b) / (n + m);
  const double sd = std::sqrt(p * (1 - p) * (1.0 / n + 1.0 / m));
  EXPECT_LE(std::abs(static_cast<double>(a) / n - static_cast<double>(b) / m), 5 * sd + 1e-12)
      << what << ": " << a << " of " << n << " here, " << b << " of " << m << " in Minigrid";
}

inline std::string_view RoomTypeName(uint8_t code) {
  if (code == kCellEmpty) return "empty";
  return ObjectName(kCellTable[code].triple[0]);
}

// The reference one-liner's features of one layout.
inline std::vector<std::pair<std::string, std::string>> RoomFeatures(const TaskLayout& l) {
  int doors = 0, keys = 0;
  for (int y = 0; y < l.height; ++y) {
    for (int x = 0; x < l.width; ++x) {
      const uint8_t c = l.At(x, y);
      doors += IsDoorCell(c);
      keys += IsKeyCell(c) || (IsBoxCell(c) && IsKeyCell(BoxContent(c)));
    }
  }
  const uint8_t front = l.At(l.agent_x + kDirDx[l.agent_dir], l.agent_y + kDirDy[l.agent_dir]);
  return {{"dir", std::to_string(l.agent_dir)},
          {"front", std::string(RoomTypeName(front))},
          {"x", std::to_string(l.agent_x)},
          {"y", std::to_string(l.agent_y)},
          {"doors", std::to_string(doors)},
          {"keys", std::to_string(keys)}};
}

// Every (feature, value) seen here or in Minigrid has the same share in both (a value Minigrid never produced
// must be as rare here).
inline void RoomExpectLikeReference(const std::vector<TaskLayout>& layouts, const RoomReference& ref) {
  std::map<std::pair<std::string, std::string>, std::pair<int, int>> counts;  // (here, Minigrid)
  for (const TaskLayout& l : layouts)
    for (auto& f : RoomFeatures(l)) ++counts[f].first;
  for (const RefCount& c : ref.counts) counts[{std::string(c.feature), std::string(c.value)}].second += c.count;
  for (const auto& [f, n] : counts) {
    RoomExpectSameShare(n.first, static_cast<int>(layouts.size()), n.second, ref.resets,
                        std::string(ref.task) + " " + f.first + "=" + f.second);
  }
}

// Counts per cell, [x][y].
using RoomCellCounts = std::array<std::array<int, kMaxGridSide>, kMaxGridSide>;

// The RoomGrid's walls: the border and every shared wall line are walls, except door cells at a wall's door
// position and (`removed`) the cells of removed walls; there are no doors anywhere else.
inline void RoomExpectWalls(const TaskLayout& l, const TaskSpec& spec, bool (*removed)(const TaskSpec&, int, int),
                            const std::string& what) {
  const int step = spec.params.room_size - 1;
  for (int y = 0; y < l.height; ++y) {
    for (int x = 0; x < l.width; ++x) {
      const uint8_t c = l.At(x, y);
      const bool on_x = x % step == 0, on_y = y % step == 0;
      if (on_x && on_y) {
        ASSERT_EQ(c, kCellWall) << what << " room corner " << x << "," << y;
      } else if (on_x || on_y) {
        const bool border = x == 0 || y == 0 || x == l.width - 1 || y == l.height - 1;
        if (border) {
          ASSERT_EQ(c, kCellWall) << what << " border " << x << "," << y;
        } else if (removed && removed(spec, x, y)) {
          ASSERT_EQ(c, kCellEmpty) << what << " removed wall " << x << "," << y;
        } else {
          ASSERT_TRUE(c == kCellWall || IsDoorCell(c)) << what << " wall " << x << "," << y;
        }
      } else {
        ASSERT_FALSE(c == kCellWall || IsDoorCell(c)) << what << " inside a room " << x << "," << y;
      }
    }
  }
  // At most one door per wall segment between two rooms.
  for (int j = 0; j < spec.params.num_rows; ++j) {
    for (int i = 0; i < spec.params.num_cols; ++i) {
      int right = 0, down = 0;
      for (int t = 1; t < step; ++t) {
        if (i < spec.params.num_cols - 1) right += IsDoorCell(l.At((i + 1) * step, j * step + t));
        if (j < spec.params.num_rows - 1) down += IsDoorCell(l.At(i * step + t, (j + 1) * step));
      }
      ASSERT_LE(right, 1) << what;
      ASSERT_LE(down, 1) << what;
    }
  }
}

// The agent stands on an empty cell of the given room and faces an empty cell or a wall (or, where connect_all
// ran after place_agent, an unlocked door).
inline void RoomExpectAgent(const TaskLayout& l, const TaskSpec& spec, int room_i, int room_j, bool door_ahead_ok,
                            const std::string& what) {
  const int step = spec.params.room_size - 1;
  ASSERT_EQ(l.At(l.agent_x, l.agent_y), kCellEmpty) << what;
  ASSERT_GE(l.agent_x, room_i * step) << what;
  ASSERT_LE(l.agent_x, room_i * step + step) << what;
  ASSERT_GE(l.agent_y, room_j * step) << what;
  ASSERT_LE(l.agent_y, room_j * step + step) << what;
  const uint8_t front = l.At(l.agent_x + kDirDx[l.agent_dir], l.agent_y + kDirDy[l.agent_dir]);
  const bool ok = front == kCellEmpty || front == kCellWall ||
                  (door_ahead_ok && IsDoorCell(front) && DoorState(front) == kDoorClosed);
  ASSERT_TRUE(ok) << what << " faces code " << int{front};
}

// The tracked pick-up target: its cell holds the object the mission names, and MissionText reads as Minigrid's.
inline void RoomExpectPickupTarget(const TaskLayout& l, Task task, const std::string& what) {
  ASSERT_LT(l.state.target_x, l.width) << what;
  const uint8_t c = l.At(l.state.target_x, l.state.target_y);
  ASSERT_TRUE(kCellTable[c].pickup) << what;
  ASSERT_EQ(l.state.mission[0], kCellTable[c].triple[0]) << what;
  ASSERT_EQ(l.state.mission[1], kCellTable[c].triple[1]) << what;
  ASSERT_EQ(l.state.mission[2], 0) << what;
  ASSERT_EQ(l.state.mission[3], 0) << what;
  if (IsBoxCell(c)) {
    ASSERT_EQ(BoxContent(c), kCellEmpty) << what;  // add_object's boxes are empty
  }
  const std::string object(ObjectName(kCellTable[c].triple[0]));
  ASSERT_EQ(MissionText(task, l.state), "pick up the " + std::string(ColorName(CellColor(c))) + " " + object) << what;
}

// The cells of the layout whose code matches, x-major.
inline std::vector<Cell> RoomFind(const TaskLayout& l, bool (*match)(uint8_t)) {
  std::vector<Cell> out;
  for (int x = 0; x < l.width; ++x)
    for (int y = 0; y < l.height; ++y)
      if (match(l.At(x, y))) out.push_back({x, y});
  return out;
}

// The 1x2 RoomGrids of room_size 6 (Unlock, UnlockPickup, BlockedUnlockPickup): exactly one door, locked, in the
// wall x = 5 between the rooms, and exactly one key, of its colour, inside the left room. The door's cell goes to
// `door`.
inline void RoomExpectLockedDoorAndKey(const TaskLayout& l, const std::string& what, Cell& door) {
  const auto doors = RoomFind(l, IsDoorCell);
  const auto keys = RoomFind(l, IsKeyCell);
  ASSERT_EQ(doors.size(), 1u) << what;
  ASSERT_EQ(keys.size(), 1u) << what;
  door = doors[0];
  const uint8_t code = l.At(door.x, door.y);
  ASSERT_EQ(door.x, 5) << what;
  ASSERT_EQ(DoorState(code), kDoorLocked) << what;
  ASSERT_TRUE(keys[0].x >= 1 && keys[0].x <= 4) << what;
  ASSERT_EQ(CellColor(l.At(keys[0].x, keys[0].y)), CellColor(code)) << what;
}

// Purity (the same arguments give the same layout) and variety (episodes differ).
inline void RoomExpectPureAndVaried(Task task) {
  EXPECT_EQ(GenerateTaskLayout(task, 1, 2, 3), GenerateTaskLayout(task, 1, 2, 3)) << TaskName(task);
  std::vector<TaskLayout> distinct;
  for (int e = 0; e < 20; ++e) {
    const TaskLayout l = GenerateTaskLayout(task, 1, 2, static_cast<uint64_t>(e));
    if (std::find(distinct.begin(), distinct.end(), l) == distinct.end()) distinct.push_back(l);
  }
  EXPECT_GT(distinct.size(), 10u) << TaskName(task);
}

// The reset layouts of the task's public golden traces: Minigrid's own (with TaskState from env_extras).
inline std::vector<TaskLayout> RoomGoldenLayouts(Task task) {
  std::vector<TaskLayout> out;
  for (const Trace& t : ReadGoldenTraces(std::string(GRIDPPO_SHARED_DIR) + "/golden_suite/" +
                                          std::string(TaskName(task)) + "_public.jsonl.gz")) {
    out.push_back(t.initial);
  }
  EXPECT_GE(out.size(), 10u) << TaskName(task);
  return out;
}

inline Task RoomTask(std::string_view name) {
  const std::optional<Task> t = TaskFromName(name);
  EXPECT_TRUE(t.has_value()) << name;
  return t.value_or(Task::kEmpty8);
}

}  // namespace gridppo::engine::room_grid_testing
