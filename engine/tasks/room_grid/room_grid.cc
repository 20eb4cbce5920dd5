// RoomGrid's methods (core/roomgrid.py), each in Minigrid's draw order; see room_grid.h.
#include "engine/tasks/room_grid/room_grid.h"

#include <bit>
#include <cassert>
#include <cstdlib>

#include "engine/direction.h"

namespace gridppo::engine {

RoomGrid::RoomGrid(const TaskSpec& spec, Draws& d, TaskLayout& l, RoomGridLoops& loops)
    : d_(d),
      l_(l),
      loops_(loops),
      size_(spec.params.room_size),
      step_(spec.params.room_size - 1),
      rows_(spec.params.num_rows),
      cols_(spec.params.num_cols) {
  assert(rows_ * cols_ <= kMaxRooms && size_ <= kMaxRoomSize);
  assert(l.width == step_ * cols_ + 1 && l.height == step_ * rows_ + 1);
  // The rooms' wall_rects: the border (already there) and the shared walls between rooms.
  for (int i = 1; i < cols_; ++i) VertWall(l, i * step_, 0);
  for (int j = 1; j < rows_; ++j) HorzWall(l, 0, j * step_);
  for (int j = 0; j < rows_; ++j) {
    for (int i = 0; i < cols_; ++i) {
      const int r = Index(i, j);
      if (i < cols_ - 1) right_y_[r] = static_cast<uint8_t>(d.Int(j * step_ + 1, j * step_ + step_));
      if (j < rows_ - 1) down_x_[r] = static_cast<uint8_t>(d.Int(i * step_ + 1, i * step_ + step_));
      neighbor_[0] |= uint32_t{i < cols_ - 1} << r;
      neighbor_[1] |= uint32_t{j < rows_ - 1} << r;
      neighbor_[2] |= uint32_t{i > 0} << r;
      neighbor_[3] |= uint32_t{j > 0} << r;
    }
  }
  l.agent_x = (cols_ / 2) * step_ + size_ / 2;
  l.agent_y = (rows_ / 2) * step_ + size_ / 2;
  l.agent_dir = 0;
}

uint32_t RoomGrid::Across(uint32_t rooms, int k) const {
  switch (k) {
    case 0: return rooms << 1;
    case 1: return rooms << cols_;
    case 2: return rooms >> 1;
    default: return rooms >> cols_;
  }
}

void RoomGrid::Join(int r, int k) {
  joined_[k] |= 1u << r;
  joined_[(k + 2) % 4] |= Across(1u << r, k);
}

Cell RoomGrid::DoorPos(int i, int j, int k) const {
  assert(HasNeighbor(i, j, k));
  switch (k) {
    case 0: return {i * step_ + step_, right_y_[Index(i, j)]};
    case 1: return {down_x_[Index(i, j)], j * step_ + step_};
    case 2: return {i * step_, right_y_[Index(i - 1, j)]};
    default: return {down_x_[Index(i, j - 1)], j * step_};
  }
}

std::optional<PlacedDoor> RoomGrid::AddDoor(int i, int j, int door_idx, int color, int locked) {
  const int r = Index(i, j);
  if (door_idx < 0) {
    // Minigrid redraws _rand_int(0, 4) until the wall has a neighbour and no door: uniform among those walls.
    int free[4], n = 0;
    for (int k = 0; k < 4; ++k)
      if (HasNeighbor(i, j, k) && !Joined(r, k)) free[n++] = k;
    if (n == 0) {
      ++loops_.exhausted;
      return std::nullopt;
    }
    door_idx = free[d_.Int(0, n)];
  }
  if (color < 0) color = RandColor(d_);
  if (locked < 0) locked = d_.Bool();
  assert(HasNeighbor(i, j, door_idx) && !Joined(r, door_idx));
  locked_ = (locked_ & ~(1u << r)) | uint32_t{locked != 0} << r;
  const Cell pos = DoorPos(i, j, door_idx);
  l_.Set(pos.x, pos.y, DoorCell(color, locked ? kDoorLocked : kDoorClosed));
  Join(r, door_idx);
  return PlacedDoor{pos, color};
}

void RoomGrid::RemoveWall(int i, int j, int wall_idx) {
  const int r = Index(i, j);
  assert(HasNeighbor(i, j, wall_idx) && !Joined(r, wall_idx));
  const int tx = i * step_, ty = j * step_;
  for (int t = 1; t < size_ - 1; ++t) {
    switch (wall_idx) {
      case 0: l_.Set(tx + step_, ty + t, kCellEmpty); break;
      case 1: l_.Set(tx + t, ty + step_, kCellEmpty); break;
      case 2: l_.Set(tx, ty + t, kCellEmpty); break;
      default: l_.Set(tx + t, ty, kCellEmpty); break;
    }
  }
  Join(r, wall_idx);
}

std::optional<Cell> RoomGrid::PlaceInRoom(int i, int j, uint8_t code) {
  const int ax = l_.agent_x, ay = l_.agent_y;
  const Rect r = RoomRect(i, j);
  // reject_next_to reads the agent's position when the object is placed (the middle until place_agent runs). It
  // can only refuse a cell of a room the agent stands in or next to; elsewhere the cheaper pick is the same.
  const bool near = ax >= r.x0 - 1 && ax <= r.x1 && ay >= r.y0 - 1 && ay <= r.y1;
  const std::optional<Cell> c =
      near ? PlaceObj(l_, d_, code, r, [ax, ay](int x, int y) { return std::abs(x - ax) + std::abs(y - ay) < 2; })
           : PlaceObj(l_, d_, code, r);
  if (!c) ++loops_.exhausted;  // place_obj's max_tries=1000 would run out
  return c;
}

PlacedObject RoomGrid::AddObject(int i, int j, std::optional<RoomObject> kind, int color) {
  if (!kind) kind = static_cast<RoomObject>(d_.Int(0, 3));
  if (color < 0) color = RandColor(d_);
  const uint8_t code = PickableCell(kKeyBallBox[static_cast<int>(*kind)], color);
  return {PlaceInRoom(i, j, code), code};
}

bool RoomGrid::PlaceAgent(int i, int j) {
  if (i < 0) i = d_.Int(0, cols_);
  if (j < 0) j = d_.Int(0, rows_);
  const Rect r = RoomRect(i, j);
  // Each empty cell of the rectangle with its valid directions (bit k: the front cell is empty or a wall).
  std::array<uint8_t, kMaxRoomSize * kMaxRoomSize> xs, ys, dirs;
  int n = 0, pairs = 0;
  for (int y = r.y0; y < r.y1; ++y) {
    for (int x = r.x0; x < r.x1; ++x) {
      if (l_.At(x, y) != kCellEmpty) continue;
      uint8_t m = 0;
      for (int k = 0; k < 4; ++k) {
        const uint8_t front = l_.At(x + kDirDx[k], y + kDirDy[k]);
        m |= static_cast<uint8_t>((front == kCellEmpty || front == kCellWall) << k);
      }
      if (m == 0) continue;
      xs[n] = static_cast<uint8_t>(x);
      ys[n] = static_cast<uint8_t>(y);
      dirs[n++] = m;
      pairs += std::popcount(m);
    }
  }
  if (pairs == 0) {
    ++loops_.exhausted;  // Minigrid's loop would never end
    return false;
  }
  int k = d_.Int(0, pairs);
  for (int c = 0;; ++c) {
    const int count = std::popcount(dirs[c]);
    if (k >= count) {
      k -= count;
      continue;
    }
    uint8_t m = dirs[c];
    for (; k > 0; --k) m &= m - 1;
    l_.agent_x = xs[c];
    l_.agent_y = ys[c];
    l_.agent_dir = std::countr_zero(m);
    return true;
  }
}

uint32_t RoomGrid::Reach(int start) const {
  uint32_t reach = 1u << start;
  for (;;) {
    uint32_t next = reach;
    for (int k = 0; k < 4; ++k) next |= Across(reach & joined_[k], k);
    if (next == reach) return reach;
    reach = next;
  }
}

std::array<uint32_t, 4> RoomGrid::DoorPicks() const {
  std::array<uint32_t, 4> picks;
  // Across the opposite wall brings each neighbour's lock back to the room: bit r of Across(locked_, k + 2) is the
  // lock of r's neighbour on wall k.
  for (int k = 0; k < 4; ++k) picks[k] = neighbor_[k] & ~joined_[k] & ~locked_ & ~Across(locked_, (k + 2) % 4);
  return picks;
}

void RoomGrid::ConnectAll() {
  const int start = RoomAt(l_.agent_x, l_.agent_y);
  const uint32_t all = (1u << (rows_ * cols_)) - 1;
  uint32_t reach = Reach(start);
  // Minigrid's loop as it is, each pick one test against the picks that add a door (they only change when one
  // is added: a door joins two rooms and no room's lock changes).
  std::array<uint32_t, 4> door_picks = DoorPicks();
  for (int picks = 0;; ++picks) {
    if (reach == all) {
      loops_.connect_all_picks = picks;
      return;
    }
    if (picks == kConnectAllMaxPicks) break;
    // _rand_int(0, num_cols), _rand_int(0, num_rows), _rand_int(0, 4): one uniform draw over the triples, numbered
    // 4 * room index + wall.
    const int t = d_.Int(0, rows_ * cols_ * 4);
    if (!(door_picks[t % 4] >> (t / 4) & 1)) continue;
    const int r = t / 4;
    AddDoor(r % cols_, r / cols_, t % 4, RandColor(d_), 0);
    door_picks = DoorPicks();
    reach = Reach(start);
  }
  loops_.connect_all_picks = kConnectAllMaxPicks;
  ++loops_.exhausted;
}

void RoomGrid::SetPickupTarget(TaskState& s, const PlacedObject& obj) {
  const auto& triple = kCellTable[obj.code].triple;
  s.mission = {triple[0], triple[1], 0, 0};
  if (obj.pos) {
    s.target_x = static_cast<uint8_t>(obj.pos->x);
    s.target_y = static_cast<uint8_t>(obj.pos->y);
  } else {
    s.target_x = kTargetGone;
  }
}

}  // namespace gridppo::engine
