// MultiRoom's chain of rooms (envs/multiroom.py: the outer loop of MultiRoomEnv._gen_grid and _placeRoom): the
// spec's room counts and sizes, one episode's Draws -> DrawMultiRoomChain -> the rooms (rectangles and entry
// doors) that GenerateMultiRoom walls in, plus the number of attempts the outer loop took. Separate from the
// layout so that the tests can read the chain and the attempts behind a layout.
#pragma once
#include <array>
#include <cstdint>

#include "engine/task.h"
#include "engine/tasks/layouts/draws.h"

namespace gridppo::engine {

inline constexpr int kMultiRoomMaxRooms = 6;  // the registered maxNumRooms
// Minigrid retries whole chains until one has numRooms rooms, without a bound. Ours stops after this many and keeps
// the longest chain found (the first of that length, as Minigrid keeps it): at the registered ids a chain succeeds
// with probability about 1/5 per attempt (N6), so the bound changes the distribution by less than 0.8^10000.
inline constexpr int kMultiRoomMaxAttempts = 10000;

struct MultiRoomRoom {
  int8_t top_x, top_y, size_x, size_y;  // the rectangle, walls included
  int8_t entry_x, entry_y;              // the entry door (room 0: its top corner, where no door is put)
};

struct MultiRoomChain {
  std::array<MultiRoomRoom, kMultiRoomMaxRooms> rooms;
  int num_rooms = 0;     // rooms in the chain; below `wanted` only when the attempts ran out
  int wanted = 0;        // numRooms, drawn from [minNumRooms, maxNumRooms]
  int attempts = 0;      // iterations of the outer loop
};

MultiRoomChain DrawMultiRoomChain(const TaskSpec& spec, Draws& d);

}  // namespace gridppo::engine
