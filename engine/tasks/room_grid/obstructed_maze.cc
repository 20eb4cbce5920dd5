// ObstructedMaze (envs/obstructedmaze.py and envs/obstructedmaze_v1.py) on a RoomGrid of room_size 6. The door
// colours door_colors are a uniform permutation of COLOR_NAMES (_rand_subset of all six); the target ball is
// COLOR_NAMES[0] (blue), blocking balls COLOR_NAMES[1] (green), key boxes COLOR_NAMES[2] (grey). Every locked door's
// key (in a box for "h") goes into the room on the door's near side, and its blocking ball ("b") on the cell just
// inside that room, in front of the door.
//   1Dl/1Dlh/1Dlhb (ObstructedMaze_1Dlhb, num_quarters 0): 1x2 rooms, one locked door of door_colors[0] between
//     them, the ball in the right room (while the agent still stands at its centre), the agent in the left room.
//   the rest (ObstructedMaze_Full): 3x3 rooms; for each side room i < num_quarters (right, below, left, above the
//     middle), an unlocked door of door_colors[i] from the middle and a locked door on each side towards the
//     neighbouring corners (walls (i -+ 1) % 4, colours door_colors[(i -+ 1) % 6], so one colour can serve two
//     doors); the ball in a uniformly drawn corner of those quarters, the agent in agent_room.
// v0 places each locked door's key right after the door, so the side room's second blocking ball can land on its
// first key (that key is gone, the layout unsolvable, as in Minigrid); v1 adds a side room's doors and balls first,
// then its keys.
#include "engine/direction.h"
#include "engine/tasks/layouts/generators.h"
#include "engine/tasks/room_grid/room_grid.h"

namespace gridppo::engine {

TaskLayout GenerateObstructedMaze(const TaskSpec& spec, Draws& d, RoomGridLoops& loops) {
  const TaskParams& p = spec.params;
  TaskLayout l = BorderedTaskLayout(spec.width, spec.height);
  RoomGrid g(spec, d, l, loops);
  int order[kNumColors];
  RandSubset(d, kNumColors, kNumColors, order);
  int door_colors[kNumColors];
  for (int c = 0; c < kNumColors; ++c) door_colors[c] = kColorNames[order[c]];
  const int ball_color = kColorNames[0], blocking_color = kColorNames[1], box_color = kColorNames[2];

  const auto add_key = [&](int i, int j, int color) {
    g.PlaceInRoom(i, j, p.key_in_box ? BoxCell(box_color, KeyCell(color)) : KeyCell(color));
  };
  // The locked door and its blocking ball (v1's add_locked_door; the first half of v0's add_door).
  const auto add_locked_door = [&](int i, int j, int door_idx, int color) {
    const Cell pos = g.AddDoor(i, j, door_idx, color, 1)->pos;
    if (p.blocked) l.Set(pos.x - kDirDx[door_idx], pos.y - kDirDy[door_idx], BallCell(blocking_color));
  };

  PlacedObject ball;
  if (p.num_quarters == 0) {
    add_locked_door(0, 0, 0, door_colors[0]);
    add_key(0, 0, door_colors[0]);
    ball = g.AddObject(1, 0, RoomObject::kBall, ball_color);
  } else {
    constexpr Cell kSideRooms[4] = {{2, 1}, {1, 2}, {0, 1}, {1, 0}};
    constexpr Cell kCorners[4] = {{2, 0}, {2, 2}, {0, 2}, {0, 0}};
    for (int i = 0; i < p.num_quarters; ++i) {
      const Cell side = kSideRooms[i];
      g.AddDoor(1, 1, i, door_colors[i], 0);
      // Python's (i + k) % 4 and % 6 for k = -1, +1.
      const int idx[2] = {(i + 3) % 4, (i + 1) % 4};
      const int color[2] = {door_colors[(i + 5) % 6], door_colors[(i + 1) % 6]};
      if (p.v1) {
        for (int k = 0; k < 2; ++k) add_locked_door(side.x, side.y, idx[k], color[k]);
        for (int k = 0; k < 2; ++k) add_key(side.x, side.y, color[k]);
      } else {
        for (int k = 0; k < 2; ++k) {
          add_locked_door(side.x, side.y, idx[k], color[k]);
          add_key(side.x, side.y, color[k]);
        }
      }
    }
    const Cell corner = kCorners[d.Int(0, p.num_quarters)];
    ball = g.AddObject(corner.x, corner.y, RoomObject::kBall, ball_color);
  }
  g.PlaceAgent(p.agent_room_x, p.agent_room_y);  // (0, 0) for 1D*
  RoomGrid::SetPickupTarget(l.state, ball);
  return l;
}

TaskLayout GenerateObstructedMaze(const TaskSpec& spec, Draws& d) {
  return WithoutLoopCounts<GenerateObstructedMaze>(spec, d);
}

}  // namespace gridppo::engine
