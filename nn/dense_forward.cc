// Fixed-order dense forward; see dense_forward.h for the order every output follows.
// Only explicit FMAs and adds appear in the products (dense_panel_avx2.h, dense_panel_avx512.h) and in the portable
// loop below; there is no a * b + c for the compiler to contract differently in different paths.
#include "nn/dense_forward.h"

#include <algorithm>
#include <cmath>

#if defined(__AVX512F__) || defined(__AVX2__)
#include <immintrin.h>
#endif

#include "nn/dense_panel_avx2.h"
#include "nn/dense_panel_avx512.h"

namespace gridppo::nn {

namespace {
// The bytes the panels touch: the packed W^T and b, `in` floats of each x column, `out` floats of each z column.
inline void CheckRegions(const float* packed, int in, int out, const float* x, std::ptrdiff_t ldx, int batch,
                         const float* z, std::ptrdiff_t ldz) {
  detail::CheckColumns(packed, 1, PackedDenseSize(in, out), 0);
  detail::CheckColumns(x, batch, static_cast<std::size_t>(in), ldx);
  detail::CheckColumns(z, batch, static_cast<std::size_t>(out), ldz);
}
}  // namespace

float DenseForwardReference(const float* w_row, float b, int in, const float* x_col) {
  float s = 0.0f;
  for (int k = 0; k < in; ++k) s = std::fma(w_row[k], x_col[k], s);
  return s + b;
}

#if defined(__AVX512F__)
namespace {

// src: nr <= 16 rows of nc <= 16 floats (row stride ls) -> dst: 16 rows of 16 floats (row stride ld), the
// transpose, zero past row nc and past column nr. Unpack within 128-bit lanes, then two rounds of 128-bit block shuffles.
inline void Transpose16(const float* src, std::ptrdiff_t ls, int nr, int nc, float* dst, std::ptrdiff_t ld) {
  const auto cols = static_cast<__mmask16>((1u << nc) - 1u);
  __m512 r[16], t[16];
  for (int i = 0; i < 16; ++i) r[i] = i < nr ? _mm512_maskz_loadu_ps(cols, src + i * ls) : _mm512_setzero_ps();
  for (int i = 0; i < 8; ++i) {
    t[2 * i] = _mm512_unpacklo_ps(r[2 * i], r[2 * i + 1]);
    t[2 * i + 1] = _mm512_unpackhi_ps(r[2 * i], r[2 * i + 1]);
  }
  auto pd = [](__m512 v) { return _mm512_castps_pd(v); };
  for (int i = 0; i < 4; ++i) {
    r[4 * i + 0] = _mm512_castpd_ps(_mm512_unpacklo_pd(pd(t[4 * i + 0]), pd(t[4 * i + 2])));
    r[4 * i + 1] = _mm512_castpd_ps(_mm512_unpackhi_pd(pd(t[4 * i + 0]), pd(t[4 * i + 2])));
    r[4 * i + 2] = _mm512_castpd_ps(_mm512_unpacklo_pd(pd(t[4 * i + 1]), pd(t[4 * i + 3])));
    r[4 * i + 3] = _mm512_castpd_ps(_mm512_unpackhi_pd(pd(t[4 * i + 1]), pd(t[4 * i + 3])));
  }
  for (int i = 0; i < 4; ++i) {
    t[i + 0] = _mm512_shuffle_f32x4(r[i], r[i + 4], 0x88);
    t[i + 4] = _mm512_shuffle_f32x4(r[i], r[i + 4], 0xDD);
    t[i + 8] = _mm512_shuffle_f32x4(r[i + 8], r[i + 12], 0x88);
    t[i + 12] = _mm512_shuffle_f32x4(r[i + 8], r[i + 12], 0xDD);
  }
  for (int i = 0; i < 8; ++i) {
    _mm512_storeu_ps(dst + i * ld, _mm512_shuffle_f32x4(t[i], t[i + 8], 0x88));
    _mm512_storeu_ps(dst + (i + 8) * ld, _mm512_shuffle_f32x4(t[i], t[i + 8], 0xDD));
  }
}

// One column (the rollout's batch of one env): each output's chain over the inputs that are not +-0 only, and the
// rows of W^T whose input is zero are never loaded. With finite weights a skipped term would add w * (+-0) = +-0 to
// a chain that is not -0, which leaves it as it is (nn/input_rows.h gives the argument, and its one corner of
// underflowed products: a sign of zero), so every bit is Product16's. An infinite or NaN weight facing a zero input
// would make the full chain NaN and not this one; the learner stops on non-finite parameters before they are used.
// The study's obs hold a third of their inputs at zero (the state channel), and the first layer is two thirds of a
// batch-one pass; one column is bound by the loads of W^T and its FMA chain's latency, which both shrink with the
// inputs skipped.
constexpr int kSkipDepth = 512;  // inputs per list; deeper layers take the panels (the lists live on the stack)

// Whether some input among x[0..in) is +-0: a compare per 16 inputs, so the layers without zeros (the study's
// hidden layers) pay little before they take the panel.
inline bool AnyZeroInput(const float* x, int in) {
  for (int k = 0; k < in; k += 16) {
    const __mmask16 valid = detail::TailMask16(in - k);
    if (_mm512_mask_cmp_ps_mask(valid, _mm512_maskz_loadu_ps(valid, x + k), _mm512_setzero_ps(), _CMP_EQ_OQ) != 0) {
      return true;
    }
  }
  return false;
}

// The inputs among x[0..in) that are not +-0 (NaN included): their indices and values, ascending; returns how many.
// index and value have room for in + 15 entries.
inline int LiveInputs(const float* x, int in, int* index, float* value) {
  int n = 0;
  const __m512i lane = _mm512_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 13, 14, 15);
  for (int k = 0; k < in; k += 16) {
    const __mmask16 valid = detail::TailMask16(in - k);
    const __m512 xs = _mm512_maskz_loadu_ps(valid, x + k);
    const __mmask16 live = _mm512_mask_cmp_ps_mask(valid, xs, _mm512_setzero_ps(), _CMP_NEQ_UQ);
    // Compressed in a register and stored whole (the lists have room for the overhang): a compress straight to
    // memory is many times slower on Intel cores.
    _mm512_storeu_si512(index + n, _mm512_maskz_compress_epi32(live, _mm512_add_epi32(lane, _mm512_set1_epi32(k))));
    _mm512_storeu_ps(value + n, _mm512_maskz_compress_ps(live, xs));
    n += __builtin_popcount(live);
  }
  return n;
}

template <int MV>
void OneColumnBlock(const float* w, std::ptrdiff_t ldw, const float* bias, const int* index, const float* value,
                    int n, float* z, __mmask16 last) {
  __m512 acc[MV];
  for (int v = 0; v < MV; ++v) acc[v] = _mm512_setzero_ps();
  for (int i = 0; i < n; ++i) {
    const float* row = w + static_cast<std::ptrdiff_t>(index[i]) * ldw;
    const __m512 xb = _mm512_set1_ps(value[i]);
    for (int v = 0; v < MV; ++v) acc[v] = _mm512_fmadd_ps(_mm512_loadu_ps(row + 16 * v), xb, acc[v]);
  }
  for (int v = 0; v < MV; ++v) {
    const __m512 r = _mm512_add_ps(acc[v], _mm512_loadu_ps(bias + 16 * v));
    _mm512_mask_storeu_ps(z + 16 * v, v == MV - 1 ? last : static_cast<__mmask16>(0xFFFF), r);
  }
}

// DenseForward of one column with in <= kSkipDepth, where some input is zero; false (nothing written) where none
// is: the panel's plain run over every input is then faster than the list.
bool OneColumnSkippingZeros(const float* packed, std::ptrdiff_t ldw, int in, int out, const float* x, float* z) {
  if (!AnyZeroInput(x, in)) return false;
  alignas(64) int index[kSkipDepth + 16];
  alignas(64) float value[kSkipDepth + 16];
  const int n = LiveInputs(x, in, index, value);
  const float* bias = packed + in * ldw;
  detail::ForEachRowBlock16(out, [&](auto mv, int r, __mmask16 last) {
    OneColumnBlock<decltype(mv)::value>(packed + r, ldw, bias + r, index, value, n, z + r, last);
  });
  return true;
}

}  // namespace

