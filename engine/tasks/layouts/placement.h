// Placement: the building blocks every generator of engine/tasks/ uses, each one MiniGridEnv's or Grid's method
// of the same name with the same rule: walls along a row, a column or a rectangle's rim, place_obj / place_agent
// (uniform among the eligible cells of a rectangle, drawn once instead of by rejection), and Minigrid's random
// choices of an element, a subset or a colour. (TaskLayout, Draws) in, the layout changed in place.
#pragma once
#include <algorithm>
#include <array>
#include <bit>
#include <cassert>
#include <cstdint>
#include <optional>
#include <type_traits>
#include <cstring>
#if defined(__BMI2__) || defined(__AVX2__)
#include <immintrin.h>
#endif

#include "engine/cell.h"
#include "engine/task_layout.h"
#include "engine/tasks/layouts/draws.h"

namespace gridppo::engine {

struct Cell {
  int x, y;
  bool operator==(const Cell&) const = default;
};

// Minigrid's COLOR_NAMES is sorted by name: blue, green, grey, purple, red, yellow. Where a generator picks a colour
// by its place in that list (COLOR_NAMES[0] is ObstructedMaze's ball), this gives its COLOR_TO_IDX value.
inline constexpr std::array<uint8_t, kNumColors> kColorNames = {kColorBlue,   kColorGreen, kColorGrey,
                                                                 kColorPurple, kColorRed,   kColorYellow};
// _rand_color / _rand_elem(COLOR_NAMES): a uniform colour (its COLOR_TO_IDX value).
inline int RandColor(Draws& d) { return kColorNames[d.Int(0, kNumColors)]; }

// Grid.horz_wall(x, y, length): `length` cells from (x, y) rightwards (to the grid's edge when length < 0).
inline void HorzWall(TaskLayout& l, int x, int y, int length = -1, uint8_t code = kCellWall) {
  if (length < 0) length = l.width - x;
  for (int i = 0; i < length; ++i) l.Set(x + i, y, code);
}
// Grid.vert_wall(x, y, length): downwards.
inline void VertWall(TaskLayout& l, int x, int y, int length = -1, uint8_t code = kCellWall) {
  if (length < 0) length = l.height - y;
  for (int j = 0; j < length; ++j) l.Set(x, y + j, code);
}
// Grid.wall_rect(x, y, w, h): the rectangle's rim.
inline void WallRect(TaskLayout& l, int x, int y, int w, int h) {
  HorzWall(l, x, y, w);
  HorzWall(l, x, y + h - 1, w);
  VertWall(l, x, y, h);
  VertWall(l, x + w - 1, y, h);
}

// place_obj's rectangle: top clipped to the grid (max(top, 0)), the far side to min(top + size, grid side).
struct Rect {
  int x0, y0, x1, y1;  // [x0, x1) x [y0, y1)
};
inline Rect PlacementRect(const TaskLayout& l, int top_x, int top_y, int size_x, int size_y) {
  const int x0 = std::max(top_x, 0), y0 = std::max(top_y, 0);
  return {x0, y0, std::min(x0 + size_x, l.width), std::min(y0 + size_y, l.height)};
}
inline Rect WholeGrid(const TaskLayout& l) { return {0, 0, l.width, l.height}; }

// The k-th set bit of per-row masks (bit x of rows[y]), rows y0.. in order: a fixed order of the eligible cells,
// so that a uniform k is a uniform cell, as Minigrid's rejection loop gives (its x-then-y draws make no order).
inline Cell NthEligible(const std::array<uint32_t, kMaxGridSide>& rows, int y0, int y1, int k) {
  for (int y = y0; y < y1; ++y) {
    const uint32_t m = rows[y];
    const int count = std::popcount(m);
    if (k < count) {
#if defined(__BMI2__)
      return {std::countr_zero(_pdep_u32(1u << k, m)), y};
#else
      uint32_t r = m;
      for (; k > 0; --k) r &= r - 1;
      return {std::countr_zero(r), y};
#endif
    }
    k -= count;
  }
  assert(false && "k is below the number of eligible cells");
  return {0, y0};
}

// The empty cells of row y over [x0, x1), as bits x: one 32-byte compare where the target has AVX2 (the layout's
// padding keeps the load inside it), eight bytes at a time otherwise. (A mask built a cell at a time took 11
// instructions a cell: three quarters of a generator's time.)
inline uint32_t EmptyCells(const TaskLayout& l, int y, int x0, int x1) {
  static_assert(kMaxGridSide <= 32 && kCellEmpty == 0);
  const uint8_t* row = l.cells.data() + y * l.stride;
  const uint32_t range = (x1 >= 32 ? ~0u : (1u << x1) - 1) & ~((1u << x0) - 1);
#if defined(__AVX2__)
  const __m256i v = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(row));
  return static_cast<uint32_t>(_mm256_movemask_epi8(_mm256_cmpeq_epi8(v, _mm256_setzero_si256()))) & range;
#else
  uint32_t m = 0;
  for (int x = 0; x < 32; x += 8) {
    uint64_t w;
    std::memcpy(&w, row + x, 8);
    // Exactly the zero bytes (no borrow crosses bytes), then one bit per byte.
    const uint64_t zero = ~(((w & 0x7F7F7F7F7F7F7F7Full) + 0x7F7F7F7F7F7F7F7Full) | w) & 0x8080808080808080ull;
    m |= static_cast<uint32_t>(((zero >> 7) * 0x0102040810204080ull) >> 56) << x;
  }
  return m & range;
#endif
}

