// Cell encoder: one env's cell plane, pose and carried code -> Minigrid's gen_obs (view * view * 3 bytes): slice the
// view (outside the grid reads as wall), process_vis on the opaque cells, hidden cells (0,0,0), then the agent's
// own cell shows what it carries. A plane is `height` rows of `stride` bytes (CellView); codes turn into their
// appearance (cell.h: a box looks the same whatever it holds) before the triples are looked up.
//
// Three implementations of the one function, with identical bytes (cell_encoder_test compares them on random
// states):
//   - EncodeCellsScalar: a load and a select per view cell; every build has it, and it is the reference;
//   - EncodeCellsWords (view 7, every build): the window as 7 plane-row words, see its comment below; the AVX2
//     lookups where the target has them;
//   - EncodeCellsVbmi (view <= 7, built where the compiler targets AVX-512 VBMI and BMI2, as -march=native does on
//     the machines we measure): the whole view in a few byte permutes. The 7x7 window of a plane with a stride up
//     to 20 spans at most 6 * 20 + 7 = 127 bytes, so two masked 64-byte loads hold it and one two-source permute
//     (vpermi2b) puts the 49 codes in view order (MultiRoom's stride of 25 takes a third load and a permute more);
//     one compare per axis turns the cells outside the grid into walls; a permute on a table gives the opaque
//     bits, which pext/pdep turn into the view columns process_vis works on, a table load per column; and three
//     permute pairs expand the codes into the 147 triple bytes (all three parts of the 41 appearances' triples fit
//     one 128-byte table).
// EncodeCells picks the VBMI one where it is built, else the word one for view 7, at compile time (no per-env
// dispatch).
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>

#include "engine/cell.h"
#include "engine/cell_view.h"
#include "engine/obs_encoder_impl.h"
#include "engine/task.h"

#if defined(__AVX2__)
#include <immintrin.h>
#endif
#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512VBMI__) && defined(__BMI2__)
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

// The triples of every appearance (cell.h) padded to 4 bytes (one load and one store per cell); the last entry,
// kAppearanceUnseen, is the unseen cell (0, 0, 0).
struct Triple4 {
  alignas(4) uint8_t b[4];
};
constexpr std::array<Triple4, kNumAppearances + 1> MakeTriples() {
  std::array<Triple4, kNumAppearances + 1> t{};
  for (int a = 0; a < kNumAppearances; ++a) {
    const uint8_t code = a >= kAppearanceBox0 ? BoxCell(a - kAppearanceBox0) : static_cast<uint8_t>(a);
    for (int k = 0; k < 3; ++k) t[a].b[k] = kCellTable[code].triple[k];
  }
  return t;
}
inline constexpr std::array<Triple4, kNumAppearances + 1> kTriples = MakeTriples();

// Bit a set where appearance a blocks the view (wall, closed or locked door: all below 32).
inline constexpr uint64_t kOpaqueAppearances = [] {
  uint64_t bits = 0;
  for (int a = 0; a < kCellBall0; ++a) bits |= static_cast<uint64_t>(kCellTable[a].opaque) << a;
  return bits;
}();
static_assert(kOpaqueAppearances >> 32 == 0, "the AVX2 classifier looks up 32 appearances");

// The obs bytes of kCells view cells' appearances: 4-byte stores in increasing order, each one's spare byte
// overwritten by the next cell; the last is exact.
template <int kCells>
inline void WriteTriples(const uint8_t* appearance, uint8_t* out) {
  for (int k = 0; k < kCells - 1; ++k) std::memcpy(out + 3 * k, kTriples[appearance[k]].b, 4);
  std::memcpy(out + 3 * (kCells - 1), kTriples[appearance[kCells - 1]].b, 3);
}

