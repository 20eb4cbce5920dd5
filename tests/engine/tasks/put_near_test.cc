// PutNear's generator (engine/tasks/layouts/put_near.cc) against envs/putnear.py: each layout's invariants (checked on the
// real Minigrid's layouts of the golden traces too: n objects of distinct (type, colour) at Chebyshev distance >= 2
// from each other, the object to move and the target two different ones), and over 20,000 layouts per id the shares
// that follow from _gen_grid: types and colours of both, the two alike, and the positions, whose exact distribution
// (near_obj makes them depend on the placement order) is enumerated here from the rule: every cell's share of
// objects and of the agent, every (move, target) pair of cells for two objects, the two at distance 2, the agent
// facing the object to move. The last two also against the real Minigrid's.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdlib>
#include <map>
#include <string>
#include <utility>

#include "engine/mission.h"
#include "gen_test_util.h"

namespace gridppo::engine::put_near_test {
namespace {

using namespace gen_test;

constexpr std::array<std::string_view, 2> kIds = {"MiniGrid-PutNear-6x6-N2-v0", "MiniGrid-PutNear-8x8-N3-v0"};

// Episodes (of 100,000 reset seeds of the real Minigrid) where the object to move and the target are at Chebyshev
// distance 2, and where the agent faces the object to move:
//   PYTHONPATH=<minigrid 2.3.1 and gymnasium 0.29.1> python3 -c "import gymnasium as gym,minigrid;
//   minigrid.register_minigrid_envs();e=gym.make('MiniGrid-PutNear-6x6-N2-v0').unwrapped;print(sum(bool(
//   e.reset(seed=s) and max(abs(e.move_pos[0]-e.target_pos[0]),abs(e.move_pos[1]-e.target_pos[1]))==2)
//   for s in range(100000)))"
// and the same with `tuple(e.front_pos)==tuple(e.move_pos)` after `and` (one line each; the same for the other id).
constexpr int kRefSeeds = 100000;
constexpr std::array<int, 2> kRefDistance2 = {65523, 31736};
constexpr std::array<int, 2> kRefFacesMove = {5182, 2562};

int Chebyshev(int ax, int ay, int bx, int by) { return std::max(std::abs(ax - bx), std::abs(ay - by)); }

// Minigrid's layout: the border; inside only empty cells and n keys, balls or empty boxes, no two alike and no two
// within Chebyshev distance 1; the agent on an empty cell; target_pos and move_pos (TaskState.other) on two
// different objects, the mission their types and colours.
void CheckPutNear(Task task, const TaskLayout& l) {
  EXPECT_EQ(l.width, Spec(task).width);
  EXPECT_TRUE(HasBorder(l));
  EXPECT_TRUE(AgentOnEmptyCell(l));
  std::array<std::array<int, 4>, 8> seen{};  // x, y, type, colour
  int n = 0;
  for (int y = 1; y < l.height - 1; ++y) {
    for (int x = 1; x < l.width - 1; ++x) {
      const uint8_t c = l.At(x, y);
      if (c == kCellEmpty) continue;
      EXPECT_TRUE(IsKeyCell(c) || IsBallCell(c) || c == BoxCell(CellColor(c))) << x << "," << y;
      if (n == 8) continue;
      seen[n] = {x, y, kCellTable[c].triple[0], kCellTable[c].triple[1]};
      for (int j = 0; j < n; ++j) {
        EXPECT_FALSE(seen[j][2] == seen[n][2] && seen[j][3] == seen[n][3]);
        EXPECT_GE(Chebyshev(x, y, seen[j][0], seen[j][1]), 2);
      }
      ++n;
    }
  }
  EXPECT_EQ(n, Spec(task).params.count);
  const int tx = l.state.target_x, ty = l.state.target_y, mx = l.state.other_x, my = l.state.other_y;
  EXPECT_TRUE(l.Inside(tx, ty) && IsObjectCell(l.At(tx, ty)));
  EXPECT_TRUE(l.Inside(mx, my) && IsObjectCell(l.At(mx, my)));
  EXPECT_FALSE(tx == mx && ty == my);
  if (!l.Inside(tx, ty) || !l.Inside(mx, my)) return;
  const auto &t = kCellTable[l.At(tx, ty)].triple, &m = kCellTable[l.At(mx, my)].triple;
  EXPECT_EQ(l.state.mission, (std::array<uint8_t, kMissionInts>{m[0], m[1], t[0], t[1]}));
  EXPECT_EQ(MissionText(task, l.state), "put the " + std::string(ColorName(m[1])) + " " +
                                            std::string(ObjectName(m[0])) + " near the " +
                                            std::string(ColorName(t[1])) + " " + std::string(ObjectName(t[0])));
  EXPECT_EQ(l.state.obstacles, TaskState{}.obstacles);
}

// The exact distribution of the positions, enumerated from _gen_grid: object i uniform over the inner cells at
// Chebyshev distance >= 2 from objects 0..i-1, the agent uniform over the other inner cells, the object to move
// uniform among the n, the target uniform among the others.
struct PutNearExact {
  int side = 0, n = 0;
  std::array<double, kMaxGridCells> object_at{}, agent_at{};  // by y * (side + 2) + x
  std::map<std::pair<int, int>, double> move_target;          // (move cell, target cell)
  double distance2 = 0, faces_move = 0;

