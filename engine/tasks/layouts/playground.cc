// Playground (envs/playground.py: PlaygroundEnv._gen_grid), in its draw order: the border; for each of the 3x3
// rooms (rows outer, columns inner) its right wall with a door (row, then a uniform colour) unless it is in the last
// column, and its bottom wall with a door (column, then colour) unless it is in the last row: 12 closed doors, none
// overwritten by a later wall (doors sit strictly inside their wall segment); the agent anywhere empty with a random
// direction; then 12 objects, each a uniform type of key, ball and (empty) box and a uniform colour, on a uniform
// empty cell. No mission.
//
// The 13 placements over the whole grid share one mask of its empty cells (EmptyCellMask), each taking its cell out:
// the same uniform picks in the same order as PlaceAgent and PlaceObj, without rescanning 361 cells each.

#include "engine/tasks/layouts/generators.h"
#include "engine/tasks/layouts/placement.h"

namespace gridppo::engine {

TaskLayout GeneratePlayground(const TaskSpec& spec, Draws& d) {
  const int w = spec.width, h = spec.height;
  TaskLayout l = BorderedTaskLayout(w, h);
  const int room_w = w / 3, room_h = h / 3;
  for (int j = 0; j < 3; ++j) {
    for (int i = 0; i < 3; ++i) {
      const int xl = i * room_w, yt = j * room_h, xr = xl + room_w, yb = yt + room_h;
      if (i + 1 < 3) {
        VertWall(l, xr, yt, room_h);
        const int y = d.Int(yt + 1, yb - 1);
        l.Set(xr, y, DoorCell(RandColor(d), kDoorClosed));
      }
      if (j + 1 < 3) {
        HorzWall(l, xl, yb, room_w);
        const int x = d.Int(xl + 1, xr - 1);
        l.Set(x, yb, DoorCell(RandColor(d), kDoorClosed));
      }
    }
  }
  EmptyCellMask empty(l);
  const Cell agent = empty.Take(d);
  l.agent_x = agent.x;
  l.agent_y = agent.y;
  l.agent_dir = d.Int(0, 4);
  for (int i = 0; i < 12; ++i) {
    const int type = d.Int(0, 3);
    const int color = RandColor(d);
    const Cell c = empty.Take(d);
    l.Set(c.x, c.y, PickableCell(kKeyBallBox[type], color));
  }
  return l;
}

}  // namespace gridppo::engine
