// Cell encoder: one env's cell plane, pose and carried code -> Minigrid's gen_obs (view * view * 3 bytes): slice the
// view (outside the grid reads as wall), process_vis on the opaque cells, hidden cells (0,0,0), then the agent's
// own cell shows what it carries.
//
// Two implementations of the one function, with identical bytes (cell_encoder_test compares them on random states):
//   - EncodeCellsScalar: a load and a select per view cell; every build has it, and it is the reference;
//   - EncodeCellsVbmi (view <= 7, built where the compiler targets AVX-512 VBMI and BMI2, as -march=native does on
//     the machines we measure): the whole view in a few byte permutes. The 7x7 window of a 19-wide plane spans at
//     most 6 * 19 + 7 = 121 bytes, so two masked 64-byte loads hold it and one two-source permute (vpermi2b) puts
//     the 49 codes in view order; one compare per axis turns the cells outside the grid into walls; a permute on a
//     table gives the opaque bits, which pext/pdep turn into the view columns process_vis works on, a table load per
//     column; and three permute pairs expand the codes into the 147 triple bytes.
// EncodeCells picks the VBMI one where it is built, at compile time (no per-env dispatch).
#pragma once
#include <array>
#include <cstdint>
#include <cstring>

#include "engine/cell.h"
#include "engine/obs_encoder_impl.h"
#include "engine/task.h"

#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512VBMI__) && defined(__BMI2__)
#include <immintrin.h>
#define GRIDPPO_CELL_ENCODER_VBMI 1
#endif

