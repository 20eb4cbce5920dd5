// GoToDoor (envs/gotodoor.py: GoToDoorEnv._gen_grid), in its draw order: a room of width _rand_int(5, size + 1) and
// height _rand_int(5, size + 1) walled from (0, 0) inside the size x size grid (the cells right of and below it stay
// empty, not walls); one closed door in each wall, top and bottom at x = _rand_int(2, w - 2), left and right at
// y = _rand_int(2, h - 2), in that order; their colours four distinct uniform ones (Minigrid redraws a repeated
// colour: an ordered uniform 4-subset, RandSubset); the agent anywhere empty in the room with a uniform direction;
// the target one of the four doors. TaskState.target = its cell, mission = [door, its colour, 0, 0].
#include "engine/tasks/layouts/generators.h"
#include "engine/tasks/layouts/placement.h"

namespace gridppo::engine {

TaskLayout GenerateGoToDoor(const TaskSpec& spec, Draws& d) {
  const int size = spec.params.size;
  TaskLayout l = BlankTaskLayout(spec.width, spec.height);
  const int w = d.Int(5, size + 1), h = d.Int(5, size + 1);
  WallRect(l, 0, 0, w, h);
  Cell doors[4];
  doors[0] = {d.Int(2, w - 2), 0};
  doors[1] = {d.Int(2, w - 2), h - 1};
  doors[2] = {0, d.Int(2, h - 2)};
  doors[3] = {w - 1, d.Int(2, h - 2)};
  int picked[4];
  RandSubset(d, kNumColors, 4, picked);
  uint8_t colors[4];
  for (int i = 0; i < 4; ++i) {
    colors[i] = kColorNames[picked[i]];
    l.Set(doors[i].x, doors[i].y, DoorCell(colors[i], kDoorClosed));
  }
  PlaceAgent(l, d, PlacementRect(l, 0, 0, w, h));
  const int target = d.Int(0, 4);
  l.state.target_x = static_cast<uint8_t>(doors[target].x);
  l.state.target_y = static_cast<uint8_t>(doors[target].y);
  l.state.mission = {kObjDoor, colors[target], 0, 0};
  return l;
}

}  // namespace gridppo::engine
