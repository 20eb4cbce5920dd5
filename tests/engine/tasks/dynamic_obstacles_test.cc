// Dynamic-Obstacles against envs/dynamicobstacles.py, both halves. The generator (engine/tasks/layouts/dynamic_obstacles.cc):
// each layout's invariants (checked on the real Minigrid's layouts of the golden traces too), the shares that follow
// from _gen_grid over 20,000 layouts per id (every cell's share of balls and of the agent, ball 0's cell, the agent
// facing a ball, also against the real Minigrid's), and the bound on place_obj's max_tries failure that the uniform
// pick ignores. The step's moves (engine/tasks/rules/dynamic_obstacles.h, MoveObstacles): from fixed states, each outcome's
// share against the rule "with k of the square's n cells eligible, stay with probability (1 - k/n)^101, else a
// uniform eligible cell; later balls see earlier moves", and the same moves for the same (seed, env, episode, step).
#include "engine/tasks/rules/dynamic_obstacles.h"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "engine/batched_env.h"
#include "engine/mission.h"
#include "gen_test_util.h"

namespace gridppo::engine::dynamic_obstacles_test {
namespace {

using namespace gen_test;
using Positions = std::array<std::array<uint8_t, 2>, kMaxObstacles>;

constexpr std::array<std::string_view, 6> kIds = {
    "MiniGrid-Dynamic-Obstacles-5x5-v0", "MiniGrid-Dynamic-Obstacles-Random-5x5-v0",
    "MiniGrid-Dynamic-Obstacles-6x6-v0", "MiniGrid-Dynamic-Obstacles-Random-6x6-v0",
    "MiniGrid-Dynamic-Obstacles-8x8-v0", "MiniGrid-Dynamic-Obstacles-16x16-v0"};

// Episodes (of 100,000 reset seeds of the real Minigrid) where the agent starts facing a ball:
//   PYTHONPATH=<minigrid 2.3.1 and gymnasium 0.29.1> python3 -c "import gymnasium as gym,minigrid;
//   minigrid.register_minigrid_envs();e=gym.make('MiniGrid-Dynamic-Obstacles-5x5-v0').unwrapped;print(sum(bool(
//   e.reset(seed=s) and e.grid.get(*e.front_pos) is not None and e.grid.get(*e.front_pos).type=='ball')
//   for s in range(100000)))"
// (one line; the same for the other ids).
constexpr int kRefSeeds = 100000;
constexpr std::array<int, 6> kRefFacesBall = {28392, 17936, 21392, 15799, 11772, 4191};

// Minigrid's layout: the border, the goal at (w-2, h-2), n blue balls and nothing else inside, TaskState.obstacles
// on the n balls (the rest zero), the agent at (1, 1) facing right or (Random) on any empty cell.
void CheckDynamic(Task task, const TaskLayout& l) {
  const TaskSpec& spec = Spec(task);
  const int w = spec.width, h = spec.height, n = spec.params.count;
  EXPECT_EQ(l.width, w);
  EXPECT_EQ(l.height, h);
  EXPECT_TRUE(HasBorder(l));
  EXPECT_EQ(l.At(w - 2, h - 2), kCellGoal);
  int balls = 0;
  for (int y = 1; y < h - 1; ++y) {
    for (int x = 1; x < w - 1; ++x) {
      const uint8_t c = l.At(x, y);
      if (x == w - 2 && y == h - 2) continue;
      EXPECT_TRUE(c == kCellEmpty || c == BallCell(kColorBlue)) << x << "," << y;
      balls += c != kCellEmpty;
    }
  }
  EXPECT_EQ(balls, n);
  std::set<std::pair<int, int>> cells;
  for (int i = 0; i < kMaxObstacles; ++i) {
    const auto [x, y] = l.state.obstacles[i];
    if (i >= n) {
      EXPECT_EQ(x, 0);
      EXPECT_EQ(y, 0);
      continue;
    }
    EXPECT_TRUE(l.Inside(x, y) && l.At(x, y) == BallCell(kColorBlue)) << "obstacle " << i;
    cells.insert({x, y});
  }
  EXPECT_EQ(static_cast<int>(cells.size()), n);
  EXPECT_TRUE(AgentOnEmptyCell(l));
  if (!spec.params.random_start) {
    EXPECT_EQ(l.agent_x, 1);
    EXPECT_EQ(l.agent_y, 1);
    EXPECT_EQ(l.agent_dir, 0);
  }
  EXPECT_EQ(l.state.mission, (std::array<uint8_t, kMissionInts>{}));
  EXPECT_EQ(l.state.target_x, kTargetGone);
  EXPECT_EQ(l.state.other_x, 0);
  EXPECT_EQ(MissionText(task, l.state), "get to the green goal square");
}

TEST(DynamicObstaclesLayout, GoldenLayoutsPassTheChecks) {
  for (std::string_view id : kIds) {
    const Task task = TaskNamed(id);
    for (const TaskLayout& l : GoldenInitialLayouts(task)) CheckDynamic(task, l);
  }
}

TEST(DynamicObstaclesLayout, PureAndVaried) {
  for (std::string_view id : kIds) ExpectPureAndVaried(TaskNamed(id));
}

// Minigrid's reset raises when a ball's 101 tries over the w x h grid all miss its k eligible cells. Summed over the
// balls of an id that is below 1e-12 (5x5: 9.2e-13), so a generator that always places the ball has Minigrid's
// layout distribution (given a reset that returns) to far below anything a test can see.
TEST(DynamicObstaclesLayout, MaxTriesFailureIsNegligible) {
  for (std::string_view id : kIds) {
    const TaskSpec& spec = Spec(TaskNamed(id));
    const int cells = spec.width * spec.height, inner = (spec.width - 2) * (spec.height - 2);
    double fail = 0;
    for (int i = 0; i < spec.params.count; ++i) {
      const int k = inner - 2 - i;  // minus the goal, the agent and the balls before
      ASSERT_GE(k, 1) << id;
      fail += std::pow(1.0 - static_cast<double>(k) / cells, 101);
    }
    EXPECT_LT(fail, 1e-12) << id;
  }
}

TEST(DynamicObstaclesLayout, InvariantsAndShares) {
  for (size_t k = 0; k < kIds.size(); ++k) {
    const Task task = TaskNamed(kIds[k]);
    SCOPED_TRACE(kIds[k]);
    const int failures = FailureCount();
    const TaskSpec& spec = Spec(task);
    const int w = spec.width, h = spec.height, n = spec.params.count, inner = (w - 2) * (h - 2);
    const bool random = spec.params.random_start;
    std::array<int, kMaxGridCells> ball_at{}, first_at{}, agent_at{};
    int dirs[4] = {}, faces_ball = 0;
    for (int i = 0; i < kDraws; ++i) {
      const TaskLayout l = DrawLayout(task, i);
      CheckDynamic(task, l);
      if (FailureCount() > failures) return;
      for (int j = 0; j < n; ++j) ++ball_at[l.state.obstacles[j][1] * w + l.state.obstacles[j][0]];
      ++first_at[l.state.obstacles[0][1] * w + l.state.obstacles[0][0]];
      ++agent_at[l.agent_y * w + l.agent_x];
      ++dirs[l.agent_dir];
      faces_ball += IsBallCell(FrontCell(l));
    }
    // Agent and balls are a uniform placement on distinct non-goal inner cells (the fixed agent's on all but (1, 1)).
    const int free = random ? inner - 1 : inner - 2;
    for (int y = 1; y < h - 1; ++y) {
      for (int x = 1; x < w - 1; ++x) {
        const bool goal = x == w - 2 && y == h - 2, fixed_agent = !random && x == 1 && y == 1;
        const std::string at = " at " + std::to_string(x) + "," + std::to_string(y);
        const double p_ball = goal || fixed_agent ? 0.0 : static_cast<double>(n) / free;
        ExpectShareNear(ball_at[y * w + x], int64_t{kDraws}, p_ball, "ball" + at);
        ExpectShareNear(first_at[y * w + x], kDraws, p_ball / n, "ball 0" + at);
        const double p_agent = random ? (goal ? 0.0 : 1.0 / free) : fixed_agent ? 1.0 : 0.0;
        ExpectShareNear(agent_at[y * w + x], kDraws, p_agent, "agent" + at);
      }
    }
    for (int d = 0; d < 4; ++d) {
      ExpectShareNear(dirs[d], kDraws, random ? 0.25 : d == 0 ? 1.0 : 0.0, "agent dir " + std::to_string(d));
    }
    // The front cell holds a ball with probability n / (inner - 2) when it is a non-goal inner cell: always for the
    // fixed start ((2, 1)), for the Random ids in the share of (agent cell, direction) pairs counted here.
    double p_front = static_cast<double>(n) / (inner - 2);
    if (random) {
      constexpr int kDx[4] = {1, 0, -1, 0}, kDy[4] = {0, 1, 0, -1};
      int pairs = 0;
      for (int y = 1; y < h - 1; ++y) {
        for (int x = 1; x < w - 1; ++x) {
          if (x == w - 2 && y == h - 2) continue;
          for (int d = 0; d < 4; ++d) {
            const int fx = x + kDx[d], fy = y + kDy[d];
            pairs += fx >= 1 && fx <= w - 2 && fy >= 1 && fy <= h - 2 && !(fx == w - 2 && fy == h - 2);
          }
        }
      }
      p_front *= pairs / (4.0 * (inner - 1));
    }
    ExpectShareNear(faces_ball, kDraws, p_front, "agent faces a ball");
    ExpectSameShare(faces_ball, kDraws, kRefFacesBall[k], kRefSeeds, "agent faces a ball");
  }
}

// ---- The step's moves ----

// A fixed state (a grid, the agent, the balls) from which MoveObstacles runs on a copy.
struct MoveBench {
  TaskLayout l;
  int n = 0;

