// RedBlueDoors' generator (engine/tasks/layouts/red_blue_doors.cc) against envs/redbluedoors.py: each layout's invariants
// (checked on the real Minigrid's layouts of the golden traces too: the 2 size x size grid, the size x size room
// from x = size / 2, a closed red door in its left wall and a closed blue one in its right wall, TaskState on them),
// and over 20,000 layouts per id the shares that follow from _gen_grid (door rows, the agent's cell and direction,
// the agent facing the red door), and the last against the real Minigrid's.
#include <gtest/gtest.h>

#include <array>
#include <string>

#include "engine/mission.h"
#include "gen_test_util.h"

namespace gridppo::engine::red_blue_doors_test {
namespace {

using namespace gen_test;

constexpr std::array<std::string_view, 2> kIds = {"MiniGrid-RedBlueDoors-6x6-v0", "MiniGrid-RedBlueDoors-8x8-v0"};

// Episodes (of 100,000 reset seeds of the real Minigrid) where the agent starts facing the red door:
//   PYTHONPATH=<minigrid 2.3.1 and gymnasium 0.29.1> python3 -c "import gymnasium as gym,minigrid;
//   minigrid.register_minigrid_envs();e=gym.make('MiniGrid-RedBlueDoors-6x6-v0').unwrapped;print(sum(bool(
//   e.reset(seed=s) and e.grid.get(*e.front_pos) is e.red_door) for s in range(100000)))"
// (one line; the same for the other id).
constexpr int kRefSeeds = 100000;
constexpr std::array<int, 2> kRefFacesRed = {1551, 687};

// Minigrid's layout, cell by cell: walls on the border and the room's rim, the two doors, empty elsewhere (also in
// the unreachable columns either side of the room); the agent inside the room. Returns the doors' rows.
std::pair<int, int> CheckRedBlueDoors(Task task, const TaskLayout& l) {
  const int size = Spec(task).params.size, left = size / 2, right = left + size - 1;
  EXPECT_EQ(l.width, 2 * size);
  EXPECT_EQ(l.height, size);
  EXPECT_TRUE(HasBorder(l));
  const int red_y = l.state.target_y, blue_y = l.state.other_y;
  EXPECT_EQ(l.state.target_x, left);
  EXPECT_EQ(l.state.other_x, right);
  EXPECT_TRUE(red_y >= 1 && red_y <= size - 2);
  EXPECT_TRUE(blue_y >= 1 && blue_y <= size - 2);
  for (int y = 1; y < size - 1; ++y) {
    for (int x = 1; x < 2 * size - 1; ++x) {
      uint8_t want = x == left || x == right ? kCellWall : kCellEmpty;
      if (x == left && y == red_y) want = DoorCell(kColorRed, kDoorClosed);
      if (x == right && y == blue_y) want = DoorCell(kColorBlue, kDoorClosed);
      EXPECT_EQ(l.At(x, y), want) << x << "," << y;
    }
  }
  EXPECT_TRUE(AgentOnEmptyCell(l));
  EXPECT_TRUE(l.agent_x > left && l.agent_x < right);
  EXPECT_EQ(l.state.mission, (std::array<uint8_t, kMissionInts>{}));
  EXPECT_EQ(MissionText(task, l.state), "open the red door then the blue door");
  EXPECT_EQ(l.state.obstacles, TaskState{}.obstacles);
  return {red_y, blue_y};
}

TEST(RedBlueDoorsLayout, GoldenLayoutsPassTheChecks) {
  for (std::string_view id : kIds) {
    const Task task = TaskNamed(id);
    for (const TaskLayout& l : GoldenInitialLayouts(task)) CheckRedBlueDoors(task, l);
  }
}

TEST(RedBlueDoorsLayout, PureAndVaried) {
  for (std::string_view id : kIds) ExpectPureAndVaried(TaskNamed(id));
}

TEST(RedBlueDoorsLayout, InvariantsAndShares) {
  for (size_t k = 0; k < kIds.size(); ++k) {
    const Task task = TaskNamed(kIds[k]);
    SCOPED_TRACE(kIds[k]);
    const int failures = FailureCount();
    const int size = Spec(task).params.size, inside = size - 2, left = size / 2;
    int red[16] = {}, blue[16] = {}, agent_x[16] = {}, agent_y[16] = {}, dirs[4] = {}, faces_red = 0;
    for (int i = 0; i < kDraws; ++i) {
      const TaskLayout l = DrawLayout(task, i);
      const auto [red_y, blue_y] = CheckRedBlueDoors(task, l);
      if (FailureCount() > failures) return;
      ++red[red_y];
      ++blue[blue_y];
      ++agent_x[l.agent_x - left];
      ++agent_y[l.agent_y];
      ++dirs[l.agent_dir];
      int fx, fy;
      FrontCell(l, &fx, &fy);
      faces_red += fx == l.state.target_x && fy == l.state.target_y;
    }
    for (int j = 1; j <= inside; ++j) {
      ExpectShareNear(red[j], kDraws, 1.0 / inside, "red door row " + std::to_string(j));
      ExpectShareNear(blue[j], kDraws, 1.0 / inside, "blue door row " + std::to_string(j));
      ExpectShareNear(agent_x[j], kDraws, 1.0 / inside, "agent room column " + std::to_string(j));
      ExpectShareNear(agent_y[j], kDraws, 1.0 / inside, "agent row " + std::to_string(j));
    }
    for (int d = 0; d < 4; ++d) ExpectShareNear(dirs[d], kDraws, 0.25, "agent dir " + std::to_string(d));
    // The agent faces the red door from the room's first column, in its row, facing left.
    ExpectShareNear(faces_red, kDraws, 1.0 / (4.0 * inside * inside), "agent faces the red door");
    ExpectSameShare(faces_red, kDraws, kRefFacesRed[k], kRefSeeds, "agent faces the red door");
  }
}

}  // namespace
}  // namespace gridppo::engine::red_blue_doors_test
