// MultiRoom (envs/multiroom.py: MultiRoomEnv._gen_grid and _placeRoom): numRooms, then chains of rooms drawn
// until one is numRooms long (DrawMultiRoomChain), then the 25x25 grid without a border: each room's wall rim in
// chain order, each entry door after its room's walls in a colour other than the previous door's, the agent in the
// first room, the goal in the last.
//
// The chain follows Minigrid's recursion step for step: a room's size, then (except for the first room, which sits
// at the drawn entry position) its offset along the entry wall; it must fit (x + w <= 25 but y + h < 25: Minigrid's
// own asymmetry) and not overlap any earlier room but its parent (whose wall it shares); then up to 8 tries of an
// exit wall (one of the three but the entry's) and door, each recursing for the next room, stopping at the first
// that places a room. A placed room counts even when none of its tries does, so a chain can end short.
//
// Its draws are packed: one uniform word per attempt (the corner and the first room's size) and one per try (exit
// wall, door position, the next room's size and offset), read as mixed-radix digits, each uniform and independent
// of the others as Minigrid's separate draws are. A door position or an offset, whose count (size - 2) varies, is a
// digit over a common multiple of all the counts, taken modulo its count. That is a quarter of the words one draw
// per value takes.
#include <array>
#include <cassert>
#include <cstdint>
#include <numeric>

#include "engine/tasks/layouts/generators.h"
#include "engine/tasks/layouts/multi_room_chain.h"
#include "engine/tasks/layouts/placement.h"

namespace gridppo::engine {
namespace {

constexpr int kMinRoomSize = 4;
// Packing a try into one word (below) needs 3 * lcm^2 * sizes^2 < 2^31, which holds up to this maxRoomSize (the
// largest registered).
constexpr int kMaxRoomSize = 10;

// lcm(2, .., max_size - 2): a multiple of every count of door positions along a wall of a room of that size or less.
constexpr std::array<uint32_t, kMaxRoomSize + 1> kPositionsLcm = [] {
  std::array<uint32_t, kMaxRoomSize + 1> t{};
  for (int size = 0; size <= kMaxRoomSize; ++size) {
    t[size] = 1;
    for (uint32_t m = 2; static_cast<int>(m) <= size - 2; ++m) t[size] = std::lcm(t[size], m);
  }
  return t;
}();
constexpr uint64_t kMaxSizes = kMaxRoomSize - kMinRoomSize + 1;
static_assert(3 * kPositionsLcm[kMaxRoomSize] * kPositionsLcm[kMaxRoomSize] * kMaxSizes * kMaxSizes <
              (uint64_t{1} << 31));

// A uniform word over a product of ranges, read as mixed-radix digits: each Take(m) is uniform over [0, m) and
// independent of the others, so one word of Draws stands for several of Minigrid's draws.
struct Digits {
  uint32_t k;
  int Take(uint32_t m) {
    const uint32_t v = k % m;
    k /= m;
    return static_cast<int>(v);
  }
};

struct ChainDrawer {
  Draws& d;
  int width, height;
  uint32_t sizes;  // room sizes kMinRoomSize .. maxRoomSize
  uint32_t lcm;    // kPositionsLcm[maxRoomSize]: a digit over [0, lcm) modulo any count of positions is uniform
  MultiRoomChain& chain;

