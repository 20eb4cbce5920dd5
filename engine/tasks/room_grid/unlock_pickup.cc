// UnlockPickup and BlockedUnlockPickup (envs/unlockpickup.py, envs/blockedunlockpickup.py: _gen_grid) on a RoomGrid
// of 1x2 rooms: a box of a random colour in the right room (the target; placed while the agent still stands at the
// right room's centre, so never on or next to that cell), a locked door of a random colour between the rooms, its
// key in the left room, the agent in the left room. BlockedUnlockPickup puts a ball of a random colour on the cell
// left of the door before the key is placed, so the key never lands there.
#include "engine/tasks/layouts/generators.h"
#include "engine/tasks/room_grid/room_grid.h"

namespace gridppo::engine {
namespace {

TaskLayout UnlockPickupLayout(const TaskSpec& spec, Draws& d, RoomGridLoops& loops, bool blocked) {
  TaskLayout l = BorderedTaskLayout(spec.width, spec.height);
  RoomGrid g(spec, d, l, loops);
  const PlacedObject box = g.AddObject(1, 0, RoomObject::kBox, -1);
  const PlacedDoor door = *g.AddDoor(0, 0, 0, -1, 1);
  if (blocked) l.Set(door.pos.x - 1, door.pos.y, BallCell(RandColor(d)));
  g.AddObject(0, 0, RoomObject::kKey, door.color);
  g.PlaceAgent(0, 0);
  RoomGrid::SetPickupTarget(l.state, box);
  return l;
}

}  // namespace

TaskLayout GenerateUnlockPickup(const TaskSpec& spec, Draws& d, RoomGridLoops& loops) {
  return UnlockPickupLayout(spec, d, loops, false);
}

TaskLayout GenerateUnlockPickup(const TaskSpec& spec, Draws& d) {
  return WithoutLoopCounts<GenerateUnlockPickup>(spec, d);
}

TaskLayout GenerateBlockedUnlockPickup(const TaskSpec& spec, Draws& d, RoomGridLoops& loops) {
  return UnlockPickupLayout(spec, d, loops, true);
}

TaskLayout GenerateBlockedUnlockPickup(const TaskSpec& spec, Draws& d) {
  return WithoutLoopCounts<GenerateBlockedUnlockPickup>(spec, d);
}

}  // namespace gridppo::engine
