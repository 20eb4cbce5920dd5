// Dynamic-Obstacles (envs/dynamicobstacles.py: DynamicObstaclesEnv._gen_grid), in its draw order: the goal at
// (w-2, h-2); the agent at (1, 1) facing right, or for the Random ids anywhere empty with a uniform direction
// (place_agent); then n_obstacles blue balls, each on a uniform empty cell other than the agent's.
// TaskState.obstacles[i] = ball i's cell, in env.obstacles order (the step moves them, engine/tasks/
// dynamic_obstacles.h).
//
// Minigrid places each ball with place_obj(max_tries=100), which raises (and fails the reset) when its 101 tries
// over the whole w x h grid all miss the k eligible cells: probability (1 - k/(w h))^101, summed over the balls at
// most 9.2e-13 per reset over the registered ids (5x5, whose second ball has 6 of 25 cells). The uniform pick here
// is Minigrid's layout distribution given that the reset returned; dynamic_obstacles_test.cc recomputes the bound.
#include <cassert>
#include <optional>

#include "engine/tasks/layouts/generators.h"
#include "engine/tasks/layouts/placement.h"

namespace gridppo::engine {

TaskLayout GenerateDynamicObstacles(const TaskSpec& spec, Draws& d) {
  const int w = spec.width, h = spec.height, n = spec.params.count;
  assert(n >= 0 && n <= kMaxObstacles);
  TaskLayout l = BorderedTaskLayout(w, h);
  l.Set(w - 2, h - 2, kCellGoal);
  if (spec.params.random_start) {
    l.agent_x = l.agent_y = -1;
    PlaceAgent(l, d, WholeGrid(l));
  } else {
    l.agent_x = l.agent_y = 1;
    l.agent_dir = 0;
  }
  for (int i = 0; i < n; ++i) {
    const std::optional<Cell> c = PlaceObj(l, d, BallCell(kColorBlue), WholeGrid(l));
    assert(c);  // at least 6 eligible cells remain for the last ball of every id
    l.state.obstacles[i] = {static_cast<uint8_t>(c->x), static_cast<uint8_t>(c->y)};
  }
  return l;
}

}  // namespace gridppo::engine
