// GoToObject's generator (engine/tasks/layouts/go_to_object.cc) against envs/gotoobject.py: each layout's invariants
// (checked on the real Minigrid's layouts of the golden traces too: n keys, balls or empty boxes of distinct
// (type, colour), the target one of them), and over 20,000 layouts per id the shares that follow from _gen_grid
// (types and colours, two objects alike in type or colour, the agent's cell and direction, the agent next to the
// target), and the last against the real Minigrid's.
#include <gtest/gtest.h>

#include <array>
#include <cstdlib>
#include <string>

#include "engine/mission.h"
#include "gen_test_util.h"

namespace gridppo::engine::go_to_object_test {
namespace {

using namespace gen_test;

constexpr std::array<std::string_view, 2> kIds = {"MiniGrid-GoToObject-6x6-N2-v0", "MiniGrid-GoToObject-8x8-N2-v0"};

// Episodes (of 100,000 reset seeds of the real Minigrid) that start 4-adjacent to the target:
//   PYTHONPATH=<minigrid 2.3.1 and gymnasium 0.29.1> python3 -c "import gymnasium as gym,minigrid;
//   minigrid.register_minigrid_envs();e=gym.make('MiniGrid-GoToObject-6x6-N2-v0').unwrapped;print(sum(bool(
//   e.reset(seed=s) and abs(e.agent_pos[0]-e.target_pos[0])+abs(e.agent_pos[1]-e.target_pos[1])==1)
//   for s in range(100000)))"
// (one line; the same for the other id).
constexpr int kRefSeeds = 100000;
constexpr std::array<int, 2> kRefAdjacent = {19957, 9624};

struct Objects {
  int n = 0;
  std::array<uint8_t, 8> type{}, color{};
};

// Minigrid's layout: the border; inside only empty cells and n keys, balls or empty boxes, no two alike; the agent
// on an empty cell; target_pos on one of them, the mission its type and colour.
Objects CheckGoToObject(Task task, const TaskLayout& l) {
  Objects o;
  EXPECT_EQ(l.width, Spec(task).width);
  EXPECT_TRUE(HasBorder(l));
  EXPECT_TRUE(AgentOnEmptyCell(l));
  for (int y = 1; y < l.height - 1; ++y) {
    for (int x = 1; x < l.width - 1; ++x) {
      const uint8_t c = l.At(x, y);
      if (c == kCellEmpty) continue;
      EXPECT_TRUE(IsKeyCell(c) || IsBallCell(c) || c == BoxCell(CellColor(c))) << x << "," << y;
      if (o.n == 8) continue;
      o.type[o.n] = kCellTable[c].triple[0];
      o.color[o.n] = kCellTable[c].triple[1];
      for (int j = 0; j < o.n; ++j) EXPECT_FALSE(o.type[j] == o.type[o.n] && o.color[j] == o.color[o.n]);
      ++o.n;
    }
  }
  EXPECT_EQ(o.n, Spec(task).params.count);
  const int tx = l.state.target_x, ty = l.state.target_y;
  EXPECT_TRUE(l.Inside(tx, ty) && IsObjectCell(l.At(tx, ty))) << tx << "," << ty;
  if (!l.Inside(tx, ty)) return o;
  const auto& t = kCellTable[l.At(tx, ty)].triple;
  EXPECT_EQ(l.state.mission, (std::array<uint8_t, kMissionInts>{t[0], t[1], 0, 0}));
  EXPECT_EQ(MissionText(task, l.state),
            "go to the " + std::string(ColorName(t[1])) + " " + std::string(ObjectName(t[0])));
  EXPECT_EQ(l.state.other_x, 0);
  EXPECT_EQ(l.state.other_y, 0);
  EXPECT_EQ(l.state.obstacles, TaskState{}.obstacles);
  return o;
}

TEST(GoToObjectLayout, GoldenLayoutsPassTheChecks) {
  for (std::string_view id : kIds) {
    const Task task = TaskNamed(id);
    for (const TaskLayout& l : GoldenInitialLayouts(task)) CheckGoToObject(task, l);
  }
}

TEST(GoToObjectLayout, PureAndVaried) {
  for (std::string_view id : kIds) ExpectPureAndVaried(TaskNamed(id));
}

TEST(GoToObjectLayout, InvariantsAndShares) {
  for (size_t k = 0; k < kIds.size(); ++k) {
    const Task task = TaskNamed(kIds[k]);
    SCOPED_TRACE(kIds[k]);
    const int failures = FailureCount();
    const int n = Spec(task).params.count, side = Spec(task).width - 2, inner = side * side;
    ASSERT_EQ(n, 2);  // the pair shares below are for two objects
    int target_type[3] = {}, target_color[kNumColors] = {}, types[3] = {}, colors[kNumColors] = {};
    int same_type = 0, same_color = 0, dirs[4] = {}, adjacent = 0, front_object = 0;
    std::array<int, kMaxGridCells> agent_at{}, object_at{};
    for (int i = 0; i < kDraws; ++i) {
      const TaskLayout l = DrawLayout(task, i);
      const Objects o = CheckGoToObject(task, l);
      if (FailureCount() > failures) return;
      ++target_type[l.state.mission[0] - kObjKey];
      ++target_color[l.state.mission[1]];
      for (int j = 0; j < o.n; ++j) ++types[o.type[j] - kObjKey], ++colors[o.color[j]];
      same_type += o.type[0] == o.type[1];
      same_color += o.color[0] == o.color[1];
      ++dirs[l.agent_dir];
      ++agent_at[l.agent_y * l.width + l.agent_x];
      for (int y = 1; y <= side; ++y)
        for (int x = 1; x <= side; ++x) object_at[y * l.width + x] += l.At(x, y) != kCellEmpty;
      adjacent += std::abs(l.agent_x - l.state.target_x) + std::abs(l.agent_y - l.state.target_y) == 1;
      front_object += IsObjectCell(FrontCell(l));
    }
    for (int t = 0; t < 3; ++t) {
      ExpectShareNear(target_type[t], kDraws, 1.0 / 3, "target type " + std::to_string(t));
      ExpectShareNear(types[t], int64_t{n} * kDraws, 1.0 / 3, "object type " + std::to_string(t));
    }
    for (int c = 0; c < kNumColors; ++c) {
      ExpectShareNear(target_color[c], kDraws, 1.0 / 6, "target colour " + std::to_string(c));
      ExpectShareNear(colors[c], int64_t{n} * kDraws, 1.0 / 6, "object colour " + std::to_string(c));
    }
    // The second object is uniform over the 17 pairs unlike the first: 5 share its type, 2 its colour.
    ExpectShareNear(same_type, kDraws, 5.0 / 17, "two objects of one type");
    ExpectShareNear(same_color, kDraws, 2.0 / 17, "two objects of one colour");
    for (int d = 0; d < 4; ++d) ExpectShareNear(dirs[d], kDraws, 0.25, "agent dir " + std::to_string(d));
    for (int y = 1; y <= side; ++y) {
      for (int x = 1; x <= side; ++x) {
        const std::string at = " at " + std::to_string(x) + "," + std::to_string(y);
        ExpectShareNear(agent_at[y * (side + 2) + x], kDraws, 1.0 / inner, "agent" + at);
        ExpectShareNear(object_at[y * (side + 2) + x], kDraws, static_cast<double>(n) / inner, "object" + at);
      }
    }
    // Agent and target are a uniform ordered pair of distinct inner cells, 4 side (side - 1) of them adjacent.
    ExpectShareNear(adjacent, kDraws, 4.0 / (side * (side + 1)), "agent next to the target");
    ExpectShareNear(front_object, kDraws, static_cast<double>(n) / (side * (side + 1)), "agent faces an object");
    ExpectSameShare(adjacent, kDraws, kRefAdjacent[k], kRefSeeds, "agent next to the target");
  }
}

}  // namespace
}  // namespace gridppo::engine::go_to_object_test
