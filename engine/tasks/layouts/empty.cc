// Empty (envs/empty.py: EmptyEnv._gen_grid): the border, the goal at (w-2, h-2), the agent at (1, 1) facing right,
// or for the Random ids anywhere empty with a random direction (place_agent, after the goal is down).
#include "engine/tasks/layouts/generators.h"
#include "engine/tasks/layouts/placement.h"

namespace gridppo::engine {

TaskLayout GenerateEmpty(const TaskSpec& spec, Draws& d) {
  TaskLayout l = BorderedTaskLayout(spec.width, spec.height);
  l.Set(spec.width - 2, spec.height - 2, kCellGoal);
  if (spec.params.random_start) PlaceAgent(l, d, WholeGrid(l));
  return l;
}

}  // namespace gridppo::engine
