// DoorKey (envs/doorkey.py: DoorKeyEnv._gen_grid), in its draw order: the goal at (w-2, h-2); a wall column at
// split = _rand_int(2, w-2); the agent left of it; a locked yellow door in the column at y = _rand_int(1, w-2) (never
// the bottom row); the yellow key on an empty left cell other than the agent's.
#include "engine/tasks/layouts/generators.h"
#include "engine/tasks/layouts/placement.h"

namespace gridppo::engine {

TaskLayout GenerateDoorKey(const TaskSpec& spec, Draws& d) {
  const int w = spec.width, h = spec.height;
  TaskLayout l = BorderedTaskLayout(w, h);
  l.Set(w - 2, h - 2, kCellGoal);
  const int split = d.Int(2, w - 2);
  VertWall(l, split, 0);
  PlaceAgent(l, d, {0, 0, split, h});
  l.Set(split, d.Int(1, w - 2), DoorCell(kColorYellow, kDoorLocked));
  PlaceObj(l, d, KeyCell(kColorYellow), {0, 0, split, h});
  return l;
}

}  // namespace gridppo::engine