  PutNearExact(int side_, int n_) : side(side_), n(n_) {
    std::array<int, 8> cells{};
    Place(cells, 0, 1.0);
  }
  int Index(int x, int y) const { return y * (side + 2) + x; }
  void Place(std::array<int, 8>& cells, int i, double weight) {
    if (i == n || i == static_cast<int>(cells.size())) return Leaf(cells, weight);
    std::array<int, 64> eligible{};
    int k = 0;
    for (int y = 1; y <= side; ++y) {
      for (int x = 1; x <= side; ++x) {
        bool ok = true;
        for (int j = 0; j < i; ++j) ok &= Chebyshev(x, y, cells[j] % (side + 2), cells[j] / (side + 2)) >= 2;
        if (ok) eligible[k++] = Index(x, y);
      }
    }
    ASSERT_GT(k, 0);
    for (int e = 0; e < k; ++e) {
      cells[i] = eligible[e];
      Place(cells, i + 1, weight / k);
    }
  }
  void Leaf(const std::array<int, 8>& cells, double weight) {
    const int free = side * side - n;
    auto occupied = [&](int c) { return std::find(cells.begin(), cells.begin() + n, c) != cells.begin() + n; };
    for (int i = 0; i < n; ++i) object_at[cells[i]] += weight;
    for (int y = 1; y <= side; ++y)
      for (int x = 1; x <= side; ++x)
        if (!occupied(Index(x, y))) agent_at[Index(x, y)] += weight / free;
    const double pair = weight / (n * (n - 1));
    for (int m = 0; m < n; ++m) {
      const int mx = cells[m] % (side + 2), my = cells[m] / (side + 2);
      // The agent faces the object from each free inner 4-neighbour, in one of 4 directions.
      constexpr int kDx[4] = {1, 0, -1, 0}, kDy[4] = {0, 1, 0, -1};
      int neighbours = 0;
      for (int d = 0; d < 4; ++d) {
        const int x = mx + kDx[d], y = my + kDy[d];
        neighbours += x >= 1 && x <= side && y >= 1 && y <= side && !occupied(Index(x, y));
      }
      faces_move += weight / n * neighbours / (4.0 * free);
      for (int t = 0; t < n; ++t) {
        if (t == m) continue;
        move_target[{cells[m], cells[t]}] += pair;
        distance2 += pair * (Chebyshev(mx, my, cells[t] % (side + 2), cells[t] / (side + 2)) == 2);
      }
    }
  }
};

TEST(PutNearLayout, GoldenLayoutsPassTheChecks) {
  for (std::string_view id : kIds) {
    const Task task = TaskNamed(id);
    for (const TaskLayout& l : GoldenInitialLayouts(task)) CheckPutNear(task, l);
  }
}

TEST(PutNearLayout, PureAndVaried) {
  for (std::string_view id : kIds) ExpectPureAndVaried(TaskNamed(id));
}

TEST(PutNearLayout, InvariantsAndShares) {
  for (size_t k = 0; k < kIds.size(); ++k) {
    const Task task = TaskNamed(kIds[k]);
    SCOPED_TRACE(kIds[k]);
    const int failures = FailureCount();
    const int n = Spec(task).params.count, side = Spec(task).width - 2;
    const PutNearExact exact(side, n);
    int move_type[3] = {}, move_color[kNumColors] = {}, target_type[3] = {}, target_color[kNumColors] = {};
    int same_type = 0, same_color = 0, dirs[4] = {}, distance2 = 0, faces_move = 0;
    std::array<int, kMaxGridCells> agent_at{}, object_at{};
    std::map<std::pair<int, int>, int> move_target;
    for (int i = 0; i < kDraws; ++i) {
      const TaskLayout l = DrawLayout(task, i);
      CheckPutNear(task, l);
      if (FailureCount() > failures) return;
      const auto& m = l.state.mission;
      ++move_type[m[0] - kObjKey];
      ++move_color[m[1]];
      ++target_type[m[2] - kObjKey];
      ++target_color[m[3]];
      same_type += m[0] == m[2];
      same_color += m[1] == m[3];
      ++dirs[l.agent_dir];
      ++agent_at[l.agent_y * l.width + l.agent_x];
      for (int y = 1; y <= side; ++y)
        for (int x = 1; x <= side; ++x) object_at[y * l.width + x] += l.At(x, y) != kCellEmpty;
      const int mx = l.state.other_x, my = l.state.other_y, tx = l.state.target_x, ty = l.state.target_y;
      ++move_target[{my * l.width + mx, ty * l.width + tx}];
      distance2 += Chebyshev(mx, my, tx, ty) == 2;
      int fx, fy;
      FrontCell(l, &fx, &fy);
      faces_move += fx == mx && fy == my;
    }
    for (int t = 0; t < 3; ++t) {
      ExpectShareNear(move_type[t], kDraws, 1.0 / 3, "move type " + std::to_string(t));
      ExpectShareNear(target_type[t], kDraws, 1.0 / 3, "target type " + std::to_string(t));
    }
    for (int c = 0; c < kNumColors; ++c) {
      ExpectShareNear(move_color[c], kDraws, 1.0 / 6, "move colour " + std::to_string(c));
      ExpectShareNear(target_color[c], kDraws, 1.0 / 6, "target colour " + std::to_string(c));
    }
    // Any two of the objects are a uniform ordered pair of distinct (type, colour) pairs: 5 of the 17 others share
    // the first's type, 2 its colour.
    ExpectShareNear(same_type, kDraws, 5.0 / 17, "move and target of one type");
    ExpectShareNear(same_color, kDraws, 2.0 / 17, "move and target of one colour");
    for (int d = 0; d < 4; ++d) ExpectShareNear(dirs[d], kDraws, 0.25, "agent dir " + std::to_string(d));
    double total = 0;
    for (int y = 1; y <= side; ++y) {
      for (int x = 1; x <= side; ++x) {
        const int c = y * (side + 2) + x;
        const std::string at = " at " + std::to_string(x) + "," + std::to_string(y);
        ExpectShareNear(object_at[c], kDraws, exact.object_at[c], "object" + at);
        ExpectShareNear(agent_at[c], kDraws, exact.agent_at[c], "agent" + at);
        total += exact.agent_at[c];
      }
    }
    EXPECT_NEAR(total, 1.0, 1e-9);
    if (n == 2) {
      ASSERT_GT(exact.move_target.size(), 100u);
      for (const auto& [cells, p] : exact.move_target) {
        ExpectShareNear(move_target[cells], kDraws, p,
                        "move at " + std::to_string(cells.first) + ", target at " + std::to_string(cells.second));
      }
      int unexpected = 0;
      for (const auto& [cells, count] : move_target) unexpected += exact.move_target.count(cells) ? 0 : count;
      EXPECT_EQ(unexpected, 0);
    }
    ExpectShareNear(distance2, kDraws, exact.distance2, "move and target at distance 2");
    ExpectShareNear(faces_move, kDraws, exact.faces_move, "agent faces the object to move");
    ExpectSameShare(distance2, kDraws, kRefDistance2[k], kRefSeeds, "move and target at distance 2");
    ExpectSameShare(faces_move, kDraws, kRefFacesMove[k], kRefSeeds, "agent faces the object to move");
  }
}

}  // namespace
}  // namespace gridppo::engine::put_near_test