// place_obj's choice: a uniformly drawn empty cell of the rectangle that is not `skip` (the agent's position, or
// (-1, -1) while there is none) and that reject(x, y) does not refuse; nullopt when no cell qualifies (where
// Minigrid's rejection loop would spin until its max_tries). The eligible cells are kept as one bit mask per row.
template <typename Reject>
std::optional<Cell> PickCell(const TaskLayout& l, Draws& d, Rect r, Cell skip, Reject reject) {
  static_assert(kMaxGridSide <= 32);
  std::array<uint32_t, kMaxGridSide> rows;
  int n = 0;
  for (int y = r.y0; y < r.y1; ++y) {
    uint32_t m = EmptyCells(l, y, r.x0, r.x1);
    if (y == skip.y && skip.x >= r.x0 && skip.x < r.x1) m &= ~(1u << skip.x);
    if constexpr (!std::is_same_v<Reject, std::nullptr_t>) {
      for (uint32_t left = m; left; left &= left - 1) {
        const int x = std::countr_zero(left);
        if (reject(x, y)) m &= ~(1u << x);
      }
    }
    rows[y] = m;
    n += std::popcount(m);
  }
  if (n == 0) return std::nullopt;
  return NthEligible(rows, r.y0, r.y1, d.Int(0, n));
}
inline std::optional<Cell> PickCell(const TaskLayout& l, Draws& d, Rect r, Cell skip) {
  return PickCell(l, d, r, skip, nullptr);
}

// The empty cells of a whole layout, kept by a generator that places many objects over the whole grid (Playground):
// one scan, then each uniform pick takes its cell out. The same picks as PlaceAgent / PlaceObj over WholeGrid in the
// same order, without a rescan each.
class EmptyCellMask {
 public:
  explicit EmptyCellMask(const TaskLayout& l) : height_(l.height) {
    for (int y = 0; y < l.height; ++y) {
      rows_[y] = EmptyCells(l, y, 0, l.width);
      count_ += std::popcount(rows_[y]);
    }
  }
  int count() const { return count_; }
  // A uniform empty cell, taken out of the mask (count() must be positive).
  Cell Take(Draws& d) {
    assert(count_ > 0);
    const Cell c = NthEligible(rows_, 0, height_, d.Int(0, count_));
    rows_[c.y] &= ~(1u << c.x);
    --count_;
    return c;
  }

 private:
  std::array<uint32_t, kMaxGridSide> rows_{};
  int height_, count_ = 0;
};