void PackDense(const float* w, const float* b, int in, int out, float* packed) {
  const int ldw = PaddedWidth(out);
  // 16 x 16 tiles of W [out, in] -> W^T [in][ldw]; tiles past `out` rows come out zero. The last k tile may be
  // partial: its rows past `in` would land in the bias row, so it goes through a scratch tile.
  for (int o = 0; o < ldw; o += 16) {
    const int nr = std::max(0, std::min(16, out - o));
    int k = 0;
    for (; k + 16 <= in; k += 16) Transpose16(w + o * in + k, in, nr, 16, packed + k * ldw + o, ldw);
    if (k < in) {
      alignas(64) float tile[16 * 16];
      Transpose16(w + o * in + k, in, nr, in - k, tile, 16);
      for (int r = 0; r < in - k; ++r) std::copy(tile + 16 * r, tile + 16 * r + 16, packed + (k + r) * ldw + o);
    }
  }
  float* bp = packed + static_cast<std::ptrdiff_t>(in) * ldw;
  std::copy(b, b + out, bp);
  std::fill(bp + out, bp + ldw, 0.0f);
}

void DenseForward(const float* packed, int in, int out, const float* x, std::ptrdiff_t ldx, int batch, float* z,
                  std::ptrdiff_t ldz) {
  CheckRegions(packed, in, out, x, ldx, batch, z, ldz);
  // The packed rows are padded to whole 16-float blocks, so the panels read them without masks.
  const std::ptrdiff_t ldw = PaddedWidth(out);
  if (batch == 1 && in <= kSkipDepth && OneColumnSkippingZeros(packed, ldw, in, out, x, z)) return;
  detail::Product16<false>(packed, ldw, packed + in * ldw, out, in, x, 1, ldx, batch, z, ldz);
}