  // The balls' cells after one step's moves drawn for (seed, env, episode, step); the plane must agree with them.
  Positions Move(uint64_t seed, uint64_t env, uint64_t episode, int step) const {
    TaskLayout c = l;
    uint8_t x = static_cast<uint8_t>(l.agent_x), y = static_cast<uint8_t>(l.agent_y);
    uint8_t dir = static_cast<uint8_t>(l.agent_dir), carrying = kCellEmpty;
    const CellEnv e{c.cells.data(), c.stride, c.width, c.height, &x, &y, &dir, &carrying, &c.state, step, 100.0, n,
                    seed, env, episode};
    DynamicObstaclesRules::MoveObstacles(e);
    int balls_before = 0, balls_after = 0;
    for (size_t i = 0; i < l.cells.size(); ++i) {
      balls_before += IsBallCell(l.cells[i]);
      balls_after += IsBallCell(c.cells[i]);
    }
    EXPECT_EQ(balls_after, balls_before);
    for (int i = 0; i < n; ++i) EXPECT_TRUE(IsBallCell(c.At(c.state.obstacles[i][0], c.state.obstacles[i][1])));
    return c.state.obstacles;
  }
};

// The rule, written out: ball by ball in order, the square's cells that are empty and not the agent's.
void ExpectedMoves(TaskLayout l, int n, int i, double p, std::map<Positions, double>& out) {
  if (i == n) {
    out[l.state.obstacles] += p;
    return;
  }
  const int ox = l.state.obstacles[i][0], oy = l.state.obstacles[i][1];
  const int x0 = std::max(ox - 1, 0), y0 = std::max(oy - 1, 0);
  const int x1 = std::min(x0 + 3, l.width), y1 = std::min(y0 + 3, l.height);
  std::vector<std::pair<int, int>> eligible;
  for (int x = x0; x < x1; ++x)
    for (int y = y0; y < y1; ++y)
      if (l.At(x, y) == kCellEmpty && !(x == l.agent_x && y == l.agent_y)) eligible.push_back({x, y});
  const int k = static_cast<int>(eligible.size()), cells = (x1 - x0) * (y1 - y0);
  const double stay = std::pow(1.0 - static_cast<double>(k) / cells, 101);
  ExpectedMoves(l, n, i + 1, p * stay, out);
  for (auto [x, y] : eligible) {
    TaskLayout m = l;
    m.Set(x, y, m.At(ox, oy));
    m.Set(ox, oy, kCellEmpty);
    m.state.obstacles[i] = {static_cast<uint8_t>(x), static_cast<uint8_t>(y)};
    ExpectedMoves(m, n, i + 1, p * (1 - stay) / k, out);
  }
}

// Every outcome's share over `samples` steps (env index and step vary, as in a batch) against the rule.
void ExpectMoveShares(const MoveBench& bench, int samples, const std::string& what) {
  std::map<Positions, double> expected;
  ExpectedMoves(bench.l, bench.n, 0, 1.0, expected);
  std::map<Positions, int> seen;
  const int failures = FailureCount();
  for (int s = 0; s < samples; ++s) {
    ++seen[bench.Move(77, static_cast<uint64_t>(s % 1000), 5, s / 1000 + 1)];
    if (FailureCount() > failures) return;
  }
  for (const auto& [pos, p] : expected) {
    std::string at;
    for (int i = 0; i < bench.n; ++i) at += " (" + std::to_string(pos[i][0]) + "," + std::to_string(pos[i][1]) + ")";
    ExpectShareNear(seen.count(pos) ? seen[pos] : 0, samples, p, what + ": balls to" + at);
  }
  for (const auto& [pos, count] : seen) EXPECT_TRUE(expected.count(pos)) << what << ": an outcome the rule never gives";
}

// A 5x5 room with the goal at (3, 3), the agent at (1, 1) and one ball at (2, 2): its square is the whole inside.
MoveBench OneBall() {
  MoveBench b;
  b.l = BorderedTaskLayout(5);
  b.l.Set(3, 3, kCellGoal);
  b.l.Set(2, 2, BallCell(kColorBlue));
  b.l.agent_x = b.l.agent_y = 1;
  b.l.state.obstacles[0] = {2, 2};
  b.n = 1;
  return b;
}

constexpr int kMoveSamples = 200000;

TEST(DynamicObstaclesMoves, AgentAndGoalBlockTheirCells) {
  // 6 of the 9 cells are eligible (not the agent's, the goal's or the ball's own): each 1/6, staying (1/3)^101.
  ExpectMoveShares(OneBall(), kMoveSamples, "agent and goal in the square");
}

TEST(DynamicObstaclesMoves, OnlyOneFreeCell) {
  MoveBench b = OneBall();
  const std::pair<int, int> walls[] = {{2, 1}, {1, 2}, {3, 2}, {1, 3}, {2, 3}};
  for (auto [x, y] : walls) b.l.Set(x, y, kCellWall);
  // (3, 1) is the one eligible cell: the ball stays with probability (8/9)^101 = 6.8e-6, else moves there.
  ExpectMoveShares(b, kMoveSamples, "one free cell");
}

TEST(DynamicObstaclesMoves, NoFreeCellStays) {
  MoveBench b = OneBall();
  const std::pair<int, int> walls[] = {{2, 1}, {3, 1}, {1, 2}, {3, 2}, {1, 3}, {2, 3}};
  for (auto [x, y] : walls) b.l.Set(x, y, kCellWall);
  for (int s = 0; s < 1000; ++s) EXPECT_EQ(b.Move(77, static_cast<uint64_t>(s), 5, 1), b.l.state.obstacles);
}

TEST(DynamicObstaclesMoves, LaterBallsSeeEarlierMoves) {
  // Two balls whose squares overlap in a 6x6 room, the agent at (3, 2) between them: ball 1's options depend on
  // where ball 0 went (and on the cell it left).
  MoveBench b;
  b.l = BorderedTaskLayout(6);
  b.l.Set(4, 4, kCellGoal);
  b.l.Set(2, 2, BallCell(kColorBlue));
  b.l.Set(3, 3, BallCell(kColorBlue));
  b.l.agent_x = 3;
  b.l.agent_y = 2;
  b.l.state.obstacles[0] = {2, 2};
  b.l.state.obstacles[1] = {3, 3};
  b.n = 2;
  ExpectMoveShares(b, kMoveSamples, "two balls");
}

TEST(DynamicObstaclesMoves, SameDrawsForTheSameStep) {
  const MoveBench b = OneBall();
  std::set<Positions> outcomes;
  for (int s = 1; s <= 50; ++s) {
    const Positions p = b.Move(9, 3, 4, s);
    EXPECT_EQ(p, b.Move(9, 3, 4, s));
    outcomes.insert(p);
    outcomes.insert(b.Move(9, 3, static_cast<uint64_t>(s) + 4, 1));
    outcomes.insert(b.Move(9, static_cast<uint64_t>(s) + 3, 4, 1));
    outcomes.insert(b.Move(static_cast<uint64_t>(s) + 9, 3, 4, 1));
  }
  EXPECT_EQ(outcomes.size(), 6u);  // each of the six cells is reached by changing any of the four
}

// The same rule through BatchedEnv's step (the kernel's env index, episode and step feed the draws): a fixed
// two-ball state of Dynamic-Obstacles-5x5 forced on every env, one `left` step (which moves nothing but the balls),
// the balls' cells over 4096 envs x 25 seeds.
TEST(DynamicObstaclesMoves, BatchedEnvStepMovesByTheRule) {
  const Task task = TaskNamed("MiniGrid-Dynamic-Obstacles-5x5-v0");
  TaskLayout start = BorderedTaskLayout(5);
  start.Set(3, 3, kCellGoal);
  start.Set(2, 2, BallCell(kColorBlue));
  start.Set(1, 3, BallCell(kColorBlue));
  start.agent_x = start.agent_y = 1;
  start.state.obstacles[0] = {2, 2};
  start.state.obstacles[1] = {1, 3};
  std::map<Positions, double> expected;
  ExpectedMoves(start, 2, 0, 1.0, expected);
  EnvConfig config;
  config.task = task;
  constexpr int kEnvs = 4096, kSeeds = 25;
  std::map<Positions, int> seen;
  for (int seed = 0; seed < kSeeds; ++seed) {
    BatchedEnv env(config, kEnvs, static_cast<uint64_t>(seed));
    env.Reset();
    for (int e = 0; e < kEnvs; ++e) env.SetTaskLayout(e, start);
    const std::vector<uint8_t> left(kEnvs, kLeft);
    env.Step(left);
    for (int e = 0; e < kEnvs; ++e) {
      ASSERT_FALSE(env.terminated()[e] || env.truncated()[e]);
      ++seen[env.task_layout(e).state.obstacles];
    }
  }
  for (const auto& [pos, p] : expected) {
    ExpectShareNear(seen.count(pos) ? seen[pos] : 0, kEnvs * kSeeds, p,
                    "balls to (" + std::to_string(pos[0][0]) + "," + std::to_string(pos[0][1]) + ") (" +
                        std::to_string(pos[1][0]) + "," + std::to_string(pos[1][1]) + ")");
  }
  for (const auto& [pos, count] : seen) EXPECT_TRUE(expected.count(pos)) << "an outcome the rule never gives";
}

// Two batches of one seed step identically (layouts and moves), another seed's do not; the balls do move.
TEST(DynamicObstaclesMoves, BatchedEnvRepeatsForTheSameSeed) {
  EnvConfig config;
  config.task = TaskNamed("MiniGrid-Dynamic-Obstacles-8x8-v0");
  BatchedEnv a(config, 16, 42), b(config, 16, 42), c(config, 16, 43);
  for (BatchedEnv* env : {&a, &b, &c}) env->Reset();
  for (int e = 0; e < 16; ++e) EXPECT_EQ(a.task_layout(e), GenerateTaskLayout(config.task, 42, e, 0));
  const std::vector<uint8_t> left(16, kLeft);
  int moved = 0, differ = 0;
  for (int step = 0; step < 100; ++step) {
    const TaskLayout before = a.task_layout(3);
    for (BatchedEnv* env : {&a, &b, &c}) env->Step(left);
    for (int e = 0; e < 16; ++e) ASSERT_EQ(a.task_layout(e), b.task_layout(e)) << "step " << step << " env " << e;
    moved += a.task_layout(3).state.obstacles != before.state.obstacles;
    differ += a.task_layout(3) != c.task_layout(3);
  }
  EXPECT_GT(moved, 90);
  EXPECT_EQ(differ, 100);
}

}  // namespace
}  // namespace gridppo::engine::dynamic_obstacles_test