  // _placeRoom(numLeft, roomList, minSz, maxSz, entryDoorWall, entryDoorPos) for a room of size (sx, sy), whose
  // offset along the entry wall (_rand_int(y - sizeY + 2, y) or its x twin) is `along` modulo the count. Walls:
  // 0 right, 1 south, 2 left, 3 north. A room is kept at chain.rooms[chain.num_rooms] once it is placed.
  bool Place(int num_left, int entry_wall, int entry_x, int entry_y, int sx, int sy, int along) {
    int tx, ty;
    if (chain.num_rooms == 0) {
      tx = entry_x;
      ty = entry_y;
    } else if (entry_wall == 0) {
      tx = entry_x - sx + 1;
      ty = entry_y - sy + 2 + along % (sy - 2);
    } else if (entry_wall == 1) {
      tx = entry_x - sx + 2 + along % (sx - 2);
      ty = entry_y - sy + 1;
    } else if (entry_wall == 2) {
      tx = entry_x;
      ty = entry_y - sy + 2 + along % (sy - 2);
    } else {
      tx = entry_x - sx + 2 + along % (sx - 2);
      ty = entry_y;
    }
    if (tx < 0 || ty < 0 || tx + sx > width || ty + sy >= height) return false;
    // roomList[:-1]: the parent shares the wall of the door and is not checked. Touching counts as overlap on
    // the near side (x + w < other.x) but not on the far side (other.x + other.w <= x), as in Minigrid.
    for (int i = 0; i + 1 < chain.num_rooms; ++i) {
      const MultiRoomRoom& r = chain.rooms[i];
      const bool apart =
          tx + sx < r.top_x || r.top_x + r.size_x <= tx || ty + sy < r.top_y || r.top_y + r.size_y <= ty;
      if (!apart) return false;
    }
    chain.rooms[chain.num_rooms++] = {static_cast<int8_t>(tx), static_cast<int8_t>(ty), static_cast<int8_t>(sx),
                                      static_cast<int8_t>(sy), static_cast<int8_t>(entry_x),
                                      static_cast<int8_t>(entry_y)};
    if (num_left == 1) return true;
    for (int i = 0; i < 8; ++i) {
      // One word per try: the exit wall (_rand_elem(sorted({0, 1, 2, 3} - {entry_wall}))), the door's place on
      // it (_rand_int(1, size - 1)), then the next room's size and offset.
      Digits g{static_cast<uint32_t>(d.Int(0, static_cast<int>(3 * lcm * sizes * sizes * lcm)))};
      int exit_wall = g.Take(3);
      exit_wall += exit_wall >= entry_wall;
      const int door = g.Take(lcm);
      const int next_sx = kMinRoomSize + g.Take(sizes), next_sy = kMinRoomSize + g.Take(sizes);
      const int next_along = g.Take(lcm);
      int ex, ey;
      if (exit_wall == 0) {
        ex = tx + sx - 1;
        ey = ty + 1 + door % (sy - 2);
      } else if (exit_wall == 1) {
        ex = tx + 1 + door % (sx - 2);
        ey = ty + sy - 1;
      } else if (exit_wall == 2) {
        ex = tx;
        ey = ty + 1 + door % (sy - 2);
      } else {
        ex = tx + 1 + door % (sx - 2);
        ey = ty;
      }
      if (Place(num_left - 1, (exit_wall + 2) % 4, ex, ey, next_sx, next_sy, next_along)) break;
    }
    return true;
  }
};

}  // namespace

MultiRoomChain DrawMultiRoomChain(const TaskSpec& spec, Draws& d) {
  const TaskParams& p = spec.params;
  assert(p.max_rooms <= kMultiRoomMaxRooms && p.min_rooms >= 1);
  MultiRoomChain best;
  best.wanted = d.Int(p.min_rooms, p.max_rooms + 1);
  MultiRoomChain cur;
  assert(p.max_room_size >= kMinRoomSize && p.max_room_size <= kMaxRoomSize);
  const uint32_t sizes = p.max_room_size - kMinRoomSize + 1;
  ChainDrawer drawer{d, spec.width, spec.height, sizes, kPositionsLcm[p.max_room_size], cur};
  while (best.num_rooms < best.wanted && best.attempts < kMultiRoomMaxAttempts) {
    ++best.attempts;
    cur.num_rooms = 0;
    // One word per attempt: the first room's corner (both coordinates from [0, width - 2), as Minigrid draws
    // them) and size.
    const uint32_t corners = spec.width - 2;
    Digits g{static_cast<uint32_t>(d.Int(0, static_cast<int>(corners * corners * sizes * sizes)))};
    const int x = g.Take(corners), y = g.Take(corners);
    const int sx = kMinRoomSize + g.Take(sizes), sy = kMinRoomSize + g.Take(sizes);
    drawer.Place(best.wanted, 2, x, y, sx, sy, 0);
    if (cur.num_rooms > best.num_rooms) {
      best.rooms = cur.rooms;
      best.num_rooms = cur.num_rooms;
    }
  }
  if (best.num_rooms == 0) {
    // Every attempt's first room left the grid (each fits with probability above 1/2): one room in the corner.
    best.rooms[0] = {0, 0, kMinRoomSize, kMinRoomSize, 0, 0};
    best.num_rooms = 1;
  }
  return best;
}

TaskLayout GenerateMultiRoom(const TaskSpec& spec, Draws& d) {
  const MultiRoomChain chain = DrawMultiRoomChain(spec, d);
  TaskLayout l = BlankTaskLayout(spec.width, spec.height);
  int prev_color = -1;
  for (int i = 0; i < chain.num_rooms; ++i) {
    const MultiRoomRoom& r = chain.rooms[i];
    WallRect(l, r.top_x, r.top_y, r.size_x, r.size_y);
    if (i == 0) continue;
    // _rand_elem(sorted(COLOR_NAMES - {prev})): the k-th name of the sorted list, skipping the previous colour.
    int k = d.Int(0, prev_color < 0 ? kNumColors : kNumColors - 1);
    int color = -1;
    for (uint8_t c : kColorNames) {
      if (c == prev_color) continue;
      if (k-- == 0) {
        color = c;
        break;
      }
    }
    l.Set(r.entry_x, r.entry_y, DoorCell(color, kDoorClosed));
    prev_color = color;
  }
  const MultiRoomRoom& first = chain.rooms[0];
  const MultiRoomRoom& last = chain.rooms[chain.num_rooms - 1];
  PlaceAgent(l, d, PlacementRect(l, first.top_x, first.top_y, first.size_x, first.size_y));
  PlaceObj(l, d, kCellGoal, PlacementRect(l, last.top_x, last.top_y, last.size_x, last.size_y));
  return l;
}

}  // namespace gridppo::engine
