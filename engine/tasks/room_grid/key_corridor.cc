// KeyCorridor (envs/keycorridor.py: KeyCorridorEnv._gen_grid) on a RoomGrid of 3 columns: the middle column's rooms
// joined into a hallway (their walls removed), a locked door of a random colour into a uniformly drawn room of the
// right column with a ball of a random colour in it (the target), the door's key in a uniformly drawn room of the
// left column, the agent in the middle column's middle room, then connect_all's unlocked doors until every room is
// reachable (the locked room counts as reached through its door and gets no other door).
#include "engine/tasks/layouts/generators.h"
#include "engine/tasks/room_grid/room_grid.h"

namespace gridppo::engine {

TaskLayout GenerateKeyCorridor(const TaskSpec& spec, Draws& d, RoomGridLoops& loops) {
  const int rows = spec.params.num_rows;
  TaskLayout l = BorderedTaskLayout(spec.width, spec.height);
  RoomGrid g(spec, d, l, loops);
  for (int j = 1; j < rows; ++j) g.RemoveWall(1, j, 3);
  const int room = d.Int(0, rows);
  const PlacedDoor door = *g.AddDoor(2, room, 2, -1, 1);
  const PlacedObject ball = g.AddObject(2, room, RoomObject::kBall, -1);
  g.AddObject(0, d.Int(0, rows), RoomObject::kKey, door.color);
  g.PlaceAgent(1, rows / 2);
  g.ConnectAll();
  RoomGrid::SetPickupTarget(l.state, ball);
  return l;
}

TaskLayout GenerateKeyCorridor(const TaskSpec& spec, Draws& d) {
  return WithoutLoopCounts<GenerateKeyCorridor>(spec, d);
}

}  // namespace gridppo::engine
