// The AVX2 + FMA register-blocked product that dense_forward.cc (the forward) and dense_backward.cc (the two
// backward products) both run: a [rows x depth] operand read as vectors down its columns, times columns of a
// second operand read one broadcast element at a time, into a column-major result. Internal to nn.
//
//   z[r + c * ldz] = (bias[r] +) s,  s = +0; for k = 0, 1, .., depth - 1 (ascending): s = fma(a[r + k * lda], b_kc, s)
//   with b_kc = b[k * sk + c * sc], for r < rows, c < cols.
//
// One chain per output whatever the shape, the panel it falls in or the columns beside it: the forward's
// specification (dense_forward.h), and the fixed order of the backward's (dense_backward.h).
// Stateless; safe from any thread.
#pragma once
#include <algorithm>
#include <cstddef>
#include <type_traits>
#include <utility>

#if defined(__AVX2__) && defined(__FMA__)
#include <immintrin.h>
#endif

// Under ASan and UBSan, a check on every load and every pointer step made the panels 17x slower (3.5 against 62
// GFLOP/s), most of the sanitizer stage's training time. So the panels run unchecked there, and their callers check
// every region the panels read or write once per call instead (CheckColumns): an overrun is still reported, as a
// read of the first poisoned byte.
#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/asan_interface.h>
#define GRIDPPO_PANEL_UNCHECKED __attribute__((no_sanitize("address", "undefined")))
#else
#define GRIDPPO_PANEL_UNCHECKED
#endif