namespace gridppo::engine::detail {

// View geometry per direction: view cell k = i * V + j sits f = V-1-j cells ahead and r = i-kH to the right, i.e.
// at world offset (f dx - r dy, f dy + r dx).
template <int V>
struct ViewOffsets {
  int8_t dx[4][V * V], dy[4][V * V];
};
template <int V>
constexpr ViewOffsets<V> MakeViewOffsets() {
  ViewOffsets<V> t{};
  for (int d = 0; d < 4; ++d) {
    for (int i = 0; i < V; ++i) {
      for (int j = 0; j < V; ++j) {
        const int f = V - 1 - j, r = i - V / 2;
        t.dx[d][i * V + j] = static_cast<int8_t>(f * kDirDx[d] - r * kDirDy[d]);
        t.dy[d][i * V + j] = static_cast<int8_t>(f * kDirDy[d] + r * kDirDx[d]);
      }
    }
  }
  return t;
}
template <int V>
inline constexpr ViewOffsets<V> kViewOffsets = MakeViewOffsets<V>();

// The triples padded to 4 bytes (one load and one store per cell), with one extra code for an unseen cell.
inline constexpr uint8_t kUnseenCode = kNumCellCodes;
struct Triple4 {
  alignas(4) uint8_t b[4];
};
constexpr std::array<Triple4, kNumCellCodes + 1> MakeTriples() {
  std::array<Triple4, kNumCellCodes + 1> t{};
  for (int c = 0; c < kNumCellCodes; ++c)
    for (int k = 0; k < 3; ++k) t[c].b[k] = kCellTable[c].triple[k];
  return t;
}
inline constexpr std::array<Triple4, kNumCellCodes + 1> kTriples = MakeTriples();

template <int V>
inline void EncodeCellsScalar(const uint8_t* plane, int size, int ax, int ay, int dir, uint8_t carrying,
                              bool see_through_walls, uint8_t* out) {
  constexpr int kH = V / 2, kCells = V * V;
  const int8_t* ox = kViewOffsets<V>.dx[dir];
  const int8_t* oy = kViewOffsets<V>.dy[dir];
  uint8_t code[kCells];
  uint32_t transparent[V] = {};  // per view row j, bit i
  for (int i = 0; i < V; ++i) {
    for (int j = 0; j < V; ++j) {
      const int k = i * V + j;
      const int wx = ax + ox[k], wy = ay + oy[k];
      const bool inside = (static_cast<unsigned>(wx) < static_cast<unsigned>(size)) &
                          (static_cast<unsigned>(wy) < static_cast<unsigned>(size));
      const uint8_t cc = inside ? plane[wy * kPlaneSide + wx] : kCellWall;
      code[k] = cc;
      transparent[j] |= static_cast<uint32_t>(!kCellTable[cc].opaque) << i;
    }
  }
  uint32_t visible[V];
  if (see_through_walls) {
    for (int j = 0; j < V; ++j) visible[j] = ~0u;
  } else {
    uint32_t seeds = 1u << kH;
    for (int j = V - 1; j >= 0; --j) visible[j] = VisibleRowFast<V>(transparent[j], seeds);
  }
  // A select per cell rather than a loop over the hidden bits: their number varies from env to env and a loop on
  // it mispredicts.
  for (int i = 0; i < V; ++i)
    for (int j = 0; j < V; ++j) code[i * V + j] = ((visible[j] >> i) & 1) ? code[i * V + j] : kUnseenCode;
  code[kH * V + V - 1] = carrying;
  // 4-byte stores in increasing order: each one's spare byte is overwritten by the next cell; the last is exact.
  for (int k = 0; k < kCells - 1; ++k) std::memcpy(out + 3 * k, kTriples[code[k]].b, 4);
  std::memcpy(out + 3 * (kCells - 1), kTriples[code[kCells - 1]].b, 3);
}

#if defined(GRIDPPO_CELL_ENCODER_VBMI)

inline constexpr bool kCellEncoderVbmi = true;

// Per view size: everything the permutes index with, built once at compile time. Lanes past V * V only ever feed
// bytes that are not stored.
template <int V>
struct VbmiTables {
  alignas(64) uint8_t gather[4][64];  // view cell k -> its byte in the 128-byte window, per direction
  alignas(64) int8_t ox[4][64], oy[4][64];
  int16_t origin[4];                  // the window's first byte, relative to the agent's byte in the plane
  uint64_t column[V];                 // bits i * V + j, i = 0..V-1: view column j of a 64-bit cell mask
  alignas(64) uint8_t expand[3][64];  // output byte 64 q + b -> (its triple part << 5): the table's half
  alignas(64) uint8_t cell_of[3][64];  // output byte 64 q + b -> its view cell (64 q + b) / 3
  alignas(64) uint8_t triple[128];    // (part << 5) | code -> that part of the code's triple
  alignas(64) uint8_t opaque[64];     // code -> 1 if it blocks the view
};
template <int V>
constexpr VbmiTables<V> MakeVbmiTables() {
  static_assert(V * V <= 64 && (V - 1) * kPlaneSide + V <= 128);
  VbmiTables<V> t{};
  for (int d = 0; d < 4; ++d) {
    int lo = 1 << 14;
    for (int k = 0; k < V * V; ++k) {
      const int off = kViewOffsets<V>.dy[d][k] * kPlaneSide + kViewOffsets<V>.dx[d][k];
      lo = off < lo ? off : lo;
    }
    t.origin[d] = static_cast<int16_t>(lo);
    for (int k = 0; k < 64; ++k) {
      if (k < V * V) {
        t.gather[d][k] = static_cast<uint8_t>(kViewOffsets<V>.dy[d][k] * kPlaneSide + kViewOffsets<V>.dx[d][k] - lo);
        t.ox[d][k] = kViewOffsets<V>.dx[d][k];
        t.oy[d][k] = kViewOffsets<V>.dy[d][k];
      } else {
        t.ox[d][k] = t.oy[d][k] = -64;  // far outside: reads as wall
      }
    }
  }
  for (int j = 0; j < V; ++j)
    for (int i = 0; i < V; ++i) t.column[j] |= uint64_t{1} << (i * V + j);
  for (int q = 0; q < 3; ++q) {
    for (int b = 0; b < 64; ++b) {
      const int byte = 64 * q + b;
      t.cell_of[q][b] = static_cast<uint8_t>(byte / 3 < 64 ? byte / 3 : 63);
      t.expand[q][b] = static_cast<uint8_t>((byte % 3) << 5);
    }
  }
  for (int part = 0; part < 3; ++part)
    for (int c = 0; c <= kNumCellCodes; ++c) t.triple[(part << 5) | c] = kTriples[c].b[part];
  for (int c = 0; c < kNumCellCodes; ++c) t.opaque[c] = kCellTable[c].opaque ? 1 : 0;
  return t;
}
template <int V>
inline constexpr VbmiTables<V> kVbmiTables = MakeVbmiTables<V>();

inline __m512i Load64(const void* p) { return _mm512_load_si512(p); }

// Bytes [begin, begin + 64) of the plane's [0, kPlaneCells), as a load mask.
inline __mmask64 PlaneBytes(int begin) {
  const int lo = begin < 0 ? -begin : 0, hi = kPlaneCells - begin;
  if (lo >= 64 || hi <= 0) return 0;
  const uint64_t below_hi = hi >= 64 ? ~uint64_t{0} : (uint64_t{1} << hi) - 1;
  return below_hi & (~uint64_t{0} << lo);
}

template <int V>
inline void EncodeCellsVbmi(const uint8_t* plane, int size, int ax, int ay, int dir, uint8_t carrying,
                            bool see_through_walls, uint8_t* out) {
  constexpr int kH = V / 2, kBytes = 3 * V * V;
  const VbmiTables<V>& t = kVbmiTables<V>;
  // The window: two masked loads, so that no byte outside this env's plane is read (a masked-off byte cannot
  // fault). Cells in the grid always lie in the plane; the others are replaced by walls below.
  const int begin = ay * kPlaneSide + ax + t.origin[dir];
  const uintptr_t base = reinterpret_cast<uintptr_t>(plane) + static_cast<uintptr_t>(static_cast<intptr_t>(begin));
  const __m512i w0 = _mm512_maskz_loadu_epi8(PlaneBytes(begin), reinterpret_cast<const void*>(base));
  const __m512i w1 = _mm512_maskz_loadu_epi8(PlaneBytes(begin + 64), reinterpret_cast<const void*>(base + 64));
  __m512i code = _mm512_permutex2var_epi8(w0, Load64(t.gather[dir]), w1);
  const __m512i wx = _mm512_add_epi8(_mm512_set1_epi8(static_cast<char>(ax)), Load64(t.ox[dir]));
  const __m512i wy = _mm512_add_epi8(_mm512_set1_epi8(static_cast<char>(ay)), Load64(t.oy[dir]));
  const __m512i side = _mm512_set1_epi8(static_cast<char>(size));
  const __mmask64 inside = _mm512_cmplt_epu8_mask(wx, side) & _mm512_cmplt_epu8_mask(wy, side);
  code = _mm512_mask_blend_epi8(inside, _mm512_set1_epi8(static_cast<char>(kCellWall)), code);
  if (!see_through_walls) {
    const __m512i opaque = _mm512_permutexvar_epi8(code, Load64(t.opaque));
    const uint64_t transparent = _mm512_testn_epi8_mask(opaque, opaque);
    uint64_t visible = 0;
    uint32_t seeds = 1u << kH;
    for (int j = V - 1; j >= 0; --j) {
      const uint32_t row = VisibleRowFast<V>(static_cast<uint32_t>(_pext_u64(transparent, t.column[j])), seeds);
      visible |= _pdep_u64(row, t.column[j]);
    }
    code = _mm512_mask_blend_epi8(visible, _mm512_set1_epi8(static_cast<char>(kUnseenCode)), code);
  }
  code = _mm512_mask_set1_epi8(code, uint64_t{1} << (kH * V + V - 1), static_cast<char>(carrying));
  const __m512i triple_lo = Load64(t.triple), triple_hi = Load64(t.triple + 64);
  for (int q = 0; 64 * q < kBytes; ++q) {
    const __m512i cell = _mm512_permutexvar_epi8(Load64(t.cell_of[q]), code);
    const __m512i bytes = _mm512_permutex2var_epi8(triple_lo, _mm512_or_si512(cell, Load64(t.expand[q])), triple_hi);
    const int left = kBytes - 64 * q;
    const __mmask64 keep = left >= 64 ? ~uint64_t{0} : (uint64_t{1} << left) - 1;
    _mm512_mask_storeu_epi8(out + 64 * q, keep, bytes);
  }
}

template <int V>
inline void EncodeCells(const uint8_t* plane, int size, int ax, int ay, int dir, uint8_t carrying,
                        bool see_through_walls, uint8_t* out) {
  if constexpr (V * V <= 64) {
    EncodeCellsVbmi<V>(plane, size, ax, ay, dir, carrying, see_through_walls, out);
  } else {
    EncodeCellsScalar<V>(plane, size, ax, ay, dir, carrying, see_through_walls, out);
  }
}

#else

inline constexpr bool kCellEncoderVbmi = false;

template <int V>
inline void EncodeCells(const uint8_t* plane, int size, int ax, int ay, int dir, uint8_t carrying,
                        bool see_through_walls, uint8_t* out) {
  EncodeCellsScalar<V>(plane, size, ax, ay, dir, carrying, see_through_walls, out);
}

#endif

}  // namespace gridppo::engine::detail
