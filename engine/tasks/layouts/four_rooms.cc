// FourRooms (envs/fourrooms.py: FourRoomsEnv._gen_grid): a wall cross at x = y = 9 with one gap per arm, drawn in
// _gen_grid's order, then the agent anywhere empty with a random direction, then the goal anywhere else.
#include "engine/tasks/layouts/generators.h"
#include "engine/tasks/layouts/placement.h"

namespace gridppo::engine {

TaskLayout GenerateFourRooms(const TaskSpec& spec, Draws& d) {
  TaskLayout l = BorderedTaskLayout(spec.width, spec.height);
  const int mid = spec.width / 2, last = spec.width - 1;  // 9 and 18
  VertWall(l, mid, 0);
  HorzWall(l, 0, mid);
  l.Set(mid, d.Int(1, mid), kCellEmpty);
  l.Set(d.Int(1, mid), mid, kCellEmpty);
  l.Set(d.Int(mid + 1, last), mid, kCellEmpty);
  l.Set(mid, d.Int(mid + 1, last), kCellEmpty);
  l.agent_x = l.agent_y = -1;
  PlaceAgent(l, d, WholeGrid(l));
  PlaceObj(l, d, kCellGoal, WholeGrid(l));
  return l;
}

}  // namespace gridppo::engine
