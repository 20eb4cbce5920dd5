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
    // opaque[j] bit i = wall at view (i, j); only walls are opaque (the goal is transparent).
    uint32_t opaque[V] = {};
    for (int i = 0; i < V; ++i) {
      for (int j = 0; j < V; ++j) {
        const int k = kReversed[dir] ? V - 1 - j : j;
        opaque[j] |= ((column_bits[i] >> k) & 1u) << i;
      }
    }
    uint32_t seeds = 1u << kH;
    for (int j = V - 1; j >= 0; --j) {
      const uint32_t transparent = ~opaque[j] & kMask;
      uint32_t vis = seeds;
      for (;;) {  // sideways closure through transparent cells; the first opaque cell is seen but stops it
        const uint32_t t = vis & transparent;
        const uint32_t grown = (vis | (t << 1) | (t >> 1)) & kMask;
        if (grown == vis) break;
        vis = grown;
      }
      const uint32_t t = vis & transparent;
      seeds = (t | (t << 1) | (t >> 1)) & kMask;
      uint32_t hidden = ~vis & kMask;
      while (hidden) {
        const int i = __builtin_ctz(hidden);
        hidden &= hidden - 1;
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