#else  // Without AVX-512: the packing by 8 x 8 tiles where AVX2 has them; the products follow below.

void PackDense(const float* w, const float* b, int in, int out, float* packed) {
  const int ldw = PaddedWidth(out);
  int o = 0;
#if defined(__AVX2__)
  // 8 x 8 tiles by the usual unpack / shuffle / permute2f128 transpose: the pack runs once per minibatch and layer,
  // and element by element it cost a fifth of the forward it serves.
  for (; o + 8 <= out; o += 8) {
    int k = 0;
    for (; k + 8 <= in; k += 8) {
      __m256 r[8], t[8];
      for (int i = 0; i < 8; ++i) r[i] = _mm256_loadu_ps(w + (o + i) * in + k);
      for (int i = 0; i < 4; ++i) {
        t[2 * i] = _mm256_unpacklo_ps(r[2 * i], r[2 * i + 1]);
        t[2 * i + 1] = _mm256_unpackhi_ps(r[2 * i], r[2 * i + 1]);
      }
      for (int i = 0; i < 2; ++i) {
        r[4 * i + 0] = _mm256_shuffle_ps(t[4 * i + 0], t[4 * i + 2], 0x44);
        r[4 * i + 1] = _mm256_shuffle_ps(t[4 * i + 0], t[4 * i + 2], 0xEE);
        r[4 * i + 2] = _mm256_shuffle_ps(t[4 * i + 1], t[4 * i + 3], 0x44);
        r[4 * i + 3] = _mm256_shuffle_ps(t[4 * i + 1], t[4 * i + 3], 0xEE);
      }
      for (int i = 0; i < 4; ++i) {
        _mm256_storeu_ps(packed + (k + i) * ldw + o, _mm256_permute2f128_ps(r[i], r[i + 4], 0x20));
        _mm256_storeu_ps(packed + (k + i + 4) * ldw + o, _mm256_permute2f128_ps(r[i], r[i + 4], 0x31));
      }
    }
    for (; k < in; ++k) {
      for (int i = 0; i < 8; ++i) packed[k * ldw + o + i] = w[(o + i) * in + k];
    }
    for (int i = 0; i < 8; ++i) packed[in * ldw + o + i] = b[o + i];
  }
#endif
  for (; o < ldw; ++o) {
    for (int k = 0; k < in; ++k) packed[k * ldw + o] = o < out ? w[o * in + k] : 0.0f;
    packed[in * ldw + o] = o < out ? b[o] : 0.0f;
  }
}

#if defined(__AVX2__) && defined(__FMA__)

void DenseForward(const float* packed, int in, int out, const float* x, std::ptrdiff_t ldx, int batch, float* z,
                  std::ptrdiff_t ldz) {
  CheckRegions(packed, in, out, x, ldx, batch, z, ldz);
  // The packed rows are padded to whole 16-float blocks, so the panels read them without masks.
  const std::ptrdiff_t ldw = PaddedWidth(out);
  detail::Product8<false>(packed, ldw, packed + in * ldw, out, in, x, 1, ldx, batch, z, ldz);
}

#else  // Portable: the same order per output, 16 outputs side by side so that the compiler can vectorize them.

void DenseForward(const float* packed, int in, int out, const float* x, std::ptrdiff_t ldx, int batch, float* z,
                  std::ptrdiff_t ldz) {
  CheckRegions(packed, in, out, x, ldx, batch, z, ldz);
  const std::ptrdiff_t ldw = PaddedWidth(out);
  for (int c = 0; c < batch; ++c) {
    const float* xc = x + c * ldx;
    for (int o = 0; o < out; o += 16) {
      float s[16] = {};
      for (int k = 0; k < in; ++k) {
        for (int j = 0; j < 16; ++j) s[j] = std::fma(packed[k * ldw + o + j], xc[k], s[j]);
      }
      for (int j = 0; j < 16 && o + j < out; ++j) z[c * ldz + o + j] = s[j] + packed[in * ldw + o + j];
    }
  }
}

#endif
#endif

}  // namespace gridppo::nn
