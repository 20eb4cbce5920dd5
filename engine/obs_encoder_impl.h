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
template <int V>
struct ColumnTable {
  static constexpr int kBytes = 3 * V;
  std::array<std::array<uint8_t, kBytes>, (1 << V)> forward{};
  std::array<std::array<uint8_t, kBytes>, (1 << V)> reversed{};
};

template <int V>
constexpr ColumnTable<V> MakeColumnTable() {
  ColumnTable<V> t;
  for (int bits = 0; bits < (1 << V); ++bits) {
    for (int j = 0; j < V; ++j) {
      const bool wf = (bits >> j) & 1, wr = (bits >> (V - 1 - j)) & 1;
      for (int c = 0; c < 3; ++c) {
        t.forward[bits][j * 3 + c] = wf ? kWallCell[c] : kEmptyCell[c];
        t.reversed[bits][j * 3 + c] = wr ? kWallCell[c] : kEmptyCell[c];
      }
    }
  }
  return t;
}

template <int V>
inline constexpr ColumnTable<V> kColumnTable = MakeColumnTable<V>();

template <int V>
inline void EncodeObsFixed(const GridBatch& b, int env, uint8_t* out) {
  constexpr int kH = V / 2;
  constexpr uint32_t kMask = (1u << V) - 1;
  constexpr int kColBytes = 3 * V;
  const int ax = b.agent_x[env], ay = b.agent_y[env], dir = b.agent_dir[env];
  const uint64_t* rows = b.RowMasks(env);
  const uint64_t* cols = rows + b.mask_count;
  // Which mask holds view column i, and where its bits start (derivation in grid_batch.h's mask layout).
  const uint64_t* base;
  int stride, shift;
  bool reversed;
  switch (dir) {
    case 0: base = rows + ay; stride = 1; shift = ax + V - 1; reversed = true; break;
    case 1: base = cols + ax + 2 * kH; stride = -1; shift = ay + V - 1; reversed = true; break;
    case 2: base = rows + ay + 2 * kH; stride = -1; shift = ax; reversed = false; break;
    default: base = cols + ax; stride = 1; shift = ay; reversed = false; break;
  }
  const auto& patterns = reversed ? kColumnTable<V>.reversed : kColumnTable<V>.forward;
  uint32_t column_bits[V];
  for (int i = 0; i < V; ++i) {
    column_bits[i] = static_cast<uint32_t>(base[stride * i] >> shift) & kMask;
    std::memcpy(out + i * kColBytes, patterns[column_bits[i]].data(), kColBytes);
  }
  // Goal patch: world offset -> (forward f, right r) -> view (i, j) = (r + kH, V - 1 - f).
  const int gx = b.config.size - 2 - ax, gy = b.config.size - 2 - ay;
  const int dx = kDirDx[dir], dy = kDirDy[dir];
  const int f = gx * dx + gy * dy, r = gy * dx - gx * dy;
  if (static_cast<unsigned>(f) < static_cast<unsigned>(V) && static_cast<unsigned>(r + kH) < static_cast<unsigned>(V)) {
    std::memcpy(out + ((r + kH) * V + (V - 1 - f)) * 3, kGoalCell, 3);
  }
  if (!b.config.see_through_walls) {
    // opaque[j] bit i = wall at view (i, j); only walls are opaque (the goal is transparent).
    uint32_t opaque[V] = {};
    for (int i = 0; i < V; ++i) {
      for (int j = 0; j < V; ++j) {
        const int k = reversed ? V - 1 - j : j;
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
