// GoToObject (envs/gotoobject.py: GoToObjectEnv._gen_grid), in its draw order: numObjs objects of distinct
// (type, colour) pairs, type key, ball or box and colour uniform (Minigrid redraws a pair it already has: each
// object is uniform over the unused pairs, DrawUnused), each on a uniform empty cell (the agent is not placed yet);
// then the agent anywhere empty with a uniform direction; then the target, one of the objects.
// TaskState.target = the target's cell, mission = [its type, its colour, 0, 0].
#include <cassert>

#include "engine/tasks/layouts/generators.h"
#include "engine/tasks/layouts/placement.h"

namespace gridppo::engine {

TaskLayout GenerateGoToObject(const TaskSpec& spec, Draws& d) {
  const int n = spec.params.count;
  assert(n >= 1 && n <= 8);
  TaskLayout l = BorderedTaskLayout(spec.width, spec.height);
  l.agent_x = l.agent_y = -1;  // reset's agent_pos while _gen_grid places the objects
  LooseObject objects[8];
  [[maybe_unused]] const bool placed = PlaceDistinctObjects(l, d, n, objects, nullptr);
  assert(placed);  // 2 objects in at least 16 inner cells
  PlaceAgent(l, d, WholeGrid(l));
  const LooseObject& target = objects[d.Int(0, n)];
  l.state.target_x = static_cast<uint8_t>(target.pos.x);
  l.state.target_y = static_cast<uint8_t>(target.pos.y);
  l.state.mission = {target.type, target.color, 0, 0};
  return l;
}

}  // namespace gridppo::engine
