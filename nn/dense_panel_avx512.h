// The AVX-512 register-blocked product that dense_forward.cc (the forward) and dense_backward.cc (the two backward
// products) run where the CPU has AVX-512: the contract of dense_panel_avx2.h's Product8, 16 rows per vector.
//
//   z[r + c * ldz] = (bias[r] +) s,  s = +0; for k = 0, 1, .., depth - 1 (ascending): s = fma(a[r + k * lda], b_kc, s)
//   with b_kc = b[k * sk + c * sc], for r < rows, c < cols.
//
// Each output is one chain in that order whatever the vector width, so this path, Product8 and the portable loops
// give the same bits for the same operands. (Whole runs still differ between AVX2 and AVX-512 builds: other steps
// of the update, Eigen's reductions among them, sum in an order that follows the vector width.) Internal to nn.
// Stateless; safe from any thread.
#pragma once
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <type_traits>

#include "nn/dense_panel_avx2.h"  // GRIDPPO_PANEL_UNCHECKED, CheckColumns, ForEachPanel

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace gridppo::nn::detail {

// A 16-lane mask (an __mmask16) with the lanes below `tail` (>= 0) set: all of them from 16 up. Outside the AVX-512
// guard, for the bf16 kernels too, which carry their own target attribute in every build.
constexpr std::uint16_t TailMask16(int tail) {
  return tail >= 16 ? std::uint16_t{0xFFFF} : static_cast<std::uint16_t>((1u << tail) - 1u);
}

#if defined(__AVX512F__)

// A panel of MV <= 4 row vectors x N <= 6 columns: 24 accumulators, 4 vectors of `a` and a broadcast fit the 32
// registers, so per k, MV loads and N broadcasts feed MV * N FMAs. The last row vector is stored through `last`;
// with kMaskedLoad it is also read through it (masked loads do not fault past the mask), for an `a` whose columns
// end at `rows` (the backward's x and W^T; the forward's packed W is padded instead).
template <int MV, int N, bool kMaskedLoad>
GRIDPPO_PANEL_UNCHECKED inline void Panel16(const float* a, std::ptrdiff_t lda, const float* bias, int depth,
                                            const float* b, std::ptrdiff_t sk, std::ptrdiff_t sc, float* z,
                                            std::ptrdiff_t ldz, __mmask16 last) {
  __m512 acc[N][MV];
#pragma GCC unroll 8
  for (int n = 0; n < N; ++n) {
#pragma GCC unroll 8
    for (int v = 0; v < MV; ++v) acc[n][v] = _mm512_setzero_ps();
  }
  for (int k = 0; k < depth; ++k) {
    __m512 w[MV];
#pragma GCC unroll 8
    for (int v = 0; v < MV; ++v) {
      const float* p = a + k * lda + 16 * v;
      w[v] = kMaskedLoad && v == MV - 1 ? _mm512_maskz_loadu_ps(last, p) : _mm512_loadu_ps(p);
    }
#pragma GCC unroll 8
    for (int n = 0; n < N; ++n) {
      const __m512 xb = _mm512_set1_ps(b[k * sk + n * sc]);
#pragma GCC unroll 8
      for (int v = 0; v < MV; ++v) acc[n][v] = _mm512_fmadd_ps(w[v], xb, acc[n][v]);
    }
  }
#pragma GCC unroll 8
  for (int n = 0; n < N; ++n) {
#pragma GCC unroll 8
    for (int v = 0; v < MV; ++v) {
      const __m512 r = bias != nullptr ? _mm512_add_ps(acc[n][v], _mm512_loadu_ps(bias + 16 * v)) : acc[n][v];
      _mm512_mask_storeu_ps(z + n * ldz + 16 * v, v == MV - 1 ? last : static_cast<__mmask16>(0xFFFF), r);
    }
  }
}

inline constexpr int kPanelCols16 = 6;

// One block of MV row vectors over every column: panels of 6, then one of 1-5.
template <int MV, bool kMaskedLoad>
void Block16(const float* a, std::ptrdiff_t lda, const float* bias, int depth, const float* b, std::ptrdiff_t sk,
             std::ptrdiff_t sc, int cols, float* z, std::ptrdiff_t ldz, __mmask16 last) {
  ForEachPanel<kPanelCols16, false>(cols, [&](auto n, int c) {
    Panel16<MV, decltype(n)::value, kMaskedLoad>(a, lda, bias, depth, b + c * sc, sk, sc, z + c * ldz, ldz, last);
  });
}

template <int MV>
void Block16Masked(bool masked, const float* a, std::ptrdiff_t lda, const float* bias, int depth, const float* b,
                   std::ptrdiff_t sk, std::ptrdiff_t sc, int cols, float* z, std::ptrdiff_t ldz, __mmask16 last) {
  if (masked) {
    Block16<MV, true>(a, lda, bias, depth, b, sk, sc, cols, z, ldz, last);
  } else {
    Block16<MV, false>(a, lda, bias, depth, b, sk, sc, cols, z, ldz, last);
  }
}

// The product of the header comment. kMaskedLoads: `a`'s columns end at `rows` (nothing past them may be read);
// otherwise they are readable up to whole 16-float blocks. bias may be null (z = the sum); when given, it is read in
// whole 16-float vectors, so it must be padded to them (the forward's packed bias row is).
// Row blocks of 64 (four vectors) over `rows`; the last block has 1-4 vectors, its last one masked to the real rows:
// f(std::integral_constant<int, MV>, r, last) for each block starting at row r.
template <typename F>
void ForEachRowBlock16(int rows, F&& f) {
  for (int r = 0; r < rows; r += 64) {
    const int width = std::min(64, rows - r);
    const int mv = (width + 15) / 16;
    const __mmask16 last = TailMask16(width - 16 * (mv - 1));
    switch (mv) {
      case 4: f(std::integral_constant<int, 4>{}, r, last); break;
      case 3: f(std::integral_constant<int, 3>{}, r, last); break;
      case 2: f(std::integral_constant<int, 2>{}, r, last); break;
      default: f(std::integral_constant<int, 1>{}, r, last); break;
    }
  }
}

template <bool kMaskedLoads>
void Product16(const float* a, std::ptrdiff_t lda, const float* bias, int rows, int depth, const float* b,
               std::ptrdiff_t sk, std::ptrdiff_t sc, int cols, float* z, std::ptrdiff_t ldz) {
  ForEachRowBlock16(rows, [&](auto mv, int r, __mmask16 last) {
    const bool masked = kMaskedLoads && last != static_cast<__mmask16>(0xFFFF);
    const float* br = bias != nullptr ? bias + r : nullptr;
    Block16Masked<decltype(mv)::value>(masked, a + r, lda, br, depth, b, sk, sc, cols, z + r, ldz, last);
  });
}

#endif  // __AVX512F__

}  // namespace gridppo::nn::detail
