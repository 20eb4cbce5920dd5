// Fetch's generator (engine/tasks/layouts/fetch.cc) against envs/fetch.py: each layout's invariants (checked on the real
// Minigrid's layouts of the golden traces too), and over 20,000 layouts per id the shares that follow from
// _gen_grid (object types and colours, the target's look, the phrasing, the agent's cell and direction, how many
// objects look like the target, the front cell), and the front-cell share against the real Minigrid's.
#include <gtest/gtest.h>

#include <array>
#include <string>

#include "engine/mission.h"
#include "engine/tasks/layouts/placement.h"
#include "gen_test_util.h"

namespace gridppo::engine::fetch_test {
namespace {

using namespace gen_test;

constexpr std::array<std::string_view, 3> kIds = {"MiniGrid-Fetch-5x5-N2-v0", "MiniGrid-Fetch-6x6-N2-v0",
                                                   "MiniGrid-Fetch-8x8-N3-v0"};

// Episodes (of 100,000 reset seeds of the real Minigrid) where the agent faces an object:
//   PYTHONPATH=<minigrid 2.3.1 and gymnasium 0.29.1> python3 -c "import gymnasium as gym,minigrid;
//   minigrid.register_minigrid_envs();e=gym.make('MiniGrid-Fetch-5x5-N2-v0').unwrapped;print(sum(bool(e.reset(seed=s)
//   and e.grid.get(*e.front_pos) is not None and e.grid.get(*e.front_pos).type!='wall') for s in range(100000)))"
// (one line; the same for the other ids).
constexpr int kRefSeeds = 100000;
constexpr std::array<int, 3> kRefFrontObject = {16587, 9867, 7179};

// Minigrid's layout: the border, n keys or balls inside and nothing else, the agent on an empty cell, the mission
// naming one of the objects' looks with a phrasing 0-4 (MissionText its sentence), no other TaskState field set.
// Returns how many objects look like the target.
int CheckFetch(Task task, const TaskLayout& l) {
  const TaskSpec& spec = Spec(task);
  EXPECT_EQ(l.width, spec.width);
  EXPECT_EQ(l.height, spec.height);
  EXPECT_TRUE(HasBorder(l));
  EXPECT_TRUE(AgentOnEmptyCell(l));
  const auto& m = l.state.mission;
  EXPECT_TRUE(m[0] == kObjKey || m[0] == kObjBall);
  EXPECT_LT(m[1], kNumColors);
  EXPECT_LT(m[2], 5);
  EXPECT_EQ(m[3], 0);
  int objects = 0, like_target = 0;
  for (int y = 1; y < l.height - 1; ++y) {
    for (int x = 1; x < l.width - 1; ++x) {
      const uint8_t c = l.At(x, y);
      EXPECT_TRUE(c == kCellEmpty || IsKeyCell(c) || IsBallCell(c)) << x << "," << y;
      objects += c != kCellEmpty;
      like_target += c != kCellEmpty && kCellTable[c].triple[0] == m[0] && kCellTable[c].triple[1] == m[1];
    }
  }
  EXPECT_EQ(objects, spec.params.count);
  EXPECT_GE(like_target, 1);
  constexpr std::array<std::string_view, 5> kSyntax = {"get a", "go get a", "fetch a", "go fetch a",
                                                       "you must fetch a"};
  EXPECT_EQ(MissionText(task, l.state), std::string(kSyntax[m[2] % 5]) + " " + std::string(ColorName(m[1])) + " " +
                                            std::string(ObjectName(m[0])));
  TaskState rest = l.state;
  rest.mission = {};
  EXPECT_EQ(rest, TaskState{});
  return like_target;
}

TEST(FetchLayout, GoldenLayoutsPassTheChecks) {
  for (std::string_view id : kIds) {
    const Task task = TaskNamed(id);
    for (const TaskLayout& l : GoldenInitialLayouts(task)) CheckFetch(task, l);
  }
}

TEST(FetchLayout, PureAndVaried) {
  for (std::string_view id : kIds) ExpectPureAndVaried(TaskNamed(id));
}

TEST(FetchLayout, InvariantsAndShares) {
  for (size_t k = 0; k < kIds.size(); ++k) {
    const Task task = TaskNamed(kIds[k]);
    SCOPED_TRACE(kIds[k]);
    const int failures = FailureCount();
    const int n = Spec(task).params.count, side = Spec(task).width - 2, inner = side * side;
    int phrasing[5] = {}, target_key = 0, target_color[kNumColors] = {}, keys = 0, colors[kNumColors] = {};
    int dirs[4] = {}, one_like = 0, front_object = 0;
    std::array<int, kMaxGridCells> agent_at{}, object_at{};
    for (int i = 0; i < kDraws; ++i) {
      const TaskLayout l = DrawLayout(task, i);
      const int like = CheckFetch(task, l);
      if (FailureCount() > failures) return;
      ++phrasing[l.state.mission[2]];
      target_key += l.state.mission[0] == kObjKey;
      ++target_color[l.state.mission[1]];
      one_like += like == 1;
      ++dirs[l.agent_dir];
      ++agent_at[l.agent_y * l.width + l.agent_x];
      front_object += IsObjectCell(FrontCell(l));
      for (int y = 1; y <= side; ++y) {
        for (int x = 1; x <= side; ++x) {
          const uint8_t c = l.At(x, y);
          if (c == kCellEmpty) continue;
          ++object_at[y * l.width + x];
          keys += IsKeyCell(c);
          ++colors[CellColor(c)];
        }
      }
    }
    for (int p = 0; p < 5; ++p) ExpectShareNear(phrasing[p], kDraws, 0.2, "phrasing " + std::to_string(p));
    ExpectShareNear(target_key, kDraws, 0.5, "target is a key");
    for (int c = 0; c < kNumColors; ++c) {
      ExpectShareNear(target_color[c], kDraws, 1.0 / 6, "target colour " + std::to_string(c));
      ExpectShareNear(colors[c], int64_t{n} * kDraws, 1.0 / 6, "object colour " + std::to_string(c));
    }
    ExpectShareNear(keys, int64_t{n} * kDraws, 0.5, "object is a key");
    // The other n - 1 objects look like the target each with probability 1/2 * 1/6, independently.
    ExpectShareNear(one_like, kDraws, std::pow(11.0 / 12, n - 1), "only the target looks like the target");
    for (int d = 0; d < 4; ++d) ExpectShareNear(dirs[d], kDraws, 0.25, "agent dir " + std::to_string(d));
    // The agent and the objects are a uniform placement of n + 1 things on distinct inner cells: each inner cell
    // holds the agent with probability 1 / inner and an object with n / inner.
    for (int y = 1; y <= side; ++y) {
      for (int x = 1; x <= side; ++x) {
        const std::string at = " at " + std::to_string(x) + "," + std::to_string(y);
        ExpectShareNear(agent_at[y * (side + 2) + x], kDraws, 1.0 / inner, "agent" + at);
        ExpectShareNear(object_at[y * (side + 2) + x], kDraws, static_cast<double>(n) / inner, "object" + at);
      }
    }
    // The front cell is inner for 4 side (side - 1) of the 4 inner (cell, direction) pairs, and then holds an
    // object with probability n / (inner - 1): n / (side (side + 1)).
    ExpectShareNear(front_object, kDraws, static_cast<double>(n) / (side * (side + 1)), "agent faces an object");
    ExpectSameShare(front_object, kDraws, kRefFrontObject[k], kRefSeeds, "agent faces an object");
  }
}

}  // namespace
}  // namespace gridppo::engine::fetch_test
