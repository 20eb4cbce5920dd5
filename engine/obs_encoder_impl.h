// Inline body of the fast obs encoder (see obs_encoder.h), shared by obs_encoder.cc and the step kernel so the
// per-env encode inlines into the step loop. Internal to the engine.
#pragma once
#include <array>
#include <cstring>

#include "engine/obs_encoder.h"

namespace gridppo::engine::detail {

inline constexpr int kDirDx[4] = {1, 0, -1, 0};
inline constexpr int kDirDy[4] = {0, 1, 0, -1};

// For every V-bit column pattern, the 3V obs bytes of that view column: forward[bits] takes bit j as view row j,
// reversed[bits] takes bit (V-1-j) as view row j.
// Entries are padded to kStride (a multiple of 32 bytes) so a column can be copied with whole-vector moves.
template <int V>
struct ColumnTable {
  static constexpr int kBytes = 3 * V;
  static constexpr int kStride = (kBytes + 31) / 32 * 32;
  // [0] forward, [1] reversed
  alignas(64) std::array<std::array<std::array<uint8_t, kStride>, (1 << V)>, 2> patterns{};
};

template <int V>
constexpr ColumnTable<V> MakeColumnTable() {
  ColumnTable<V> t;
  for (int bits = 0; bits < (1 << V); ++bits) {
    for (int j = 0; j < V; ++j) {
      const bool wf = (bits >> j) & 1, wr = (bits >> (V - 1 - j)) & 1;
      for (int c = 0; c < 3; ++c) {
        t.patterns[0][bits][j * 3 + c] = wf ? kWallCell[c] : kEmptyCell[c];
        t.patterns[1][bits][j * 3 + c] = wr ? kWallCell[c] : kEmptyCell[c];
      }
    }
  }
  return t;
}

template <int V>
inline constexpr ColumnTable<V> kColumnTable = MakeColumnTable<V>();

// One view row of Grid.process_vis in closed form: bit k of `transparent` is view column k of row j; `seeds` are
// the cells the row below made visible (bit kH alone for the agent's row). Returns the visible bits of row j and
// replaces seeds with the row above's. Occluded fills (log steps) spread through transparent cells from the
// transparent seeds, rightwards and leftwards; each reached transparent cell also shows its next neighbour (the
// first opaque cell stops the spread).
// The row above's seeds: every visible transparent cell shows the cell ahead of it and the two beside that one.
template <int V>
constexpr uint32_t NextSeeds(uint32_t visible, uint32_t transparent) {
  const uint32_t t = visible & transparent;
  return (t | (t << 1) | (t >> 1)) & ((1u << V) - 1);
}

template <int V>
constexpr uint32_t VisibleRow(uint32_t transparent, uint32_t& seeds) {
  constexpr uint32_t kMask = (1u << V) - 1;
  uint32_t right = seeds & transparent, left = right, pr = transparent, pl = transparent;
  for (int k = 1; k < V; k <<= 1) {
    right |= pr & (right << k);
    pr &= pr << k;
    left |= pl & (left >> k);
    pl &= pl >> k;
  }
  const uint32_t vis = (seeds | right | (right << 1) | left | (left >> 1)) & kMask;
  seeds = NextSeeds<V>(vis, transparent);
  return vis;
}

// process_vis for one view row as one load: VisibleRow's visible bits for every (transparent, seeds) pair of 7-bit
// masks, 16 KiB. The rows depend on each other through the seeds, so the row loop is a chain; the table turns each
// link's two dozen shifts and ors into an index, a load and the next seeds' four ops.
struct VisibleRowTable {
  uint8_t visible[1 << 14];  // [transparent << 7 | seeds]
};
constexpr VisibleRowTable MakeVisibleRowTable() {
  VisibleRowTable t{};
  for (uint32_t transparent = 0; transparent < 128; ++transparent) {
    for (uint32_t seeds = 0; seeds < 128; ++seeds) {
      uint32_t next = seeds;
      t.visible[transparent << 7 | seeds] = static_cast<uint8_t>(VisibleRow<7>(transparent, next));
    }
  }
  return t;
}
inline constexpr VisibleRowTable kVisibleRowTable = MakeVisibleRowTable();

// The same as VisibleRow<V> (cell_encoder_test checks every input), by table for V = 7.
template <int V>
inline uint32_t VisibleRowFast(uint32_t transparent, uint32_t& seeds) {
  if constexpr (V == 7) {
    const uint32_t visible = kVisibleRowTable.visible[transparent << 7 | seeds];
    seeds = NextSeeds<V>(visible, transparent);
    return visible;
  } else {
    return VisibleRow<V>(transparent, seeds);
  }
}

// The encoder core takes only scalars and the env's mask pointers: obs bytes are uint8_t stores, which may alias
// anything, so reading GridBatch fields inside the loop would force the compiler to reload them after every store.
// goal = size - 2 (the goal's x and y).
template <int V>
inline void EncodeObsCore(const uint64_t* rows, const uint64_t* cols, int ax, int ay, int dir, int goal,
                          bool see_through_walls, uint8_t* out) {
  constexpr int kH = V / 2;
  constexpr uint32_t kMask = (1u << V) - 1;
  constexpr int kColBytes = 3 * V;
  // Which mask holds view column i, and where its bits start (derivation in grid_batch.h's mask layout):
  //   dir 0: row mask ay + i,            bits from ax + V - 1, reversed
  //   dir 1: column mask ax + 2kH - i,   bits from ay + V - 1, reversed
  //   dir 2: row mask ay + 2kH - i,      bits from ax,         forward
  //   dir 3: column mask ax + i,         bits from ay,         forward
  // Selected through per-direction constant tables: random directions would mispredict any branch on dir.
  static constexpr uint8_t kUseColumns[4] = {0, 1, 0, 1};
  static constexpr uint8_t kBaseAdd[4] = {0, 2 * kH, 2 * kH, 0};
  static constexpr int8_t kStrideOf[4] = {1, -1, -1, 1};
  static constexpr uint8_t kShiftAdd[4] = {V - 1, V - 1, 0, 0};
  static constexpr uint8_t kReversed[4] = {1, 1, 0, 0};
  const int coord[2] = {ax, ay};
  const int odd = dir & 1;
  const uint64_t* base = rows + (cols - rows) * kUseColumns[dir] + coord[odd ^ 1] + kBaseAdd[dir];
  const int stride = kStrideOf[dir];
  const int shift = coord[odd] + kShiftAdd[dir];
  const auto& patterns = kColumnTable<V>.patterns[kReversed[dir]];
  uint32_t column_bits[V];
  for (int i = 0; i < V; ++i) column_bits[i] = static_cast<uint32_t>(base[stride * i] >> shift) & kMask;
  // column_bits[i] bit k is view row k (forward) or V-1-k (reversed).
  // Columns 0..V-2 are copied with whole padded entries in increasing order (each overrun is overwritten by the next
  // column); the last column is copied exactly so nothing past the obs is touched.
  constexpr int kWide = ColumnTable<V>::kStride;
  for (int i = 0; i < V - 1; ++i) {
    if constexpr (kWide <= 3 * V * V - (V - 2) * kColBytes) {
      std::memcpy(out + i * kColBytes, patterns[column_bits[i]].data(), kWide);
    } else {
      std::memcpy(out + i * kColBytes, patterns[column_bits[i]].data(), kColBytes);
    }
  }
  std::memcpy(out + (V - 1) * kColBytes, patterns[column_bits[V - 1]].data(), kColBytes);
  // Goal patch: world offset -> (forward f, right r) -> view (i, j) = (r + kH, V - 1 - f).
  const int gx = goal - ax, gy = goal - ay;
  const int dx = kDirDx[dir], dy = kDirDy[dir];
  const int f = gx * dx + gy * dy, r = gy * dx - gx * dy;
  if (static_cast<unsigned>(f) < static_cast<unsigned>(V) && static_cast<unsigned>(r + kH) < static_cast<unsigned>(V)) {
    std::memcpy(out + ((r + kH) * V + (V - 1 - f)) * 3, kGoalCell, 3);
  }
  if (!see_through_walls) {
    // View row j (f = V-1-j cells ahead) lies along one mask of the other family:
    //   dir 0: column mask ax + kH + f, dir 1: row mask ay + kH + f, dir 2: column mask ax + kH - f,
    //   dir 3: row mask ay + kH - f; bits from (the other coordinate) + kH; bit k is view column k for dirs 0 and 3
    // and V-1-k for dirs 1 and 2. The closure below is mirror-symmetric around kH, so it runs on bit k directly.
    // Masks outside the stored range (far ahead of the agent) are all wall.
    const int mask_count = static_cast<int>(cols - rows);
    const uint64_t* perp = kUseColumns[dir] ? rows : cols;
    const int perp_base = coord[odd] + kH;
    const int ahead = dir < 2 ? 1 : -1;
    const int perp_shift = coord[odd ^ 1] + kH;
    const bool mirrored = dir == 1 || dir == 2;
    uint32_t seeds = 1u << kH;
    for (int j = V - 1; j >= 0; --j) {
      const int idx = perp_base + ahead * (V - 1 - j);
      const uint64_t word = static_cast<unsigned>(idx) < static_cast<unsigned>(mask_count) ? perp[idx] : ~uint64_t{0};
      const uint32_t transparent = ~static_cast<uint32_t>(word >> perp_shift) & kMask;
      const uint32_t vis = VisibleRowFast<V>(transparent, seeds);
      uint32_t hidden = ~vis & kMask;
      while (hidden) {
        const int k = __builtin_ctz(hidden);
        hidden &= hidden - 1;
        const int i = mirrored ? V - 1 - k : k;
        std::memset(out + (i * V + j) * 3, 0, 3);
      }
    }
  }
  // The agent's own cell reads empty: it shows what the agent carries (nothing), even on the goal.
  std::memcpy(out + (kH * V + V - 1) * 3, kEmptyCell, 3);
}

template <int V>
inline void EncodeObsFixed(const GridBatch& b, int env, uint8_t* out) {
  const uint64_t* rows = b.RowMasks(env);
  EncodeObsCore<V>(rows, rows + b.mask_count, b.agent_x[env], b.agent_y[env], b.agent_dir[env], b.config.size - 2,
                   b.config.see_through_walls, out);
}

// Calls fn(std::integral_constant<int, V>) for the config's view size.
template <typename Fn>
inline void DispatchViewSize(int view_size, Fn&& fn) {
  switch (view_size) {
    case 3: fn(std::integral_constant<int, 3>{}); break;
    case 5: fn(std::integral_constant<int, 5>{}); break;
    case 7: fn(std::integral_constant<int, 7>{}); break;
    case 9: fn(std::integral_constant<int, 9>{}); break;
    default: fn(std::integral_constant<int, 11>{}); break;
  }
}

}  // namespace gridppo::engine::detail
