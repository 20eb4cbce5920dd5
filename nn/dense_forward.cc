// Fixed-order dense forward; see dense_forward.h for the order every output follows.
// Only explicit FMAs and adds appear below; there is no a * b + c for the compiler to contract differently in
// different paths.
#include "nn/dense_forward.h"

#include <cmath>

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace gridppo::nn {

float DenseForwardReference(const float* w_row, float b, int in, const float* x_col) {
  float s[16] = {};
  for (int k0 = 0; k0 < in; k0 += 16) {
    for (int l = 0; l < 16; ++l) {
      const int k = k0 + l;
      const float w = k < in ? w_row[k] : 0.0f;
      const float x = k < in ? x_col[k] : 0.0f;
      s[l] = std::fma(w, x, s[l]);
    }
  }
  for (int half = 8; half >= 1; half /= 2) {
    for (int l = 0; l < half; ++l) s[l] = s[l] + s[l + half];
  }
  return s[0] + b;
}

#if defined(__AVX512F__)
namespace {

// Reduce16 returns lane L = the halving-tree sum of accumulator kSlot[L] (a permutation that is its own inverse),
// so a tile stores the sum for its output number L in acc[kSlot[L]].
constexpr int kSlot[16] = {0, 2, 1, 3, 8, 10, 9, 11, 4, 6, 5, 7, 12, 14, 13, 15};

// 16 accumulators -> one vector of 16 sums; each step adds lane l and lane l + half of every accumulator, the same
// additions as ReduceOne, just for 16 accumulators at once (30 shuffles + 15 adds instead of 16 x 8 ops).
inline __m512 Reduce16(const __m512* a) {
  __m512 b[8], c[4], d[2];
  for (int i = 0; i < 8; ++i) {  // l + (l + 8): 256-bit halves of a[i] and a[i + 8] side by side
    b[i] = _mm512_add_ps(_mm512_shuffle_f32x4(a[i], a[i + 8], 0x44), _mm512_shuffle_f32x4(a[i], a[i + 8], 0xEE));
  }
  for (int i = 0; i < 4; ++i) {  // l + (l + 4): 128-bit blocks
    c[i] = _mm512_add_ps(_mm512_shuffle_f32x4(b[i], b[i + 4], 0x88), _mm512_shuffle_f32x4(b[i], b[i + 4], 0xDD));
  }
  for (int i = 0; i < 2; ++i) {  // l + (l + 2) inside each block
    d[i] = _mm512_add_ps(_mm512_shuffle_ps(c[i], c[i + 2], 0x44), _mm512_shuffle_ps(c[i], c[i + 2], 0xEE));
  }
  return _mm512_add_ps(_mm512_shuffle_ps(d[0], d[1], 0x88), _mm512_shuffle_ps(d[0], d[1], 0xDD));  // l + (l + 1)
}

inline float ReduceOne(__m512 v) {
  const __m256 h = _mm256_add_ps(_mm512_castps512_ps256(v),
                                 _mm256_castpd_ps(_mm512_extractf64x4_pd(_mm512_castps_pd(v), 1)));
  const __m128 q = _mm_add_ps(_mm256_castps256_ps128(h), _mm256_extractf128_ps(h, 1));
  const __m128 p = _mm_add_ps(q, _mm_movehl_ps(q, q));
  return _mm_cvtss_f32(_mm_add_ss(p, _mm_shuffle_ps(p, p, 1)));
}

struct Chunks {
  int full;          // number of whole 16-wide chunks
  __mmask16 tail;    // lanes of the last partial chunk (0 if none)
};

// One output.
inline float DotOne(const float* w, float b, const float* x, Chunks ch) {
  __m512 acc = _mm512_setzero_ps();
  for (int j = 0; j < ch.full; ++j) acc = _mm512_fmadd_ps(_mm512_loadu_ps(w + 16 * j), _mm512_loadu_ps(x + 16 * j), acc);
  if (ch.tail) {
    const int k = 16 * ch.full;
    acc = _mm512_fmadd_ps(_mm512_maskz_loadu_ps(ch.tail, w + k), _mm512_maskz_loadu_ps(ch.tail, x + k), acc);
  }
  return ReduceOne(acc) + b;
}

// Rows o..o+3 x columns c..c+3; output (row r, column q) is tile number 4 q + r.
inline void Tile4x4(const float* w, const float* b, int in, const float* x, std::ptrdiff_t ldx, float* z,
                    std::ptrdiff_t ldz, Chunks ch) {
  __m512 acc[16];
  for (auto& a : acc) a = _mm512_setzero_ps();
  const float* wr[4] = {w, w + in, w + 2 * in, w + 3 * in};
  const float* xc[4] = {x, x + ldx, x + 2 * ldx, x + 3 * ldx};
  auto step = [&](__m512 (&wv)[4], __m512 (&xv)[4]) {
    for (int q = 0; q < 4; ++q) {
      for (int r = 0; r < 4; ++r) acc[kSlot[4 * q + r]] = _mm512_fmadd_ps(wv[r], xv[q], acc[kSlot[4 * q + r]]);
    }
  };
  for (int j = 0; j < ch.full; ++j) {
    __m512 wv[4], xv[4];
    for (int r = 0; r < 4; ++r) wv[r] = _mm512_loadu_ps(wr[r] + 16 * j);
    for (int q = 0; q < 4; ++q) xv[q] = _mm512_loadu_ps(xc[q] + 16 * j);
    step(wv, xv);
  }
  if (ch.tail) {
    const int k = 16 * ch.full;
    __m512 wv[4], xv[4];
    for (int r = 0; r < 4; ++r) wv[r] = _mm512_maskz_loadu_ps(ch.tail, wr[r] + k);
    for (int q = 0; q < 4; ++q) xv[q] = _mm512_maskz_loadu_ps(ch.tail, xc[q] + k);
    step(wv, xv);
  }
  const __m512 s = _mm512_add_ps(Reduce16(acc), _mm512_broadcast_f32x4(_mm_loadu_ps(b)));
  _mm_storeu_ps(z, _mm512_castps512_ps128(s));
  _mm_storeu_ps(z + ldz, _mm512_extractf32x4_ps(s, 1));
  _mm_storeu_ps(z + 2 * ldz, _mm512_extractf32x4_ps(s, 2));
  _mm_storeu_ps(z + 3 * ldz, _mm512_extractf32x4_ps(s, 3));
}

// Rows o..o+15 of one column; output row r is tile number r.
inline void Tile16x1(const float* w, const float* b, int in, const float* x, float* z, Chunks ch) {
  __m512 acc[16];
  for (auto& a : acc) a = _mm512_setzero_ps();
  for (int j = 0; j < ch.full; ++j) {
    const __m512 xv = _mm512_loadu_ps(x + 16 * j);
    for (int r = 0; r < 16; ++r) {
      acc[kSlot[r]] = _mm512_fmadd_ps(_mm512_loadu_ps(w + r * in + 16 * j), xv, acc[kSlot[r]]);
    }
  }
  if (ch.tail) {
    const int k = 16 * ch.full;
    const __m512 xv = _mm512_maskz_loadu_ps(ch.tail, x + k);
    for (int r = 0; r < 16; ++r) {
      acc[kSlot[r]] = _mm512_fmadd_ps(_mm512_maskz_loadu_ps(ch.tail, w + r * in + k), xv, acc[kSlot[r]]);
    }
  }
  _mm512_storeu_ps(z, _mm512_add_ps(Reduce16(acc), _mm512_loadu_ps(b)));
}

}  // namespace

void DenseForward(const float* w, const float* b, int in, int out, const float* x, std::ptrdiff_t ldx, int batch,
                  float* z, std::ptrdiff_t ldz) {
  const Chunks ch{in / 16, static_cast<__mmask16>((1u << (in % 16)) - 1u)};
  int c = 0;
  // Work split: 4-column panels (each W row is reused by 4 columns, each x column by 4 rows), rows in fours.
  for (; c + 4 <= batch; c += 4) {
    const float* xc = x + c * ldx;
    float* zc = z + c * ldz;
    int o = 0;
    for (; o + 4 <= out; o += 4) Tile4x4(w + o * in, b + o, in, xc, ldx, zc + o, ldz, ch);
    for (; o < out; ++o) {
      for (int q = 0; q < 4; ++q) zc[q * ldz + o] = DotOne(w + o * in, b[o], xc + q * ldx, ch);
    }
  }
  // Leftover columns (all of batch 1): 16 rows at a time.
  for (; c < batch; ++c) {
    const float* xc = x + c * ldx;
    float* zc = z + c * ldz;
    int o = 0;
    for (; o + 16 <= out; o += 16) Tile16x1(w + o * in, b + o, in, xc, zc + o, ch);
    for (; o < out; ++o) zc[o] = DotOne(w + o * in, b[o], xc, ch);
  }
}

#else  // Portable path: the same order, element by element.

void DenseForward(const float* w, const float* b, int in, int out, const float* x, std::ptrdiff_t ldx, int batch,
                  float* z, std::ptrdiff_t ldz) {
  for (int c = 0; c < batch; ++c) {
    for (int o = 0; o < out; ++o) z[c * ldz + o] = DenseForwardReference(w + o * in, b[o], in, x + c * ldx);
  }
}

#endif

}  // namespace gridppo::nn
