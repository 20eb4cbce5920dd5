// RoomGrid (core/roomgrid.py): the base of the KeyCorridor, Unlock, UnlockPickup, BlockedUnlockPickup and
// ObstructedMaze generators. (TaskSpec's room_size, num_rows, num_cols; one episode's Draws) -> the rooms' walls,
// each wall's door position and the agent at the middle -> the family's add_door / add_object / place_agent /
// connect_all calls, in its _gen_grid's order -> the TaskLayout the family returns.
//
// Every method keeps its Minigrid rule and draw order; where Minigrid loops until a draw is acceptable, the loop is
// either one uniform pick among the acceptable outcomes (the same distribution, no bound needed) or, for
// connect_all, the loop itself with Minigrid's bound. A loop that cannot succeed (Minigrid would raise or spin
// forever) leaves the layout as it stands and counts in RoomGridLoops::exhausted, which the tests check stays 0.
#pragma once
#include <array>
#include <cstdint>
#include <optional>

#include "engine/task.h"
#include "engine/task_layout.h"
#include "engine/tasks/layouts/draws.h"
#include "engine/tasks/layouts/placement.h"

namespace gridppo::engine {

// How the bounded loops of one generation went.
struct RoomGridLoops {
  int exhausted = 0;          // loops that found nothing acceptable, or connect_all past its bound
  int connect_all_picks = 0;  // the (room, wall) picks connect_all made (at most kConnectAllMaxPicks)
};

// Generator G without the loop counts, which only the tests read: the (TaskSpec, Draws) form a reset calls.
template <TaskLayout (*G)(const TaskSpec&, Draws&, RoomGridLoops&)>
TaskLayout WithoutLoopCounts(const TaskSpec& spec, Draws& d) {
  RoomGridLoops loops;
  return G(spec, d, loops);
}

// connect_all's max_itrs: it raises when the rooms are still not all reachable after this many picks.
inline constexpr int kConnectAllMaxPicks = 5000;

// add_object's kinds, in the order of its _rand_elem(["key", "ball", "box"]).
enum class RoomObject : uint8_t { kKey, kBall, kBox };

struct PlacedDoor {
  Cell pos;
  int color;  // COLOR_TO_IDX value
};

// An object put into the grid (pos nullopt when its placement was exhausted) with the code it was given.
struct PlacedObject {
  std::optional<Cell> pos;
  uint8_t code = kCellEmpty;
};

class RoomGrid {
 public:
  static constexpr int kMaxRooms = 9;
  static constexpr int kMaxRoomSize = 9;  // a 3x3 RoomGrid's within kMaxGridSide (the registry's are at most 6)

  // RoomGrid._gen_grid on a bordered layout of the spec's size: every room's wall rectangle, the door position of
  // each wall between two rooms (right walls drawn at a uniform row, bottom walls at a uniform column, room by
  // room in row-major order), the agent at the middle room's centre facing right.
  RoomGrid(const TaskSpec& spec, Draws& d, TaskLayout& l, RoomGridLoops& loops);

  // add_door(i, j, door_idx, color, locked): door_idx < 0 draws a wall of the room that has a neighbour and no
  // door yet, color < 0 draws _rand_color, locked < 0 draws _rand_bool (in that order). Marks the room locked or
  // not, as Minigrid does. nullopt only when door_idx < 0 and every wall is taken.
  std::optional<PlacedDoor> AddDoor(int i, int j, int door_idx, int color, int locked);
  // remove_wall(i, j, wall_idx): the wall's cells between the corners become empty; the rooms count as joined.
  void RemoveWall(int i, int j, int wall_idx);
  // place_in_room(i, j, obj): place_obj over the room's rectangle (walls included), rejecting non-empty cells and
  // those at Manhattan distance < 2 from the agent's current position.
  std::optional<Cell> PlaceInRoom(int i, int j, uint8_t code);
  // add_object(i, j, kind, color): kind nullopt draws one of key, ball, box, color < 0 draws _rand_color (in that
  // order); an added box is empty.
  PlacedObject AddObject(int i, int j, std::optional<RoomObject> kind, int color);
  // place_agent(i, j): i < 0 / j < 0 draw the room (column, then row); then the loop "place_agent on the room's
  // rectangle, random direction, until the front cell is empty or a wall" as one uniform pick among the valid
  // (cell, direction) pairs. false when there is none.
  bool PlaceAgent(int i, int j);
  // connect_all(): until every room is reachable from the agent's room through doors and removed walls, pick a
  // uniform (room, wall) and, when the wall has a neighbour, no door, and neither room is locked, give it an
  // unlocked door of a uniform colour. At most kConnectAllMaxPicks picks.
  void ConnectAll();

  // The room of a position (room_from_pos).
  int RoomAt(int x, int y) const { return (y / step_) * cols_ + x / step_; }
  // The position of the door of room (i, j)'s wall k (Room.door_pos; k must have a neighbour).
  Cell DoorPos(int i, int j, int k) const;
  bool HasNeighbor(int i, int j, int k) const { return neighbor_[k] >> Index(i, j) & 1; }
  // The room's rectangle for place_obj.
  Rect RoomRect(int i, int j) const { return {i * step_, j * step_, i * step_ + size_, j * step_ + size_}; }

  // The TaskState of a pick-up target: its position and [type, colour, 0, 0] (gone if it was never placed).
  static void SetPickupTarget(TaskState& s, const PlacedObject& obj);

 private:
  int Index(int i, int j) const { return j * cols_ + i; }
  bool Joined(int r, int k) const { return joined_[k] >> r & 1; }
  // Marks room r's wall k and the neighbour's facing wall as joined (Room.doors set on both sides).
  void Join(int r, int k);
  // The rooms of `rooms` moved one room across wall k (bit r -> bit of r's neighbour on wall k).
  uint32_t Across(uint32_t rooms, int k) const;
  // The rooms reachable from room `start` through doors and removed walls.
  uint32_t Reach(int start) const;
  // connect_all's picks that add a door, per wall k: rooms with a neighbour there, no door yet, neither locked.
  std::array<uint32_t, 4> DoorPicks() const;

  Draws& d_;
  TaskLayout& l_;
  RoomGridLoops& loops_;
  int size_, step_, rows_, cols_;  // room_size, room_size - 1, num_rows, num_cols
  std::array<uint8_t, kMaxRooms> right_y_{}, down_x_{};  // door_pos[0] row and door_pos[1] column per room
  // Room sets as bit masks (bit j * num_cols + i): per wall k, the rooms with a neighbour there and those whose
  // doors[k] is set (a door or a removed wall); the rooms marked Room.locked.
  std::array<uint32_t, 4> neighbor_{}, joined_{};
  uint32_t locked_ = 0;
};

// The RoomGrid families' generators of generators.h, also reporting how their loops went (for the tests). Each is
// defined in its family's file, beside the two-argument form that drops the report.
TaskLayout GenerateKeyCorridor(const TaskSpec& spec, Draws& d, RoomGridLoops& loops);
TaskLayout GenerateUnlock(const TaskSpec& spec, Draws& d, RoomGridLoops& loops);
TaskLayout GenerateUnlockPickup(const TaskSpec& spec, Draws& d, RoomGridLoops& loops);
TaskLayout GenerateBlockedUnlockPickup(const TaskSpec& spec, Draws& d, RoomGridLoops& loops);
TaskLayout GenerateObstructedMaze(const TaskSpec& spec, Draws& d, RoomGridLoops& loops);

}  // namespace gridppo::engine
