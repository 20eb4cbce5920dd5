// LockedRoom (envs/lockedroom.py: LockedRoomEnv._gen_grid), in its draw order: the border, the hallway walls at
// x = w/2 - 2 and w/2 + 2 and three rooms on each side; the locked room (uniform over the six) and the goal in it;
// the six door colours (each room in turn takes a uniform one of the colours left, sorted by name, so a uniform
// permutation); the key room (Minigrid redraws until it is not the locked room: uniform over the other five) and the
// key of the locked door's colour in it; the agent anywhere empty in the hallway's columns. Mission ints: [locked
// room's colour, key room's colour, 0, 0].
//
// The goal and the key use LockedRoom.rand_pos, a uniform interior cell that place_obj's rejection does not guard:
// it cannot overwrite anything, since the interiors are empty and the two rooms differ.
#include "engine/tasks/layouts/generators.h"
#include "engine/tasks/layouts/placement.h"

namespace gridppo::engine {
namespace {

struct LockedRoomRoom {
  int top_x, top_y, size_x, size_y, door_x, door_y;
};

// LockedRoom.rand_pos: _rand_pos(topX + 1, topX + sizeX - 1, topY + 1, topY + sizeY - 1), x drawn first.
Cell LockedRoomInterior(const LockedRoomRoom& r, Draws& d) {
  const int x = d.Int(r.top_x + 1, r.top_x + r.size_x - 1);
  const int y = d.Int(r.top_y + 1, r.top_y + r.size_y - 1);
  return {x, y};
}

}  // namespace

TaskLayout GenerateLockedRoom(const TaskSpec& spec, Draws& d) {
  const int w = spec.width, h = spec.height;
  TaskLayout l = BorderedTaskLayout(w, h);
  const int left_wall = w / 2 - 2, right_wall = w / 2 + 2;
  VertWall(l, left_wall, 0, h);
  VertWall(l, right_wall, 0, h);
  // self.rooms: left then right, top to bottom; each room spans its walls, the neighbours' shared rows included.
  LockedRoomRoom rooms[6];
  for (int n = 0; n < 3; ++n) {
    const int j = n * (h / 3);
    HorzWall(l, 0, j, left_wall);
    HorzWall(l, right_wall, j, w - right_wall);
    const int room_w = left_wall + 1, room_h = h / 3 + 1;
    rooms[2 * n] = {0, j, room_w, room_h, left_wall, j + 3};
    rooms[2 * n + 1] = {right_wall, j, room_w, room_h, right_wall, j + 3};
  }
  const int locked = d.Int(0, 6);
  const Cell goal = LockedRoomInterior(rooms[locked], d);
  l.Set(goal.x, goal.y, kCellGoal);
  int colors[6];
  uint8_t left[kNumColors];  // the colours not yet taken, in name order
  for (int i = 0; i < kNumColors; ++i) left[i] = kColorNames[i];
  for (int i = 0; i < 6; ++i) {
    const int k = d.Int(0, kNumColors - i);
    colors[i] = left[k];
    for (int m = k; m + 1 < kNumColors - i; ++m) left[m] = left[m + 1];
    l.Set(rooms[i].door_x, rooms[i].door_y, DoorCell(colors[i], i == locked ? kDoorLocked : kDoorClosed));
  }
  int key_room = d.Int(0, 5);
  key_room += key_room >= locked;
  const Cell key = LockedRoomInterior(rooms[key_room], d);
  l.Set(key.x, key.y, KeyCell(colors[locked]));
  PlaceAgent(l, d, PlacementRect(l, left_wall, 0, right_wall - left_wall, h));
  l.state.mission = {static_cast<uint8_t>(colors[locked]), static_cast<uint8_t>(colors[key_room]), 0, 0};
  return l;
}

}  // namespace gridppo::engine