namespace gridppo::nn::detail {

// ASan builds: reports the first poisoned byte of `cols` columns of `len` floats, `ld` apart. Empty otherwise.
inline void CheckColumns([[maybe_unused]] const float* p, [[maybe_unused]] int cols, [[maybe_unused]] std::size_t len,
                         [[maybe_unused]] std::ptrdiff_t ld) {
#if defined(__SANITIZE_ADDRESS__)
  for (int c = 0; c < cols; ++c) {
    const float* col = p + c * ld;
    if (const void* bad = __asan_region_is_poisoned(const_cast<float*>(col), len * sizeof(float))) {
      [[maybe_unused]] const volatile char byte = *static_cast<const volatile char*>(bad);  // ASan reports this read
    }
  }
#endif
}

// The columns of a product in panels of kCols, then one panel of the 1..kCols-1 left (of 2.. when kLastColumnApart:
// a last single column is then the caller's). panel(std::integral_constant<int, N>{}, c) runs the N columns from c;
// N is a constant, so each panel width is its own kernel. Both vector widths (Block8, Block16) walk with it.
template <int kCols, bool kLastColumnApart, typename Panel>
inline void ForEachPanel(int cols, Panel&& panel) {
  int c = 0;
  for (; c + kCols <= cols; c += kCols) panel(std::integral_constant<int, kCols>{}, c);
  [&]<int... N>(std::integer_sequence<int, N...>) {
    // One comparison per width: the remainder is one of them, so exactly one panel runs (or none).
    ((cols - c == N + 1 && (!kLastColumnApart || N > 0) ? panel(std::integral_constant<int, N + 1>{}, c) : void()),
     ...);
  }(std::make_integer_sequence<int, kCols - 1>{});
}

#if defined(__AVX2__) && defined(__FMA__)

// Lanes below `tail` (1..8) set.
inline __m256i TailMask8(int tail) {
  return _mm256_cmpgt_epi32(_mm256_set1_epi32(tail), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
}

// AVX2 has 16 registers of 8 floats: a panel of MV <= 2 row vectors x N <= 6 columns keeps 12 accumulators, 2
// vectors of `a` and a broadcast in them. A last single column runs as MV <= 8 x 1 instead: as 2 x 1 it was two FMA
// chains, each waiting on its own latency every k (batch-1 inference in the rollout: 60% of its samples sat on one
// instruction), and eight chains keep both FMA pipes busy, `a` read as FMA operands.
// The last row vector is stored through a mask of `tail` lanes; with kMaskedLoad it is also read through one, for
// an `a` whose columns end at `rows` (the backward's x and W^T; the forward's packed W is padded instead).
template <int MV, int N, bool kMaskedLoad>
GRIDPPO_PANEL_UNCHECKED inline void Panel8(const float* a, std::ptrdiff_t lda, const float* bias, int depth,
                                           const float* b, std::ptrdiff_t sk, std::ptrdiff_t sc, float* z,
                                           std::ptrdiff_t ldz, int tail) {
  // Every loop over n and v is unrolled by pragma: unless all of them are, GCC 12 keeps the accumulator array in
  // memory too and stores all 12 to the stack on every k, as many stores as FMAs. The store mask is built only after
  // the loop: held through it, it would be a 16th register (a masked load needs its own, so only tails have one).
  __m256 acc[N][MV];
#pragma GCC unroll 8
  for (int n = 0; n < N; ++n) {
#pragma GCC unroll 8
    for (int v = 0; v < MV; ++v) acc[n][v] = _mm256_setzero_ps();
  }
  [[maybe_unused]] __m256i load_mask;
  if constexpr (kMaskedLoad) load_mask = TailMask8(tail);
  for (int k = 0; k < depth; ++k) {
    __m256 w[MV];
#pragma GCC unroll 8
    for (int v = 0; v < MV; ++v) {
      if constexpr (kMaskedLoad) {
        w[v] = v == MV - 1 ? _mm256_maskload_ps(a + k * lda + 8 * v, load_mask) : _mm256_loadu_ps(a + k * lda + 8 * v);
      } else {
        w[v] = _mm256_loadu_ps(a + k * lda + 8 * v);
      }
    }
#pragma GCC unroll 8
    for (int n = 0; n < N; ++n) {
      const __m256 xb = _mm256_broadcast_ss(b + k * sk + n * sc);
#pragma GCC unroll 8
      for (int v = 0; v < MV; ++v) acc[n][v] = _mm256_fmadd_ps(w[v], xb, acc[n][v]);
    }
  }
  const __m256i last = TailMask8(tail);
#pragma GCC unroll 8
  for (int n = 0; n < N; ++n) {
#pragma GCC unroll 8
    for (int v = 0; v < MV; ++v) {
      const __m256 r = bias != nullptr ? _mm256_add_ps(acc[n][v], _mm256_loadu_ps(bias + 8 * v)) : acc[n][v];
      if (v == MV - 1) {
        _mm256_maskstore_ps(z + n * ldz + 8 * v, last, r);
      } else {
        _mm256_storeu_ps(z + n * ldz + 8 * v, r);
      }
    }
  }
}

inline constexpr int kPanelCols8 = 6;

// One block of MV row vectors over every column: panels of 6, then one of 2-5; a last single column is left to
// Product8 (see Panel8).
template <int MV, bool kMaskedLoad>
void Block8(const float* a, std::ptrdiff_t lda, const float* bias, int depth, const float* b, std::ptrdiff_t sk,
            std::ptrdiff_t sc, int cols, float* z, std::ptrdiff_t ldz, int tail) {
  ForEachPanel<kPanelCols8, true>(cols, [&](auto n, int c) {
    Panel8<MV, decltype(n)::value, kMaskedLoad>(a, lda, bias, depth, b + c * sc, sk, sc, z + c * ldz, ldz, tail);
  });
}

// The last single column over one block of up to 64 rows: mv (1-8) vectors, as Panel8<mv, 1>.
template <bool kMaskedLoad>
void Column8(int mv, const float* a, std::ptrdiff_t lda, const float* bias, int depth, const float* b,
             std::ptrdiff_t sk, float* z, int tail) {
  switch (mv) {
    case 8: Panel8<8, 1, kMaskedLoad>(a, lda, bias, depth, b, sk, 0, z, 0, tail); break;
    case 7: Panel8<7, 1, kMaskedLoad>(a, lda, bias, depth, b, sk, 0, z, 0, tail); break;
    case 6: Panel8<6, 1, kMaskedLoad>(a, lda, bias, depth, b, sk, 0, z, 0, tail); break;
    case 5: Panel8<5, 1, kMaskedLoad>(a, lda, bias, depth, b, sk, 0, z, 0, tail); break;
    case 4: Panel8<4, 1, kMaskedLoad>(a, lda, bias, depth, b, sk, 0, z, 0, tail); break;
    case 3: Panel8<3, 1, kMaskedLoad>(a, lda, bias, depth, b, sk, 0, z, 0, tail); break;
    case 2: Panel8<2, 1, kMaskedLoad>(a, lda, bias, depth, b, sk, 0, z, 0, tail); break;
    default: Panel8<1, 1, kMaskedLoad>(a, lda, bias, depth, b, sk, 0, z, 0, tail); break;
  }
}

// The product of the header comment. kMaskedLoads: `a`'s columns end at `rows` (nothing past them may be read);
// otherwise they are readable up to whole 16-float blocks. bias may be null (z = the sum).
template <bool kMaskedLoads>
void Product8(const float* a, std::ptrdiff_t lda, const float* bias, int rows, int depth, const float* b,
              std::ptrdiff_t sk, std::ptrdiff_t sc, int cols, float* z, std::ptrdiff_t ldz) {
  // Row blocks of 16 (two vectors); the last block has 1 or 2 vectors, its last one masked to the real rows.
  for (int r = 0; r < rows; r += 16) {
    const int width = std::min(16, rows - r);
    const int mv = (width + 7) / 8;
    const int tail = width - 8 * (mv - 1);
    const float* br = bias != nullptr ? bias + r : nullptr;
    const bool masked = kMaskedLoads && tail < 8;
    if (mv == 2) {
      if (masked) {
        Block8<2, true>(a + r, lda, br, depth, b, sk, sc, cols, z + r, ldz, tail);
      } else {
        Block8<2, false>(a + r, lda, br, depth, b, sk, sc, cols, z + r, ldz, tail);
      }
    } else if (masked) {
      Block8<1, true>(a + r, lda, br, depth, b, sk, sc, cols, z + r, ldz, tail);
    } else {
      Block8<1, false>(a + r, lda, br, depth, b, sk, sc, cols, z + r, ldz, tail);
    }
  }
  if (cols % kPanelCols8 != 1) return;
  const float* bc = b + (cols - 1) * sc;
  float* zc = z + (cols - 1) * ldz;
  for (int r = 0; r < rows; r += 64) {
    const int width = std::min(64, rows - r);
    const int mv = (width + 7) / 8;
    const int tail = width - 8 * (mv - 1);
    const float* br = bias != nullptr ? bias + r : nullptr;
    if (kMaskedLoads && tail < 8) {
      Column8<true>(mv, a + r, lda, br, depth, bc, sk, zc + r, tail);
    } else {
      Column8<false>(mv, a + r, lda, br, depth, bc, sk, zc + r, tail);
    }
  }
}

#endif  // __AVX2__ && __FMA__

}  // namespace gridppo::nn::detail
