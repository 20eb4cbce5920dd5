// Unlock (envs/unlock.py: UnlockEnv._gen_grid) on a RoomGrid of 1x2 rooms: a locked door of a random colour in the
// wall between them (TaskState.target, the door UnlockRules checks), its key in the left room, the agent in the
// left room.
#include "engine/tasks/layouts/generators.h"
#include "engine/tasks/room_grid/room_grid.h"

namespace gridppo::engine {

TaskLayout GenerateUnlock(const TaskSpec& spec, Draws& d, RoomGridLoops& loops) {
  TaskLayout l = BorderedTaskLayout(spec.width, spec.height);
  RoomGrid g(spec, d, l, loops);
  const PlacedDoor door = *g.AddDoor(0, 0, 0, -1, 1);
  g.AddObject(0, 0, RoomObject::kKey, door.color);
  g.PlaceAgent(0, 0);
  l.state.target_x = static_cast<uint8_t>(door.pos.x);
  l.state.target_y = static_cast<uint8_t>(door.pos.y);
  return l;
}

TaskLayout GenerateUnlock(const TaskSpec& spec, Draws& d) { return WithoutLoopCounts<GenerateUnlock>(spec, d); }

}  // namespace gridppo::engine
