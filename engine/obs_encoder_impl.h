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

// Transposes an 8 x 8 matrix of bits, byte r of m holding row r: bit c of byte r <-> bit r of byte c. Three stages of
// masked swaps (of 1 x 1, 2 x 2 and 4 x 4 blocks).
inline uint64_t TransposeBits8(uint64_t m) {
  m = (m & 0xAA55AA55AA55AA55ull) | ((m & 0x00AA00AA00AA00AAull) << 7) | ((m >> 7) & 0x00AA00AA00AA00AAull);
  m = (m & 0xCCCC3333CCCC3333ull) | ((m & 0x0000CCCC0000CCCCull) << 14) | ((m >> 14) & 0x0000CCCC0000CCCCull);
  return (m & 0xF0F0F0F00F0F0F0Full) | ((m & 0x00000000F0F0F0F0ull) << 28) | ((m >> 28) & 0x00000000F0F0F0F0ull);
}

// The view's visible cells by column: rows[j] bit k is view row j's cell k (k = i, or V-1-i where mirrored);
// returns bit j of view column i in columns[i]. Up to 8 x 8 it is one bit-matrix transpose (byte j = row j); wider
// views take the cells one by one. Neither branches on the bits.
template <int V>
inline void VisibleColumns(const uint32_t (&rows)[V], bool mirrored, uint32_t (&columns)[V]) {
  if constexpr (V <= 8) {
    uint64_t m = 0;
    for (int j = 0; j < V; ++j) m |= static_cast<uint64_t>(rows[j]) << (8 * j);
    m = TransposeBits8(m);
    for (int i = 0; i < V; ++i) columns[i] = static_cast<uint32_t>(m >> (8 * (mirrored ? V - 1 - i : i))) & 0xFF;
  } else {
    for (int i = 0; i < V; ++i) {
      const int k = mirrored ? V - 1 - i : i;
      uint32_t bits = 0;
      for (int j = 0; j < V; ++j) bits |= ((rows[j] >> k) & 1u) << j;
      columns[i] = bits;
    }
  }
}

// For every V-bit visibility pattern of a view column (bit j = view row j), the column's byte mask: 0xFF on the
// three bytes of each visible cell, 0 on the hidden ones, whose triple is (0, 0, 0). Same stride as ColumnTable.
template <int V>
struct VisibleMaskTable {
  alignas(64) std::array<std::array<uint8_t, ColumnTable<V>::kStride>, (1 << V)> masks{};
};
template <int V>
constexpr VisibleMaskTable<V> MakeVisibleMaskTable() {
  VisibleMaskTable<V> t;
  for (int bits = 0; bits < (1 << V); ++bits)
    for (int j = 0; j < V; ++j)
      for (int c = 0; c < 3; ++c) t.masks[bits][j * 3 + c] = ((bits >> j) & 1) ? 0xFF : 0;
  return t;
}
template <int V>
inline constexpr VisibleMaskTable<V> kVisibleMaskTable = MakeVisibleMaskTable<V>();

// dst[0, N) = src[0, N), ANDed with keep[0, N) unless keep is null, in vector chunks of 16 (N >= 16) or 8 bytes,
// the last chunk overlapping the one before. N >= 8.
template <int N>
[[gnu::always_inline]] inline void AndCopy(uint8_t* dst, const uint8_t* src, const uint8_t* keep) {
  static_assert(N >= 8);
  constexpr int kChunk = N >= 16 ? 16 : 8;
  typedef uint8_t Chunk __attribute__((vector_size(kChunk)));
  auto one = [&](int at) {
    Chunk v;
    std::memcpy(&v, src + at, kChunk);
    if (keep) {
      Chunk k;
      std::memcpy(&k, keep + at, kChunk);
      v &= k;
    }
    std::memcpy(dst + at, &v, kChunk);
  };
  for (int at = 0; at + kChunk <= N; at += kChunk) one(at);
  if constexpr (N % kChunk != 0) one(N - kChunk);
}

