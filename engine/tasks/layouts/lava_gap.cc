// LavaGap (envs/lavagap.py: LavaGapEnv._gen_grid): the agent at (1, 1) facing right, the goal at (w-2, h-2), and a
// lava column at x = _rand_int(2, w-2) over rows 1..h-2 with one gap at y = _rand_int(1, h-1).
#include "engine/tasks/layouts/generators.h"
#include "engine/tasks/layouts/placement.h"

namespace gridppo::engine {

TaskLayout GenerateLavaGap(const TaskSpec& spec, Draws& d) {
  const int w = spec.width, h = spec.height;
  TaskLayout l = BorderedTaskLayout(w, h);
  l.Set(w - 2, h - 2, kCellGoal);
  const int gx = d.Int(2, w - 2), gy = d.Int(1, h - 1);
  VertWall(l, gx, 1, h - 2, kCellLava);
  l.Set(gx, gy, kCellEmpty);
  return l;
}

}  // namespace gridppo::engine
