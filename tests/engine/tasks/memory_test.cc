// Memory's generator (engine/tasks/layouts/memory.cc) against envs/memory.py: each layout cell by cell against the walls
// and objects _gen_grid puts for its hallway_end and object choices (the same check passes the real Minigrid's
// layouts of the golden traces), the agent's start and TaskState's success and failure cells, and over 20,000
// layouts per id the shares that follow from _gen_grid: hallway_end uniform (random_length) or size - 3, the agent's
// column uniform up to it, the start object a key or a ball 1/2, the end pair's order 1/2, success on top 1/2.
#include <gtest/gtest.h>

#include <array>
#include <map>
#include <string>

#include "engine/mission.h"
#include "gen_test_util.h"

namespace gridppo::engine::memory_test {
namespace {

using namespace gen_test;

constexpr std::array<std::string_view, 6> kIds = {"MiniGrid-MemoryS7-v0",  "MiniGrid-MemoryS9-v0",
                                                   "MiniGrid-MemoryS11-v0", "MiniGrid-MemoryS13-v0",
                                                   "MiniGrid-MemoryS13Random-v0", "MiniGrid-MemoryS17Random-v0"};

struct MemoryChoices {
  int hallway_end = 0;
  bool start_key = false, top_key = false;
};

// The grid _gen_grid builds for these choices, written out from memory.py's loops.
TaskLayout MemoryGrid(int size, const MemoryChoices& c) {
  TaskLayout l = BorderedTaskLayout(size);
  const int mid = size / 2, he = c.hallway_end;
  for (int i = 1; i < 5; ++i) l.Set(i, mid - 2, kCellWall), l.Set(i, mid + 2, kCellWall);
  l.Set(4, mid - 1, kCellWall);
  l.Set(4, mid + 1, kCellWall);
  for (int i = 5; i < he; ++i) l.Set(i, mid - 1, kCellWall), l.Set(i, mid + 1, kCellWall);
  for (int j = 0; j < size; ++j) {
    if (j != mid) l.Set(he, j, kCellWall);
    l.Set(he + 2, j, kCellWall);
  }
  const uint8_t key = KeyCell(kColorGreen), ball = BallCell(kColorGreen);
  l.Set(1, mid - 1, c.start_key ? key : ball);
  l.Set(he + 1, mid - 2, c.top_key ? key : ball);
  l.Set(he + 1, mid + 2, c.top_key ? ball : key);
  return l;
}

// Reads the choices back (hallway_end from success_pos' column) and checks every cell, the agent and TaskState.
MemoryChoices CheckMemory(Task task, const TaskLayout& l) {
  const TaskSpec& spec = Spec(task);
  const int size = spec.params.size, mid = size / 2;
  MemoryChoices c;
  EXPECT_EQ(l.width, size);
  EXPECT_EQ(l.height, size);
  c.hallway_end = l.state.target_x - 1;
  if (spec.params.random_start) {
    EXPECT_TRUE(c.hallway_end >= 4 && c.hallway_end <= size - 3) << c.hallway_end;
  } else {
    EXPECT_EQ(c.hallway_end, size - 3);
  }
  if (c.hallway_end < 4 || c.hallway_end > size - 3) return c;
  c.start_key = l.At(1, mid - 1) == KeyCell(kColorGreen);
  c.top_key = l.At(c.hallway_end + 1, mid - 2) == KeyCell(kColorGreen);
  const TaskLayout want = MemoryGrid(size, c);
  for (int y = 0; y < size; ++y)
    for (int x = 0; x < size; ++x) EXPECT_EQ(l.At(x, y), want.At(x, y)) << x << "," << y;
  EXPECT_EQ(l.agent_y, mid);
  EXPECT_TRUE(l.agent_x >= 1 && l.agent_x <= c.hallway_end) << l.agent_x;
  EXPECT_EQ(l.agent_dir, 0);
  EXPECT_TRUE(AgentOnEmptyCell(l));
  // success_pos is next to the end object of the start object's type, failure_pos next to the other.
  const int success_y = c.start_key == c.top_key ? mid - 1 : mid + 1;
  EXPECT_EQ(l.state.target_y, success_y);
  EXPECT_EQ(l.state.other_x, c.hallway_end + 1);
  EXPECT_EQ(l.state.other_y, 2 * mid - success_y);
  EXPECT_EQ(l.state.mission, (std::array<uint8_t, kMissionInts>{}));
  EXPECT_EQ(MissionText(task, l.state), "go to the matching object at the end of the hallway");
  EXPECT_EQ(l.state.obstacles, TaskState{}.obstacles);
  return c;
}

TEST(MemoryLayout, GoldenLayoutsPassTheChecks) {
  for (std::string_view id : kIds) {
    const Task task = TaskNamed(id);
    for (const TaskLayout& l : GoldenInitialLayouts(task)) CheckMemory(task, l);
  }
}

TEST(MemoryLayout, PureAndVaried) {
  for (std::string_view id : kIds) ExpectPureAndVaried(TaskNamed(id));
}

TEST(MemoryLayout, InvariantsAndShares) {
  for (std::string_view id : kIds) {
    const Task task = TaskNamed(id);
    SCOPED_TRACE(id);
    const int failures = FailureCount();
    const int size = Spec(task).params.size;
    const bool random = Spec(task).params.random_start;
    std::map<int, int> ends;
    std::map<std::pair<int, int>, int> agent_x;  // (hallway_end, x)
    int start_key = 0, top_key = 0, success_top = 0, joint[2][2] = {};
    for (int i = 0; i < kDraws; ++i) {
      const TaskLayout l = DrawLayout(task, i);
      const MemoryChoices c = CheckMemory(task, l);
      if (FailureCount() > failures) return;
      ++ends[c.hallway_end];
      ++agent_x[{c.hallway_end, l.agent_x}];
      start_key += c.start_key;
      top_key += c.top_key;
      success_top += l.state.target_y == size / 2 - 1;
      ++joint[c.start_key][c.top_key];
    }
    const int lo = random ? 4 : size - 3, hi = size - 3;
    for (int he = lo; he <= hi; ++he) {
      const double p_end = 1.0 / (hi - lo + 1);
      ExpectShareNear(ends[he], kDraws, p_end, "hallway_end " + std::to_string(he));
      for (int x = 1; x <= he; ++x) {
        ExpectShareNear(agent_x[{he, x}], kDraws, p_end / he,
                        "hallway_end " + std::to_string(he) + ", agent column " + std::to_string(x));
      }
    }
    EXPECT_EQ(static_cast<int>(ends.size()), hi - lo + 1);
    ExpectShareNear(start_key, kDraws, 0.5, "start object is a key");
    ExpectShareNear(top_key, kDraws, 0.5, "top end object is a key");
    ExpectShareNear(success_top, kDraws, 0.5, "success on top");
    for (int a = 0; a < 2; ++a)
      for (int b = 0; b < 2; ++b) ExpectShareNear(joint[a][b], kDraws, 0.25, "start and top objects");
  }
}

}  // namespace
}  // namespace gridppo::engine::memory_test