// The encoder core takes only scalars and the env's mask pointers: obs bytes are uint8_t stores, which may alias
// anything, so reading GridBatch fields inside the loop would force the compiler to reload them after every store.
// goal = size - 2 (the goal's x and y).
// Every step is branch-free in the direction and in the walls: random directions and layouts would mispredict any
// branch on them. A column is one vector load from the table, one AND with its visibility mask (occlusion only)
// and one vector store; the last column is stored exactly, so nothing past the obs is touched. Always inlined, so
// that each step loop gets its own copy with its occlusion setting folded in (GCC 12 otherwise calls it per env).
template <int V>
[[gnu::always_inline]] inline void EncodeObsCore(const uint64_t* rows, const uint64_t* cols, int ax, int ay, int dir,
                                                 int goal, bool see_through_walls, uint8_t* out) {
  constexpr int kH = V / 2;
  constexpr uint32_t kMask = (1u << V) - 1;
  constexpr int kColBytes = 3 * V;
  constexpr int kWide = ColumnTable<V>::kStride;
  typedef uint8_t Column __attribute__((vector_size(kWide)));
  // Which mask holds view column i, and where its bits start (derivation in grid_batch.h's mask layout):
  //   dir 0: row mask ay + i,            bits from ax + V - 1, reversed
  //   dir 1: column mask ax + 2kH - i,   bits from ay + V - 1, reversed
  //   dir 2: row mask ay + 2kH - i,      bits from ax,         forward
  //   dir 3: column mask ax + i,         bits from ay,         forward
  const bool odd = dir & 1, mirrored = dir == 1 || dir == 2, reversed = dir < 2;
  const int along = odd ? ay : ax, across = odd ? ax : ay;
  // The V masks are consecutive from `first` either way; the mirrored directions take them last to first. Loads at
  // fixed offsets and a select per column keep the walk off the stack (a signed stride cost a register per column).
  const uint64_t* first = (odd ? cols : rows) + across;
  const int shift = along + (reversed ? V - 1 : 0);
  const auto& patterns = kColumnTable<V>.patterns[reversed];
  uint32_t mask_bits[V];
  for (int t = 0; t < V; ++t) mask_bits[t] = static_cast<uint32_t>(first[t] >> shift) & kMask;
  // column_bits[i] bit k is view row k (forward) or V-1-k (reversed). The agent's own cell (view row V-1 of column
  // kH) reads empty whatever is stored there: it shows what the agent carries, nothing, even on the goal.
  // The select is an XOR under a mask: GCC 12 turned the ternary into a branch on the direction, which random
  // directions mispredict half the time.
  const uint32_t swap = 0u - static_cast<uint32_t>(mirrored);
  uint32_t column_bits[V];
  for (int i = 0; i < V; ++i) column_bits[i] = mask_bits[i] ^ ((mask_bits[i] ^ mask_bits[V - 1 - i]) & swap);
  column_bits[kH] &= ~(reversed ? 1u : 1u << (V - 1));
  // Occlusion: view row j (f = V-1-j cells ahead) lies along one mask of the other family:
  //   dir 0: column mask ax + kH + f, dir 1: row mask ay + kH + f, dir 2: column mask ax + kH - f,
  //   dir 3: row mask ay + kH - f; bits from (the other coordinate) + kH; bit k is view column k for dirs 0 and 3
  // and V-1-k for dirs 1 and 2. The closure is mirror-symmetric around kH, so it runs on bit k directly.
  // Masks outside the stored range (far ahead of the agent) are all wall. The agent's cell is always visible.
  uint32_t visible[V];
  if (!see_through_walls) {
    const int mask_count = static_cast<int>(cols - rows);
    const uint64_t* perp = odd ? rows : cols;
    const int perp_base = along + kH;
    const int ahead = dir < 2 ? 1 : -1;
    const int perp_shift = across + kH;
    uint32_t row_visible[V];
    uint32_t seeds = 1u << kH;
    for (int j = V - 1; j >= 0; --j) {
      const int idx = perp_base + ahead * (V - 1 - j);
      const uint64_t word = static_cast<unsigned>(idx) < static_cast<unsigned>(mask_count) ? perp[idx] : ~uint64_t{0};
      const uint32_t transparent = ~static_cast<uint32_t>(word >> perp_shift) & kMask;
      row_visible[j] = VisibleRowFast<V>(transparent, seeds);
    }
    VisibleColumns<V>(row_visible, mirrored, visible);
  }
  // Columns 0..V-2 are stored whole in increasing order where the padding fits in the obs (each overrun is
  // overwritten by the next column). The last one is copied exactly, from the tables rather than from a vector
  // register: a vector stored to the stack and reloaded in parts stalls store forwarding (7% of a step profile).
  constexpr bool kWideStores = kWide <= 3 * V * V - (V - 2) * kColBytes;
  auto keep_of = [&](int i) { return see_through_walls ? nullptr : kVisibleMaskTable<V>.masks[visible[i]].data(); };
  for (int i = 0; i < V - 1; ++i) {
    if constexpr (kWideStores) {
      Column bytes;
      std::memcpy(&bytes, patterns[column_bits[i]].data(), kWide);
      if (!see_through_walls) {
        Column keep;
        std::memcpy(&keep, keep_of(i), kWide);
        bytes &= keep;
      }
      std::memcpy(out + i * kColBytes, &bytes, kWide);
    } else {
      AndCopy<kColBytes>(out + i * kColBytes, patterns[column_bits[i]].data(), keep_of(i));
    }
  }
  AndCopy<kColBytes>(out + (V - 1) * kColBytes, patterns[column_bits[V - 1]].data(), keep_of(V - 1));
  // Goal patch, where it is seen: world offset -> (forward f, right r) -> view (i, j) = (r + kH, V - 1 - f). The
  // agent's own cell is left empty (see above).
  const int gx = goal - ax, gy = goal - ay;
  const int dx = kDirDx[dir], dy = kDirDy[dir];
  const int f = gx * dx + gy * dy, r = gy * dx - gx * dy;
  const bool in_view = static_cast<unsigned>(f) < static_cast<unsigned>(V) &&
                       static_cast<unsigned>(r + kH) < static_cast<unsigned>(V) && (f | r) != 0;
  if (in_view && (see_through_walls || ((visible[r + kH] >> (V - 1 - f)) & 1))) {
    std::memcpy(out + ((r + kH) * V + (V - 1 - f)) * 3, kGoalCell, 3);
  }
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
