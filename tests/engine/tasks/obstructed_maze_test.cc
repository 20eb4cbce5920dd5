// ObstructedMaze's generator over 20,000 draws per id (v0 and v1): the doors of obstructedmaze.py's plan with the
// colours of one permutation, the green blocking balls, each locked door's key (in a grey box for "h") in its room, the
// blue target ball (invariants Minigrid's own layouts in the golden traces pass too); the shares that follow from the
// uniform draws (door colours, the ball's corner and cell, v0's keys lost under the second blocking ball, the agent's
// direction in the middle room), the agent pose against Minigrid's measured frequencies, the bounded loops, purity.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdlib>
#include <string>
#include <vector>

#include "engine/tasks/layouts/placement.h"
#include "engine/tasks/room_grid_test_util.h"

namespace gridppo::engine::room_grid_testing {
namespace {

// Measured from Minigrid 2.3.1 over 40,000 resets (seeds 0..39999) with the one-liner of room_grid_test_util.h.
const RoomReference kObstructedMazeReferences[] = {
    {"MiniGrid-ObstructedMaze-1Dl-v0", 40000,
     {{"dir", "0", 9593}, {"dir", "1", 10220}, {"dir", "2", 10066}, {"dir", "3", 10121}, {"doors", "1", 40000},
      {"front", "empty", 29905}, {"front", "wall", 10095}, {"keys", "1", 40000}, {"x", "1", 10222}, {"x", "2", 10165},
      {"x", "3", 10213}, {"x", "4", 9400}, {"y", "1", 10085}, {"y", "2", 9865}, {"y", "3", 9933}, {"y", "4", 10117}}},
    {"MiniGrid-ObstructedMaze-1Dlh-v0", 40000,
     {{"dir", "0", 9593}, {"dir", "1", 10220}, {"dir", "2", 10066}, {"dir", "3", 10121}, {"doors", "1", 40000},
      {"front", "empty", 29905}, {"front", "wall", 10095}, {"keys", "1", 40000}, {"x", "1", 10222}, {"x", "2", 10165},
      {"x", "3", 10213}, {"x", "4", 9400}, {"y", "1", 10085}, {"y", "2", 9865}, {"y", "3", 9933}, {"y", "4", 10117}}},
    {"MiniGrid-ObstructedMaze-1Dlhb-v0", 40000,
     {{"dir", "0", 9782}, {"dir", "1", 9961}, {"dir", "2", 10346}, {"dir", "3", 9911}, {"doors", "1", 40000},
      {"front", "empty", 29258}, {"front", "wall", 10742}, {"keys", "1", 40000}, {"x", "1", 11118}, {"x", "2", 11037},
      {"x", "3", 10456}, {"x", "4", 7389}, {"y", "1", 10250}, {"y", "2", 9752}, {"y", "3", 9850}, {"y", "4", 10148}}},
    {"MiniGrid-ObstructedMaze-2Dl-v0", 40000,
     {{"dir", "0", 10569}, {"dir", "1", 9764}, {"dir", "2", 9830}, {"dir", "3", 9837}, {"doors", "3", 40000},
      {"front", "empty", 30455}, {"front", "wall", 9545}, {"keys", "2", 40000}, {"x", "11", 9742}, {"x", "12", 10021},
      {"x", "13", 9890}, {"x", "14", 10347}, {"y", "6", 9893}, {"y", "7", 10078}, {"y", "8", 10107}, {"y", "9", 9922}}},
    {"MiniGrid-ObstructedMaze-2Dlh-v0", 40000,
     {{"dir", "0", 10569}, {"dir", "1", 9764}, {"dir", "2", 9830}, {"dir", "3", 9837}, {"doors", "3", 40000},
      {"front", "empty", 30455}, {"front", "wall", 9545}, {"keys", "2", 40000}, {"x", "11", 9742}, {"x", "12", 10021},
      {"x", "13", 9890}, {"x", "14", 10347}, {"y", "6", 9893}, {"y", "7", 10078}, {"y", "8", 10107}, {"y", "9", 9922}}},
    {"MiniGrid-ObstructedMaze-2Dlhb-v0", 40000,
     {{"dir", "0", 9989}, {"dir", "1", 10355}, {"dir", "2", 9249}, {"dir", "3", 10407}, {"doors", "3", 40000},
      {"front", "empty", 28952}, {"front", "wall", 11048}, {"keys", "1", 2700}, {"keys", "2", 37300},
      {"x", "11", 9825}, {"x", "12", 9747}, {"x", "13", 9739}, {"x", "14", 10689}, {"y", "6", 8558}, {"y", "7", 11416},
      {"y", "8", 11534}, {"y", "9", 8492}}},
    {"MiniGrid-ObstructedMaze-1Q-v0", 40000,
     {{"dir", "0", 9451}, {"dir", "1", 10183}, {"dir", "2", 10163}, {"dir", "3", 10203}, {"doors", "3", 40000},
      {"front", "empty", 30578}, {"front", "wall", 9422}, {"keys", "1", 2700}, {"keys", "2", 37300}, {"x", "6", 10295},
      {"x", "7", 10137}, {"x", "8", 10007}, {"x", "9", 9561}, {"y", "6", 9976}, {"y", "7", 9930}, {"y", "8", 10120},
      {"y", "9", 9974}}},
    {"MiniGrid-ObstructedMaze-2Q-v0", 40000,
     {{"dir", "0", 10017}, {"dir", "1", 10331}, {"dir", "2", 9392}, {"dir", "3", 10260}, {"doors", "6", 40000},
      {"front", "empty", 29066}, {"front", "wall", 10934}, {"keys", "2", 183}, {"keys", "3", 5042},
      {"keys", "4", 34775}, {"x", "11", 10018}, {"x", "12", 9683}, {"x", "13", 9810}, {"x", "14", 10489},
      {"y", "6", 8388}, {"y", "7", 11499}, {"y", "8", 11589}, {"y", "9", 8524}}},
    {"MiniGrid-ObstructedMaze-Full-v0", 40000,
     {{"dir", "0", 10026}, {"dir", "1", 9975}, {"dir", "2", 9998}, {"dir", "3", 10001}, {"doors", "12", 40000},
      {"front", "empty", 32108}, {"front", "wall", 7892}, {"keys", "4", 2}, {"keys", "5", 35}, {"keys", "6", 929},
      {"keys", "7", 8730}, {"keys", "8", 30304}, {"x", "6", 9653}, {"x", "7", 10355}, {"x", "8", 10414},
      {"x", "9", 9578}, {"y", "6", 9779}, {"y", "7", 10173}, {"y", "8", 10361}, {"y", "9", 9687}}},
    {"MiniGrid-ObstructedMaze-2Dlhb-v1", 40000,
     {{"dir", "0", 10024}, {"dir", "1", 10309}, {"dir", "2", 9272}, {"dir", "3", 10395}, {"doors", "3", 40000},
      {"front", "empty", 28926}, {"front", "wall", 11074}, {"keys", "2", 40000}, {"x", "11", 9836}, {"x", "12", 9732},
      {"x", "13", 9790}, {"x", "14", 10642}, {"y", "6", 8581}, {"y", "7", 11394}, {"y", "8", 11518}, {"y", "9", 8507}}},
    {"MiniGrid-ObstructedMaze-1Q-v1", 40000,
     {{"dir", "0", 9485}, {"dir", "1", 10142}, {"dir", "2", 10173}, {"dir", "3", 10200}, {"doors", "3", 40000},
      {"front", "empty", 30597}, {"front", "wall", 9403}, {"keys", "2", 40000}, {"x", "6", 10273}, {"x", "7", 10146},
      {"x", "8", 10073}, {"x", "9", 9508}, {"y", "6", 9979}, {"y", "7", 9933}, {"y", "8", 10115}, {"y", "9", 9973}}},
    {"MiniGrid-ObstructedMaze-2Q-v1", 40000,
     {{"dir", "0", 10000}, {"dir", "1", 10359}, {"dir", "2", 9386}, {"dir", "3", 10255}, {"doors", "6", 40000},
      {"front", "empty", 29066}, {"front", "wall", 10934}, {"keys", "4", 40000}, {"x", "11", 10006}, {"x", "12", 9689},
      {"x", "13", 9841}, {"x", "14", 10464}, {"y", "6", 8476}, {"y", "7", 11498}, {"y", "8", 11550}, {"y", "9", 8476}}},
    {"MiniGrid-ObstructedMaze-Full-v1", 40000,
     {{"dir", "0", 10064}, {"dir", "1", 9881}, {"dir", "2", 10029}, {"dir", "3", 10026}, {"doors", "12", 40000},
      {"front", "empty", 32089}, {"front", "wall", 7911}, {"keys", "8", 40000}, {"x", "6", 9733}, {"x", "7", 10332},
      {"x", "8", 10379}, {"x", "9", 9556}, {"y", "6", 9750}, {"y", "7", 10188}, {"y", "8", 10394}, {"y", "9", 9668}}},
};

// A door of the plan: room (i, j)'s wall k, its slot in door_colors, locked or not.
struct MazeDoor {
  int i, j, k, slot;
  bool locked;
};

// The plan of ObstructedMaze_1Dlhb / ObstructedMaze_Full._gen_grid, in order.
std::vector<MazeDoor> MazePlan(const TaskParams& p) {
  if (p.num_quarters == 0) return {{0, 0, 0, 0, true}};
  constexpr Cell kSide[4] = {{2, 1}, {1, 2}, {0, 1}, {1, 0}};
  std::vector<MazeDoor> plan;
  for (int q = 0; q < p.num_quarters; ++q) {
    plan.push_back({1, 1, q, q, false});
    plan.push_back({kSide[q].x, kSide[q].y, (q + 3) % 4, (q + 5) % 6, true});
    plan.push_back({kSide[q].x, kSide[q].y, (q + 1) % 4, (q + 1) % 6, true});
  }
  return plan;
}

// The door cell on room (i, j)'s wall k (rooms of size 6), or (-1, -1).
Cell MazeDoorOn(const TaskLayout& l, int i, int j, int k) {
  for (int t = 1; t <= 4; ++t) {
    const Cell c = k == 0 ? Cell{i * 5 + 5, j * 5 + t}
                   : k == 1 ? Cell{i * 5 + t, j * 5 + 5}
                   : k == 2 ? Cell{i * 5, j * 5 + t}
                            : Cell{i * 5 + t, j * 5};
    if (IsDoorCell(l.At(c.x, c.y))) return c;
  }
  return {-1, -1};
}

bool MazeInRoom(Cell c, int i, int j) { return c.x > i * 5 && c.x < i * 5 + 5 && c.y > j * 5 && c.y < j * 5 + 5; }

struct ObstructedMazeCounts {
  int slot_color[2][kNumColors] = {}, corner[4] = {}, dirs[4] = {}, lost = 0;
  RoomCellCounts ball_cell{};
};

// One layout's invariants; its drawn quantities go into `counts`.
void ObstructedMazeExpectValid(const TaskLayout& l, Task task, ObstructedMazeCounts& counts) {
  const TaskSpec& spec = Spec(task);
  const TaskParams& p = spec.params;
  const std::string name(TaskName(task));
  const std::vector<MazeDoor> plan = MazePlan(p);
  const int nq = p.num_quarters;
  ASSERT_NO_FATAL_FAILURE(RoomExpectWalls(l, spec, nullptr, name));
  ASSERT_NO_FATAL_FAILURE(RoomExpectAgent(l, spec, p.agent_room_x, p.agent_room_y, false, name));
  ASSERT_NO_FATAL_FAILURE(RoomExpectPickupTarget(l, task, name));
  ASSERT_EQ(MissionText(task, l.state), "pick up the blue ball");
  ASSERT_EQ(RoomFind(l, IsDoorCell).size(), plan.size()) << name;
  int colors[kNumColors];
  std::fill(colors, colors + kNumColors, -1);
  size_t objects = 0;
  for (size_t n = 0; n < plan.size(); ++n) {
    const MazeDoor& m = plan[n];
    const Cell at = MazeDoorOn(l, m.i, m.j, m.k);
    ASSERT_GE(at.x, 0) << name << ": no door on wall " << m.k << " of room " << m.i << "," << m.j;
    const uint8_t door = l.At(at.x, at.y);
    ASSERT_EQ(DoorState(door), m.locked ? kDoorLocked : kDoorClosed) << name;
    // One permutation of the colours gives every door's colour.
    if (colors[m.slot] < 0) colors[m.slot] = CellColor(door);
    ASSERT_EQ(colors[m.slot], CellColor(door)) << name;
    if (!m.locked) continue;
    const Cell inside = {at.x - kDirDx[m.k], at.y - kDirDy[m.k]};
    if (p.blocked) {
      ASSERT_EQ(l.At(inside.x, inside.y), BallCell(kColorGreen)) << name;
      ++objects;
    }
    // The door's key in its room; in v0 the first of a side room's two keys may lie under the second door's ball.
    const uint8_t key = p.key_in_box ? BoxCell(kColorGrey, KeyCell(CellColor(door))) : KeyCell(CellColor(door));
    int found = 0;
    for (const Cell c : RoomFind(l, [](uint8_t c) { return IsKeyCell(c) || IsBoxCell(c); }))
      found += l.At(c.x, c.y) == key && MazeInRoom(c, m.i, m.j);
    const bool may_be_lost = !p.v1 && p.blocked && nq > 0 && n % 3 == 1;
    ASSERT_LE(found, 1) << name;
    if (found == 0) {
      ASSERT_TRUE(may_be_lost) << name << ": the key of door " << n << " is missing";
    }
    counts.lost += found == 0;
    objects += static_cast<size_t>(found);
  }
  for (int a = 0; a < kNumColors; ++a)
    for (int b = 0; b < a; ++b) ASSERT_TRUE(colors[a] < 0 || colors[a] != colors[b]) << name;
  ++counts.slot_color[0][colors[0]];
  if (nq > 0) ++counts.slot_color[1][colors[5]];
  // Nothing but the balls, the keys (or boxes) and the target.
  const auto balls = RoomFind(l, [](uint8_t c) { return c == BallCell(kColorBlue); });
  ASSERT_EQ(balls.size(), 1u) << name;
  ASSERT_EQ(RoomFind(l, [](uint8_t c) { return kCellTable[c].pickup; }).size(), objects + 1) << name;
  ASSERT_EQ(balls[0], (Cell{l.state.target_x, l.state.target_y})) << name;
  constexpr Cell kCorner[4] = {{2, 0}, {2, 2}, {0, 2}, {0, 0}};
  int rooms = 0;
  for (int c = 0; c < std::max(nq, 1); ++c) {
    const Cell room = nq == 0 ? Cell{1, 0} : kCorner[c];
    const bool in = MazeInRoom(balls[0], room.x, room.y);
    counts.corner[c] += in;
    rooms += in;
  }
  ASSERT_EQ(rooms, 1) << name << ": the ball is not in a corner of the quarters";
  ++counts.ball_cell[balls[0].x][balls[0].y];
  ++counts.dirs[l.agent_dir];
}

void ObstructedMazeCheck(Task task) {
  const TaskSpec& spec = Spec(task);
  const TaskParams& p = spec.params;
  const std::string name(TaskName(task));
  const int nq = p.num_quarters;
  // Minigrid's own layouts (the golden traces' resets) pass the same invariants.
  for (const TaskLayout& l : RoomGoldenLayouts(task)) {
    ObstructedMazeCounts unused;
    ASSERT_NO_FATAL_FAILURE(ObstructedMazeExpectValid(l, task, unused)) << "a golden trace's layout";
  }
  const RoomDrawn drawn = RoomDrawAll(task, GenerateObstructedMaze);
  ObstructedMazeCounts counts;
  for (const TaskLayout& l : drawn.layouts) ASSERT_NO_FATAL_FAILURE(ObstructedMazeExpectValid(l, task, counts));
  const auto& [slot_color, corner, dirs, lost, ball_cell] = counts;
  const int n = kRoomDraws;
  for (int c = 0; c < kNumColors; ++c) {
    RoomExpectShare(slot_color[0][c], n, 1.0 / 6, name + " door_colors[0]");
    if (nq > 0) RoomExpectShare(slot_color[1][c], n, 1.0 / 6, name + " door_colors[5]");
  }
  // v0: a side room's first key is on one of the 15 cells its first ball left; the second ball's cell is one of them.
  const bool can_lose = !p.v1 && p.blocked && nq > 0;
  RoomExpectShare(lost, n * std::max(nq, 1), can_lose ? 1.0 / 15 : 0.0, name + " keys under a blocking ball");
  if (nq == 0) {
    // The ball is placed while the agent stands at (8, 3): 11 cells of the right room remain.
    for (int y = 1; y <= 4; ++y) {
      for (int x = 6; x <= 9; ++x) {
        const bool near = std::abs(x - 8) + std::abs(y - 3) < 2;
        RoomExpectShare(ball_cell[x][y], n, near ? 0.0 : 1.0 / 11, name + " ball cell");
      }
    }
  } else {
    for (int c = 0; c < nq; ++c) RoomExpectShare(corner[c], n, 1.0 / nq, name + " ball's corner");
    for (int x = 0; x < spec.width; ++x)
      for (int y = 0; y < spec.height; ++y)
        if (ball_cell[x][y]) RoomExpectShare(ball_cell[x][y], n, 1.0 / (16 * nq), name + " ball cell");
  }
  // In the middle room only the doors matter: nq of its 64 (cell, direction) pairs face one, one per direction.
  if (nq > 0 && p.agent_room_x == 1 && p.agent_room_y == 1) {
    for (int d = 0; d < 4; ++d)
      RoomExpectShare(dirs[d], n, (d < nq ? 15.0 : 16.0) / (64 - nq), name + " agent direction");
  }
  bool referenced = false;
  for (const RoomReference& ref : kObstructedMazeReferences) {
    if (ref.task != name) continue;
    referenced = true;
    RoomExpectLikeReference(drawn.layouts, ref);
  }
  EXPECT_TRUE(referenced) << name;
  RoomExpectPureAndVaried(task);
}

TEST(ObstructedMazeLayout, V0_1Dl) { ObstructedMazeCheck(RoomTask("MiniGrid-ObstructedMaze-1Dl-v0")); }
TEST(ObstructedMazeLayout, V0_1Dlh) { ObstructedMazeCheck(RoomTask("MiniGrid-ObstructedMaze-1Dlh-v0")); }
TEST(ObstructedMazeLayout, V0_1Dlhb) { ObstructedMazeCheck(RoomTask("MiniGrid-ObstructedMaze-1Dlhb-v0")); }
TEST(ObstructedMazeLayout, V0_2Dl) { ObstructedMazeCheck(RoomTask("MiniGrid-ObstructedMaze-2Dl-v0")); }
TEST(ObstructedMazeLayout, V0_2Dlh) { ObstructedMazeCheck(RoomTask("MiniGrid-ObstructedMaze-2Dlh-v0")); }
TEST(ObstructedMazeLayout, V0_2Dlhb) { ObstructedMazeCheck(RoomTask("MiniGrid-ObstructedMaze-2Dlhb-v0")); }
TEST(ObstructedMazeLayout, V0_1Q) { ObstructedMazeCheck(RoomTask("MiniGrid-ObstructedMaze-1Q-v0")); }
TEST(ObstructedMazeLayout, V0_2Q) { ObstructedMazeCheck(RoomTask("MiniGrid-ObstructedMaze-2Q-v0")); }
TEST(ObstructedMazeLayout, V0_Full) { ObstructedMazeCheck(RoomTask("MiniGrid-ObstructedMaze-Full-v0")); }
TEST(ObstructedMazeLayout, V1_2Dlhb) { ObstructedMazeCheck(RoomTask("MiniGrid-ObstructedMaze-2Dlhb-v1")); }
TEST(ObstructedMazeLayout, V1_1Q) { ObstructedMazeCheck(RoomTask("MiniGrid-ObstructedMaze-1Q-v1")); }
TEST(ObstructedMazeLayout, V1_2Q) { ObstructedMazeCheck(RoomTask("MiniGrid-ObstructedMaze-2Q-v1")); }
TEST(ObstructedMazeLayout, V1_Full) { ObstructedMazeCheck(RoomTask("MiniGrid-ObstructedMaze-Full-v1")); }

}  // namespace
}  // namespace gridppo::engine::room_grid_testing
