// Cell codes: one byte per grid cell in the Minigrid tasks' cell plane -> constant tables -> the (type, colour,
// state) triple of Minigrid's WorldObj.encode and the physics flags the step kernel and the BFS read.
// A byte instead of the triple keeps a 19x19 plane at 361 bytes per env and makes every rule one table load.
#pragma once
#include <array>
#include <cstdint>
#include <optional>

namespace gridppo::engine {

// Minigrid's OBJECT_TO_IDX, COLOR_TO_IDX and door STATE_TO_IDX values.
inline constexpr uint8_t kObjUnseen = 0, kObjEmpty = 1, kObjWall = 2, kObjDoor = 4, kObjKey = 5, kObjGoal = 8,
                         kObjLava = 9;
inline constexpr uint8_t kColorRed = 0, kColorGreen = 1, kColorBlue = 2, kColorPurple = 3, kColorYellow = 4,
                         kColorGrey = 5;
inline constexpr int kNumColors = 6;
inline constexpr uint8_t kDoorOpen = 0, kDoorClosed = 1, kDoorLocked = 2;

// Code layout: 0 empty, 1 wall, 2 goal, 3 lava, 4 + colour a key, 10 + 3 * colour + door state a door.
// Empty is 0 so that "carrying nothing" and "an empty cell" are the same code (the own view cell shows either).
inline constexpr uint8_t kCellEmpty = 0, kCellWall = 1, kCellGoal = 2, kCellLava = 3, kCellKey0 = 4, kCellDoor0 = 10;
inline constexpr int kNumCellCodes = kCellDoor0 + 3 * kNumColors;
inline constexpr uint8_t KeyCell(int color) { return static_cast<uint8_t>(kCellKey0 + color); }
inline constexpr uint8_t DoorCell(int color, int state) { return static_cast<uint8_t>(kCellDoor0 + 3 * color + state); }
inline constexpr bool IsKeyCell(uint8_t c) { return c >= kCellKey0 && c < kCellDoor0; }
inline constexpr bool IsDoorCell(uint8_t c) { return c >= kCellDoor0 && c < kNumCellCodes; }
inline constexpr int CellColor(uint8_t c) { return IsKeyCell(c) ? c - kCellKey0 : (c - kCellDoor0) / 3; }
inline constexpr int DoorState(uint8_t c) { return (c - kCellDoor0) % 3; }

struct CellInfo {
  std::array<uint8_t, 3> triple;  // WorldObj.encode
  bool opaque;                    // !see_behind: wall, closed or locked door
  bool overlap;                   // can_overlap: forward may enter (empty, goal, lava, open door)
};

constexpr std::array<CellInfo, kNumCellCodes> MakeCellTable() {
  std::array<CellInfo, kNumCellCodes> t{};
  t[kCellEmpty] = {{kObjEmpty, 0, 0}, false, true};
  t[kCellWall] = {{kObjWall, kColorGrey, 0}, true, false};
  t[kCellGoal] = {{kObjGoal, kColorGreen, 0}, false, true};
  t[kCellLava] = {{kObjLava, kColorRed, 0}, false, true};
  for (int c = 0; c < kNumColors; ++c) {
    t[KeyCell(c)] = {{kObjKey, static_cast<uint8_t>(c), 0}, false, false};
    for (int s = 0; s < 3; ++s) {
      t[DoorCell(c, s)] = {{kObjDoor, static_cast<uint8_t>(c), static_cast<uint8_t>(s)}, s != kDoorOpen,
                           s == kDoorOpen};
    }
  }
  return t;
}
inline constexpr std::array<CellInfo, kNumCellCodes> kCellTable = MakeCellTable();

// The code of a Minigrid triple, or nullopt for an object the engine does not model (ball, box, agent, ...).
inline std::optional<uint8_t> CellFromTriple(uint8_t type, uint8_t color, uint8_t state) {
  for (int c = 0; c < kNumCellCodes; ++c) {
    const auto& t = kCellTable[c].triple;
    if (t[0] == type && t[1] == color && t[2] == state) return static_cast<uint8_t>(c);
  }
  return std::nullopt;
}

}  // namespace gridppo::engine