// place_obj(obj, top, size[, reject_fn]): puts `code` on the drawn cell and returns it. The agent's current
// position (l.agent_x, l.agent_y; a generator sets (-1, -1) while the agent is not placed) is never chosen.
template <typename Reject = std::nullptr_t>
std::optional<Cell> PlaceObj(TaskLayout& l, Draws& d, uint8_t code, Rect r, Reject reject = nullptr) {
  const std::optional<Cell> c = PickCell(l, d, r, Cell{l.agent_x, l.agent_y}, reject);
  if (c) l.Set(c->x, c->y, code);
  return c;
}

// place_agent(top, size): any empty cell of the rectangle (the agent is lifted first, so its old cell counts), then
// a uniform direction.
inline std::optional<Cell> PlaceAgent(TaskLayout& l, Draws& d, Rect r, bool rand_dir = true) {
  const std::optional<Cell> c = PickCell(l, d, r, Cell{-1, -1});
  if (!c) return c;
  l.agent_x = c->x;
  l.agent_y = c->y;
  if (rand_dir) l.agent_dir = d.Int(0, 4);
  return c;
}

// One draw of Minigrid's "draw again while it is a duplicate" loops (GoToObject's and PutNear's (type, colour)
// pairs): uniform among the indices of [0, n) whose bit in `used` is clear, which it then sets. The loop's
// accepted draw is uniform over the unused indices too, so this has its distribution without its unbounded retries.
// n <= 32, fewer than n used.
inline int DrawUnused(Draws& d, uint32_t& used, int n) {
  assert(n <= 32 && std::popcount(used) < n);
  int k = d.Int(0, n - std::popcount(used));
  int i = 0;
  for (;; ++i) {
    if (used >> i & 1u) continue;
    if (k-- == 0) break;
  }
  used |= 1u << i;
  return i;
}

// Minigrid's ["key", "ball", "box"], the list RoomGrid.add_object, GoToObject, PutNear and Playground draw a type
// from, as OBJECT_TO_IDX values.
inline constexpr uint8_t kKeyBallBox[3] = {kObjKey, kObjBall, kObjBox};

struct LooseObject {
  uint8_t type, color;
  Cell pos;
};
// GoToObject's and PutNear's loop: n objects of distinct (type, colour) pairs, each type of kKeyBallBox and colour
// uniform (Minigrid redraws a pair it already has: each object is uniform over the unused pairs, DrawUnused), each
// on a uniform empty cell of the whole grid that reject(i, x, y) does not refuse for object i (nullptr: none). The
// agent is not placed yet. Writes out[0, n); false where a cell cannot be found.
template <typename Reject>
bool PlaceDistinctObjects(TaskLayout& l, Draws& d, int n, LooseObject* out, Reject reject) {
  uint32_t used = 0;
  for (int i = 0; i < n; ++i) {
    const int pair = DrawUnused(d, used, 3 * kNumColors);  // type-major: (_rand_elem(types), _rand_elem(COLOR_NAMES))
    const uint8_t type = kKeyBallBox[pair / kNumColors], color = kColorNames[pair % kNumColors];
    std::optional<Cell> c;
    if constexpr (std::is_same_v<Reject, std::nullptr_t>) {
      c = PlaceObj(l, d, PickableCell(type, color), WholeGrid(l));
    } else {
      c = PlaceObj(l, d, PickableCell(type, color), WholeGrid(l), [&](int x, int y) { return reject(i, x, y); });
    }
    if (!c) return false;
    out[i] = {type, color, *c};
  }
  return true;
}

// _rand_subset(list of n, k): k distinct indices in draw order (each draw uniform over the ones left), written to
// out[0, k). n <= 16.
inline void RandSubset(Draws& d, int n, int k, int* out) {
  assert(n <= 16 && k <= n);
  int left[16];
  for (int i = 0; i < n; ++i) left[i] = i;
  for (int i = 0; i < k; ++i) {
    const int j = d.Int(0, n - i);
    out[i] = left[j];
    std::copy(left + j + 1, left + n - i, left + j);
  }
}

}  // namespace gridppo::engine
