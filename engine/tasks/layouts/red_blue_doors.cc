// RedBlueDoors (envs/redbluedoors.py: RedBlueDoorEnv._gen_grid), in its draw order: a 2*size x size grid with a
// size x size room walled from x = size / 2 (the columns left and right of it stay empty and unreachable); the agent
// anywhere empty in the room with a uniform direction; a closed red door at (size / 2, _rand_int(1, size - 1)) in
// the room's left wall, then a closed blue one at (size / 2 + size - 1, _rand_int(1, size - 1)) in its right wall.
// TaskState.target = the red door's cell, other = the blue door's.
#include "engine/tasks/layouts/generators.h"
#include "engine/tasks/layouts/placement.h"

namespace gridppo::engine {

TaskLayout GenerateRedBlueDoors(const TaskSpec& spec, Draws& d) {
  const int size = spec.params.size, left = size / 2, right = size / 2 + size - 1;
  TaskLayout l = BorderedTaskLayout(spec.width, spec.height);
  WallRect(l, left, 0, size, size);
  PlaceAgent(l, d, PlacementRect(l, left, 0, size, size));
  const int red_y = d.Int(1, size - 1);
  l.Set(left, red_y, DoorCell(kColorRed, kDoorClosed));
  const int blue_y = d.Int(1, size - 1);
  l.Set(right, blue_y, DoorCell(kColorBlue, kDoorClosed));
  l.state.target_x = static_cast<uint8_t>(left);
  l.state.target_y = static_cast<uint8_t>(red_y);
  l.state.other_x = static_cast<uint8_t>(right);
  l.state.other_y = static_cast<uint8_t>(blue_y);
  return l;
}

}  // namespace gridppo::engine