template <int V>
inline void EncodeCellsScalar(const uint8_t* plane, const CellView& view, int width, int height, int ax, int ay,
                              int dir, uint8_t carrying, bool see_through_walls, uint8_t* out) {
  constexpr int kH = V / 2, kCells = V * V;
  const int8_t* ox = kViewOffsets<V>.dx[dir];
  const int8_t* oy = kViewOffsets<V>.dy[dir];
  uint8_t code[kCells];
  uint32_t transparent[V] = {};  // per view row j, bit i
  for (int i = 0; i < V; ++i) {
    for (int j = 0; j < V; ++j) {
      const int k = i * V + j;
      const int wx = ax + ox[k], wy = ay + oy[k];
      const bool inside = (static_cast<unsigned>(wx) < static_cast<unsigned>(width)) &
                          (static_cast<unsigned>(wy) < static_cast<unsigned>(height));
      const uint8_t cc = inside ? plane[wy * view.stride + wx] : kCellWall;
      code[k] = Appearance(cc);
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
    for (int j = 0; j < V; ++j) code[i * V + j] = ((visible[j] >> i) & 1) ? code[i * V + j] : kAppearanceUnseen;
  code[kH * V + V - 1] = Appearance(carrying);
  WriteTriples<kCells>(code, out);
}

// --- The word encoder (view 7, every build; the one that runs where the permutes are not built) ---------------
// The 7x7 window of world cells the view covers is 7 plane rows of 7 bytes: one 8-byte load each. View row i
// (byte j = view cell (i, j)) is then a window row or column, forward or reversed, per direction, so one 8 x 8 byte
// transpose (dirs 1 and 3) and byte reversals put the codes in view order; occlusion works on 64-bit masks with bit
// 8 i + j, transposed to rows for process_vis and back.

// Transposes an 8 x 8 matrix of bytes (byte c of m[r] <-> byte r of m[c]) in three stages of swaps.
inline void TransposeBytes8(uint64_t (&m)[8]) {
  constexpr uint64_t kMasks[3] = {0x00FF00FF00FF00FFull, 0x0000FFFF0000FFFFull, 0x00000000FFFFFFFFull};
  for (int stage = 0, width = 1; stage < 3; ++stage, width <<= 1) {
    for (int r = 0; r < 8; ++r) {
      if (r & width) continue;
      const uint64_t t = ((m[r] >> (8 * width)) ^ m[r + width]) & kMasks[stage];
      m[r + width] ^= t;
      m[r] ^= t << (8 * width);
    }
  }
}

// Bytes 0..6 of w in reverse order (byte 7 becomes 0).
inline uint64_t ReverseBytes7(uint64_t w) { return __builtin_bswap64(w) >> 8; }

// For each 7-bit pattern, the word whose byte k is 0xFF where bit k is set.
struct ByteMaskTable {
  uint64_t of[128];
};
constexpr ByteMaskTable MakeByteMaskTable() {
  ByteMaskTable t{};
  for (int bits = 0; bits < 128; ++bits)
    for (int k = 0; k < 7; ++k) t.of[bits] |= ((bits >> k) & 1) ? uint64_t{0xFF} << (8 * k) : 0;
  return t;
}
inline constexpr ByteMaskTable kByteMasks = MakeByteMaskTable();

inline constexpr uint64_t kLowBytes = 0x0101010101010101ull;

// Cell codes -> appearances, eight bytes at a time: a byte with bit 7 set is a box, which looks like
// kAppearanceBox0 + its colour.
inline uint64_t Appearances8(uint64_t w) {
  const uint64_t box = ((w >> 7) & kLowBytes) * 0xFF;
  return (w & ~box) | ((kLowBytes * kAppearanceBox0 + (w & kLowBytes * 7)) & box);
}

// Bit 8 i + j set where byte j of rows[i] is an opaque appearance (i, j < 7). With AVX2, two table lookups of 16
// each (pshufb) classify all 64 bytes at once, instead of a shift and a mask per cell (FourRooms, one thread: 4.6
// against 4.2 M steps/s); appearances from 32 up are never opaque.
inline uint64_t OpaqueBits(const uint64_t (&rows)[8]) {
#if defined(__AVX2__)
  alignas(32) static constexpr auto kHalves = [] {
    std::array<std::array<uint8_t, 32>, 2> t{};
    for (int half = 0; half < 2; ++half)
      for (int b = 0; b < 32; ++b) t[half][b] = ((kOpaqueAppearances >> (16 * half + b % 16)) & 1) ? 0x80 : 0;
    return t;
  }();
  const __m256i low = _mm256_load_si256(reinterpret_cast<const __m256i*>(kHalves[0].data()));
  const __m256i high = _mm256_load_si256(reinterpret_cast<const __m256i*>(kHalves[1].data()));
  const __m256i below32 = _mm256_set1_epi8(32);
  auto classify = [&](const uint64_t* four) {
    const __m256i c = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(four));
    // Bit 4 of each appearance, moved to bit 7, picks the half; the lookups use bits 0-3.
    const __m256i pick = _mm256_slli_epi16(c, 3);
    const __m256i opaque = _mm256_blendv_epi8(_mm256_shuffle_epi8(low, c), _mm256_shuffle_epi8(high, c), pick);
    return static_cast<uint32_t>(_mm256_movemask_epi8(_mm256_and_si256(opaque, _mm256_cmpgt_epi8(below32, c))));
  };
  return (classify(rows) | static_cast<uint64_t>(classify(rows + 4)) << 32) & 0x007F7F7F7F7F7F7Full;
#else
  uint64_t bits = 0;
  for (int i = 0; i < 7; ++i) {
    for (int j = 0; j < 7; ++j) {
      const uint32_t a = static_cast<uint32_t>(rows[i] >> (8 * j)) & 0x3F;
      bits |= ((kOpaqueAppearances >> a) & 1u) << (8 * i + j);
    }
  }
  return bits;
#endif
}

// The 147 obs bytes of 7 view rows of appearances (byte j of v[i] = view cell (i, j)).
// With AVX2, a view row's 21 bytes are one vector: a byte shuffle spreads each appearance over its three bytes,
// three 64-entry lookups (four pshufb each, picked by bits 4 and 5) give the three parts of every triple, and
// constant masks keep each byte's part. Rows 0-5 are stored 32 bytes wide in increasing order (each overrun is
// overwritten by the next row), the last exactly. Without it, WriteTriples.
inline void ExpandTriples7(const uint64_t (&v)[8], uint8_t* out) {
#if defined(__AVX2__)
  static_assert(kNumAppearances + 1 <= 64);
  struct Tables {
    alignas(32) uint8_t part[3][4][32];  // [part][quarter]: appearance 16 quarter + (b % 16) -> that triple part
    alignas(32) uint8_t spread[32];      // output byte b -> its cell b / 3 (lane 1: b counts from 16)
    alignas(32) uint8_t keep[3][32];     // 0xFF where output byte b is part p of its triple
  };
  static constexpr Tables kT = [] {
    Tables t{};
    for (int p = 0; p < 3; ++p)
      for (int quarter = 0; quarter < 4; ++quarter)
        for (int b = 0; b < 32; ++b) {
          const int a = 16 * quarter + b % 16;
          t.part[p][quarter][b] = a <= kNumAppearances ? kTriples[a].b[p] : 0;
        }
    for (int b = 0; b < 32; ++b) {
      t.spread[b] = static_cast<uint8_t>(b / 3);
      for (int p = 0; p < 3; ++p) t.keep[p][b] = b % 3 == p ? 0xFF : 0;
    }
    return t;
  }();
  auto load = [](const uint8_t* p) { return _mm256_load_si256(reinterpret_cast<const __m256i*>(p)); };
  const __m256i spread = load(kT.spread);
  auto row = [&](uint64_t codes) {
    // Both lanes hold the row's 8 appearances; lane 1 indexes them from its own start, so cell b / 3 of byte
    // b >= 16 is byte b / 3 of the lane too (cells 5-10; bytes 7-10 feed only the overrun).
    const __m256i c = _mm256_shuffle_epi8(_mm256_set1_epi64x(static_cast<long long>(codes)), spread);
    const __m256i bit4 = _mm256_slli_epi16(c, 3), bit5 = _mm256_slli_epi16(c, 2);  // at bit 7: blendv's selector
    __m256i bytes = _mm256_setzero_si256();
    for (int p = 0; p < 3; ++p) {
      const __m256i lo = _mm256_blendv_epi8(_mm256_shuffle_epi8(load(kT.part[p][0]), c),
                                            _mm256_shuffle_epi8(load(kT.part[p][1]), c), bit4);
      const __m256i hi = _mm256_blendv_epi8(_mm256_shuffle_epi8(load(kT.part[p][2]), c),
                                            _mm256_shuffle_epi8(load(kT.part[p][3]), c), bit4);
      bytes = _mm256_or_si256(bytes, _mm256_and_si256(_mm256_blendv_epi8(lo, hi, bit5), load(kT.keep[p])));
    }
    return bytes;
  };
  for (int i = 0; i < 6; ++i) _mm256_storeu_si256(reinterpret_cast<__m256i*>(out + 21 * i), row(v[i]));
  const __m256i last = row(v[6]);
  _mm_storeu_si128(reinterpret_cast<__m128i*>(out + 126), _mm256_castsi256_si128(last));
  const uint64_t tail = static_cast<uint64_t>(_mm256_extract_epi64(last, 2));  // bytes 16-23 of the row
  std::memcpy(out + 142, &tail, 5);
#else
  uint8_t code[49];
  for (int i = 0; i < 7; ++i)
    for (int j = 0; j < 7; ++j) code[7 * i + j] = static_cast<uint8_t>(v[i] >> (8 * j));
  WriteTriples<49>(code, out);
#endif
}

inline void EncodeCellsWords(const uint8_t* plane, const CellView& view, int width, int height, int ax, int ay,
                             int dir, uint8_t carrying, bool see_through_walls, uint8_t* out) {
  constexpr int V = 7, kH = 3;
  const int stride = view.stride;
  // The window's corner: the view spans f = 0..6 ahead and r = -3..3 to the right.
  const int dx = kDirDx[dir], dy = kDirDy[dir];
  const int x0 = ax + std::min(0, 6 * dx) - kH * (dx == 0), y0 = ay + std::min(0, 6 * dy) - kH * (dy == 0);
  // Window row t: bytes u = cells (x0 + u, y0 + t). Each load starts in the plane row and ends in it (x clamped to
  // [0, stride - 8]); the shift puts byte u at x0 + u, and cells outside the grid become walls.
  const int xc = std::clamp(x0, 0, stride - 8);
  const int down = std::max(x0 - xc, 0) * 8, up = std::max(xc - x0, 0) * 8;
  const uint32_t row_bits = (1u << width) - 1;
  const uint32_t x_inside = (x0 >= 0 ? row_bits >> x0 : row_bits << -x0) & 0x7F;
  const uint64_t keep = kByteMasks.of[x_inside];
  const uint64_t walls = kLowBytes * kCellWall;
  uint64_t m[8];
  for (int t = 0; t < V; ++t) {
    const int y = y0 + t;
    uint64_t w = walls;
    if (static_cast<unsigned>(y) < static_cast<unsigned>(height)) {
      std::memcpy(&w, plane + y * stride + xc, 8);
      // Shifts of 64 bits or more are not defined: a window far outside the row keeps only walls.
      w = down >= 64 || up >= 64 ? walls : ((Appearances8(w) >> down) << up & keep) | (walls & ~keep);
    }
    m[t] = w;
  }
  m[7] = 0;
  // View row i, byte j = view (i, j), f = 6 - j ahead and r = i - 3 right:
  //   dir 0: u = 6 - j, t = i;  dir 1: u = 6 - i, t = 6 - j;  dir 2: u = j, t = 6 - i;  dir 3: u = i, t = j.
  uint64_t v[8];
  if (dir & 1) TransposeBytes8(m);  // m[u] byte t
  for (int i = 0; i < V; ++i) {
    switch (dir) {
      case 0: v[i] = ReverseBytes7(m[i]); break;
      case 1: v[i] = ReverseBytes7(m[6 - i]); break;
      case 2: v[i] = m[6 - i]; break;
      default: v[i] = m[i]; break;
    }
  }
  v[7] = 0;
  if (!see_through_walls) {
    // process_vis runs on view rows j (bit i); the bits come in with bit 8 i + j and go back the same way.
    const uint64_t transparent = TransposeBits8(~OpaqueBits(v));
    uint64_t visible = 0;
    uint32_t seeds = 1u << kH;
    for (int j = V - 1; j >= 0; --j) {
      const uint32_t row = VisibleRowFast<V>(static_cast<uint32_t>(transparent >> (8 * j)) & 0x7F, seeds);
      visible |= static_cast<uint64_t>(row) << (8 * j);
    }
    visible = TransposeBits8(visible);
    for (int i = 0; i < V; ++i) {
      const uint64_t seen = kByteMasks.of[(visible >> (8 * i)) & 0x7F];
      v[i] = (v[i] & seen) | (kLowBytes * kAppearanceUnseen & ~seen);
    }
  }
  v[kH] = (v[kH] & ~(uint64_t{0xFF} << 48)) | (static_cast<uint64_t>(Appearance(carrying)) << 48);
  ExpandTriples7(v, out);
}

#if defined(GRIDPPO_CELL_ENCODER_VBMI)

inline constexpr bool kCellEncoderVbmi = true;

// Per view size: everything the permutes index with that does not depend on the plane's stride (CellView has the
// gather), built once at compile time. Lanes past V * V only ever feed bytes that are not stored.
template <int V>
struct VbmiTables {
  alignas(64) int8_t ox[4][64], oy[4][64];
  uint64_t column[V];                   // bits i * V + j, i = 0..V-1: view column j of a 64-bit cell mask
  alignas(64) uint8_t cell_of[3][64];   // output byte 64 q + b -> its view cell (64 q + b) / 3
  alignas(64) uint8_t part_of[3][64];   // output byte 64 q + b -> kParts * (its byte of the triple)
  alignas(64) uint8_t triple[128];      // kParts * part + appearance -> that byte of the appearance's triple
  alignas(64) uint8_t opaque[64];       // appearance -> 1 if it blocks the view
};
// The three parts of every appearance's triple (unseen included) side by side in one 128-byte table, so one
// two-source permute gives every output byte.
inline constexpr int kParts = kNumAppearances + 1;
static_assert(3 * kParts <= 128);

template <int V>
constexpr VbmiTables<V> MakeVbmiTables() {
  static_assert(V * V <= 64);
  VbmiTables<V> t{};
  for (int d = 0; d < 4; ++d) {
    for (int k = 0; k < 64; ++k) {
      if (k < V * V) {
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
      t.part_of[q][b] = static_cast<uint8_t>(kParts * (byte % 3));
    }
  }
  for (int part = 0; part < 3; ++part)
    for (int a = 0; a <= kNumAppearances; ++a) t.triple[kParts * part + a] = kTriples[a].b[part];
  for (int a = 0; a < kNumAppearances; ++a) t.opaque[a] = (kOpaqueAppearances >> a) & 1;
  return t;
}
template <int V>
inline constexpr VbmiTables<V> kVbmiTables = MakeVbmiTables<V>();

inline __m512i Load64(const void* p) { return _mm512_load_si512(p); }

// vpermb: byte k of the result is table[index[k] & 63]. GCC 12's _mm512_permutexvar_epi8 passes an uninitialized
// vector as its unused merge source, which -Wuninitialized reports wherever it inlines; the zero-masked form with
// every lane kept compiles to the same instruction.
inline __m512i PermuteBytes(__m512i index, __m512i table) {
  return _mm512_maskz_permutexvar_epi8(~__mmask64{0}, index, table);
}

// Bytes [begin, begin + 64) of the plane's [0, plane_bytes), as a load mask.
inline __mmask64 PlaneBytes(int begin, int plane_bytes) {
  const int lo = begin < 0 ? -begin : 0, hi = plane_bytes - begin;
  if (lo >= 64 || hi <= 0) return 0;
  const uint64_t below_hi = hi >= 64 ? ~uint64_t{0} : (uint64_t{1} << hi) - 1;
  return below_hi & (~uint64_t{0} << lo);
}

template <int V>
[[gnu::always_inline]] inline void EncodeCellsVbmi(const uint8_t* plane, const CellView& view, int width, int height, int ax, int ay,
                            int dir, uint8_t carrying, bool see_through_walls, uint8_t* out) {
  constexpr int kH = V / 2, kBytes = 3 * V * V;
  const VbmiTables<V>& t = kVbmiTables<V>;
  // The window: masked loads, so that no byte outside this env's plane is read (a masked-off byte cannot fault).
  // Cells in the grid always lie in the plane; the others are replaced by walls below.
  const int begin = ay * view.stride + ax + view.origin[dir];
  const uintptr_t base = reinterpret_cast<uintptr_t>(plane) + static_cast<uintptr_t>(static_cast<intptr_t>(begin));
  const __m512i w0 = _mm512_maskz_loadu_epi8(PlaneBytes(begin, view.plane_bytes), reinterpret_cast<const void*>(base));
  const __m512i w1 =
      _mm512_maskz_loadu_epi8(PlaneBytes(begin + 64, view.plane_bytes), reinterpret_cast<const void*>(base + 64));
  const __m512i gather = Load64(view.gather[dir]);
  __m512i code = _mm512_permutex2var_epi8(w0, gather, w1);
  if (view.loads > 2) {  // a window past 128 bytes: its lanes with bit 7 set come from a third load
    const __m512i w2 =
        _mm512_maskz_loadu_epi8(PlaneBytes(begin + 128, view.plane_bytes), reinterpret_cast<const void*>(base + 128));
    code = _mm512_mask_permutexvar_epi8(code, _mm512_movepi8_mask(gather), gather, w2);
  }
  const __m512i wx = _mm512_add_epi8(_mm512_set1_epi8(static_cast<char>(ax)), Load64(t.ox[dir]));
  const __m512i wy = _mm512_add_epi8(_mm512_set1_epi8(static_cast<char>(ay)), Load64(t.oy[dir]));
  const __mmask64 inside = _mm512_cmplt_epu8_mask(wx, _mm512_set1_epi8(static_cast<char>(width))) &
                           _mm512_cmplt_epu8_mask(wy, _mm512_set1_epi8(static_cast<char>(height)));
  code = _mm512_mask_blend_epi8(inside, _mm512_set1_epi8(static_cast<char>(kCellWall)), code);
  // Codes -> appearances: a box (bit 7) looks like kAppearanceBox0 + its colour.
  code = _mm512_mask_add_epi8(code, _mm512_movepi8_mask(code),
                              _mm512_and_si512(code, _mm512_set1_epi8(7)), _mm512_set1_epi8(kAppearanceBox0));
  if (!see_through_walls) {
    const __m512i opaque = PermuteBytes(code, Load64(t.opaque));
    const uint64_t transparent = _mm512_testn_epi8_mask(opaque, opaque);
    uint64_t visible = 0;
    uint32_t seeds = 1u << kH;
    for (int j = V - 1; j >= 0; --j) {
      const uint32_t row = VisibleRowFast<V>(static_cast<uint32_t>(_pext_u64(transparent, t.column[j])), seeds);
      visible |= _pdep_u64(row, t.column[j]);
    }
    code = _mm512_mask_blend_epi8(visible, _mm512_set1_epi8(static_cast<char>(kAppearanceUnseen)), code);
  }
  code = _mm512_mask_set1_epi8(code, uint64_t{1} << (kH * V + V - 1), static_cast<char>(Appearance(carrying)));
  const __m512i triple_lo = Load64(t.triple), triple_hi = Load64(t.triple + 64);
  for (int q = 0; 64 * q < kBytes; ++q) {
    const __m512i cell = PermuteBytes(Load64(t.cell_of[q]), code);
    const __m512i index = _mm512_add_epi8(cell, Load64(t.part_of[q]));
    const __m512i bytes = _mm512_permutex2var_epi8(triple_lo, index, triple_hi);
    const int left = kBytes - 64 * q;
    _mm512_mask_storeu_epi8(out + 64 * q, TailMask64(left), bytes);
  }
}

template <int V>
[[gnu::always_inline]] inline void EncodeCells(const uint8_t* plane, const CellView& view, int width, int height,
                                               int ax, int ay, int dir, uint8_t carrying, bool see_through_walls,
                                               uint8_t* out) {
  if constexpr (V * V <= 64) {
    EncodeCellsVbmi<V>(plane, view, width, height, ax, ay, dir, carrying, see_through_walls, out);
  } else {
    EncodeCellsScalar<V>(plane, view, width, height, ax, ay, dir, carrying, see_through_walls, out);
  }
}

#else

inline constexpr bool kCellEncoderVbmi = false;

template <int V>
inline void EncodeCells(const uint8_t* plane, const CellView& view, int width, int height, int ax, int ay, int dir,
                        uint8_t carrying, bool see_through_walls, uint8_t* out) {
  if constexpr (V == 7) {
    EncodeCellsWords(plane, view, width, height, ax, ay, dir, carrying, see_through_walls, out);
  } else {
    EncodeCellsScalar<V>(plane, view, width, height, ax, ay, dir, carrying, see_through_walls, out);
  }
}

#endif

}  // namespace gridppo::engine::detail
