// bf16 dense products; see dense_bf16.h for the order every output follows and where the conversions happen.
// Everything below the target pragma is compiled for AVX512_BF16 and runs only where CpuHasBf16() holds; the
// headers come first so that no inline function they define is compiled for that target.
#include "nn/dense_bf16.h"

#include <immintrin.h>

#include <algorithm>
#include <bit>
#include <cstdint>
#include <vector>

#include "nn/dense_panel_avx512.h"  // TailMask16

namespace gridppo::nn {

float RoundToBf16(float f) {
  std::uint32_t bits = std::bit_cast<std::uint32_t>(f);
  bits += 0x7FFFu + ((bits >> 16) & 1u);  // to nearest, ties to even (finite values; NaN is never fed here)
  return std::bit_cast<float>(bits & 0xFFFF0000u);
}

namespace {

// One thread's converted inputs: pair words of the product's two operands.
struct Scratch {
  std::vector<std::uint32_t> a, b;
};
Scratch& ThreadScratch() {
  thread_local Scratch s;
  return s;
}
std::uint32_t* Grow(std::vector<std::uint32_t>& v, std::size_t words) {
  if (v.size() < words) v.resize(words);
  return v.data();
}

}  // namespace

#pragma GCC push_options
#pragma GCC target("avx512f,avx512bw,avx512vl,avx512bf16")

namespace {

inline __m512bh AsBh(__m512i v) { return reinterpret_cast<__m512bh&>(v); }

// A product's input words: read through a type that may alias, because pair words live in float storage
// (ConvertToPairWords), where the learner's gather copies them (std::copy_n of floats, a memmove).
typedef std::uint32_t __attribute__((__may_alias__)) InputWord;

// Columns -> pair words: dst[p + c * ldd] = (bf16 a[2p, c], bf16 a[2p+1, c]) for p < ldd, zero past `rows`.
// A column's floats are contiguous, so converting them in order lays the pairs out directly.
void ConvertColumns(const float* a, std::ptrdiff_t lda, int rows, int cols, std::uint32_t* dst, std::ptrdiff_t ldd) {
  for (int c = 0; c < cols; ++c) {
    const float* src = a + c * lda;
    std::uint32_t* out = dst + c * ldd;
    for (int r = 0; r < 2 * ldd; r += 32) {
      const int left = std::max(0, rows - r);
      const auto lo_mask = detail::TailMask16(left);
      const int left_hi = std::max(0, left - 16);
      const auto hi_mask = detail::TailMask16(left_hi);
      const __m512 lo = _mm512_maskz_loadu_ps(lo_mask, src + r);
      const __m512 hi = _mm512_maskz_loadu_ps(hi_mask, src + r + 16);
      const __m512bh v = _mm512_cvtne2ps_pbh(hi, lo);  // low 16 bf16 from `lo`
      const int words = std::min<std::ptrdiff_t>(16, ldd - r / 2);
      const auto store_mask = detail::TailMask16(words);
      _mm512_mask_storeu_epi32(out + r / 2, store_mask, reinterpret_cast<const __m512i&>(v));
    }
  }
}

// Pairs of columns -> rows of words: dst[p * ldd + r] = (bf16 a[r, 2p], bf16 a[r, 2p+1]) for r < ldd (a multiple
// of 16), zero past `rows`; an odd `cols` pairs its last column with zeros.
void PairColumns(const float* a, std::ptrdiff_t lda, int rows, int cols, std::uint32_t* dst, std::ptrdiff_t ldd) {
  // Interleaves the two converted halves: word i = (element i, element 16 + i).
  alignas(64) static constexpr std::int16_t kInterleave[32] = {0, 16, 1, 17, 2,  18, 3,  19, 4,  20, 5,
                                                                21, 6, 22, 7, 23, 8,  24, 9,  25, 10, 26,
                                                                11, 27, 12, 28, 13, 29, 14, 30, 15, 31};
  const __m512i idx = _mm512_load_si512(kInterleave);
  for (int p = 0; 2 * p < cols; ++p) {
    const float* c0 = a + 2 * p * lda;
    const float* c1 = c0 + lda;
    const bool has_c1 = 2 * p + 1 < cols;
    for (int r = 0; r < ldd; r += 16) {
      const int left = std::max(0, rows - r);
      const auto mask = detail::TailMask16(left);
      const __m512 lo = _mm512_maskz_loadu_ps(mask, c0 + r);
      const __m512 hi = has_c1 ? _mm512_maskz_loadu_ps(mask, c1 + r) : _mm512_setzero_ps();
      const __m512bh v = _mm512_cvtne2ps_pbh(hi, lo);
      _mm512_storeu_si512(dst + p * ldd + r, _mm512_permutexvar_epi16(idx, reinterpret_cast<const __m512i&>(v)));
    }
  }
}

// Pair-word columns -> rows of words over pairs of samples, as PairColumns makes them from the floats:
// dst[p * ldd + r] = (x[r, 2p], x[r, 2p+1]) for r < ldd (a multiple of 16), zero past `rows`; an odd `cols` pairs
// its last column with zeros. Element r of a column is its r-th 16-bit half-word, so the pairs are re-zipped
// without converting anything again.
void PairSampleWords(const float* xw, std::ptrdiff_t ldxw, int rows, int cols, std::uint32_t* dst,
                     std::ptrdiff_t ldd) {
  for (int p = 0; 2 * p < cols; ++p) {
    const auto* c0 = reinterpret_cast<const char*>(xw + 2 * p * ldxw);
    const auto* c1 = c0 + ldxw * static_cast<std::ptrdiff_t>(sizeof(float));
    const bool has_c1 = 2 * p + 1 < cols;
    for (int r = 0; r < ldd; r += 16) {
      const auto mask = detail::TailMask16(std::max(0, rows - r));
      const __m512i lo = _mm512_cvtepu16_epi32(_mm256_maskz_loadu_epi16(mask, c0 + 2 * r));
      const __m512i hi = has_c1 ? _mm512_cvtepu16_epi32(_mm256_maskz_loadu_epi16(mask, c1 + 2 * r))
                                : _mm512_setzero_si512();
      _mm512_storeu_si512(dst + p * ldd + r, _mm512_or_si512(lo, _mm512_slli_epi32(hi, 16)));
    }
  }
}

// A panel: MV output vectors (16 outputs each) x N columns, as dense_forward.cc's Panel, one pair of k per step.
// wp: pair words [npairs][ldw]; the column n's pair p is xp[p * sp + n * sc]. bias may be null (z = the sum).
template <int MV, int N>
inline void Panel(const std::uint32_t* wp, std::ptrdiff_t ldw, const float* bias, int npairs, const InputWord* xp,
                  std::ptrdiff_t sp, std::ptrdiff_t sc, float* z, std::ptrdiff_t ldz, __mmask16 last) {
  __m512 acc[N][MV];
  for (int n = 0; n < N; ++n) {
    for (int v = 0; v < MV; ++v) acc[n][v] = _mm512_setzero_ps();
  }
  for (int p = 0; p < npairs; ++p) {
    __m512bh w[MV];
    for (int v = 0; v < MV; ++v) w[v] = AsBh(_mm512_loadu_si512(wp + p * ldw + 16 * v));
    for (int n = 0; n < N; ++n) {
      const __m512bh xb = AsBh(_mm512_set1_epi32(static_cast<int>(xp[p * sp + n * sc])));
      for (int v = 0; v < MV; ++v) acc[n][v] = _mm512_dpbf16_ps(acc[n][v], w[v], xb);
    }
  }
  for (int n = 0; n < N; ++n) {
    for (int v = 0; v < MV; ++v) {
      const __m512 r = bias != nullptr ? _mm512_add_ps(acc[n][v], _mm512_loadu_ps(bias + 16 * v)) : acc[n][v];
      _mm512_mask_storeu_ps(z + n * ldz + 16 * v, v == MV - 1 ? last : static_cast<__mmask16>(0xFFFF), r);
    }
  }
}

constexpr int kPanelCols = 6;

template <int MV>
void Block(const std::uint32_t* wp, std::ptrdiff_t ldw, const float* bias, int npairs, const InputWord* xp,
           std::ptrdiff_t sp, std::ptrdiff_t sc, int cols, float* z, std::ptrdiff_t ldz, __mmask16 last) {
  int c = 0;
  for (; c + kPanelCols <= cols; c += kPanelCols) {
    Panel<MV, kPanelCols>(wp, ldw, bias, npairs, xp + c * sc, sp, sc, z + c * ldz, ldz, last);
  }
  const InputWord* xc = xp + c * sc;
  float* zc = z + c * ldz;
  switch (cols - c) {
    case 5: Panel<MV, 5>(wp, ldw, bias, npairs, xc, sp, sc, zc, ldz, last); break;
    case 4: Panel<MV, 4>(wp, ldw, bias, npairs, xc, sp, sc, zc, ldz, last); break;
    case 3: Panel<MV, 3>(wp, ldw, bias, npairs, xc, sp, sc, zc, ldz, last); break;
    case 2: Panel<MV, 2>(wp, ldw, bias, npairs, xc, sp, sc, zc, ldz, last); break;
    case 1: Panel<MV, 1>(wp, ldw, bias, npairs, xc, sp, sc, zc, ldz, last); break;
    default: break;
  }
}

// z[o + c * ldz] = (bias[o] +) sum_p dot(wp[p][o], x pair p of column c), o < rows, c < cols.
void Product(const std::uint32_t* wp, std::ptrdiff_t ldw, const float* bias, int npairs, int rows,
             const InputWord* xp, std::ptrdiff_t sp, std::ptrdiff_t sc, int cols, float* z, std::ptrdiff_t ldz) {
  // Output blocks of 64 (4 vectors); the last block has 1-4 vectors, its last one masked to the real outputs.
  for (int o = 0; o < rows; o += 64) {
    const int width = std::min(64, rows - o);
    const int mv = (width + 15) / 16;
    const int tail = width - 16 * (mv - 1);
    const auto last = detail::TailMask16(tail);
    const float* bo = bias != nullptr ? bias + o : nullptr;
    switch (mv) {
      case 4: Block<4>(wp + o, ldw, bo, npairs, xp, sp, sc, cols, z + o, ldz, last); break;
      case 3: Block<3>(wp + o, ldw, bo, npairs, xp, sp, sc, cols, z + o, ldz, last); break;
      case 2: Block<2>(wp + o, ldw, bo, npairs, xp, sp, sc, cols, z + o, ldz, last); break;
      default: Block<1>(wp + o, ldw, bo, npairs, xp, sp, sc, cols, z + o, ldz, last); break;
    }
  }
}

}  // namespace

void PackDenseBf16(const float* w, const float* b, int in, int out, float* packed) {
  // W's rows [out, in] converted to pair words (row o is W^T's column o, contiguous) make a row-major [out, npairs]
  // matrix of words. PackDense moves 32-bit elements without arithmetic, so packing that matrix as if it held
  // float32 weights lays out the bf16 block: its rows of words over PaddedWidth(out), then b at row npairs.
  const int npairs = PairedRows(in);
  thread_local std::vector<float> words;  // float storage, because PackDense reads it as floats
  const auto size = static_cast<std::size_t>(out) * static_cast<std::size_t>(npairs);
  if (words.size() < size) words.resize(size);
  ConvertToPairWords(w, in, in, out, words.data(), npairs);
  PackDense(words.data(), b, npairs, out, packed);
}

void ConvertToPairWords(const float* x, std::ptrdiff_t ldx, int rows, int cols, float* words, std::ptrdiff_t ldw) {
  ConvertColumns(x, ldx, rows, cols, reinterpret_cast<std::uint32_t*>(words), ldw);
}

void DenseForwardBf16Paired(const float* packed, int in, int out, const float* xw, std::ptrdiff_t ldxw, int batch,
                            float* z, std::ptrdiff_t ldz) {
  const int ldw = PaddedWidth(out);
  const int npairs = PairedRows(in);
  Product(reinterpret_cast<const std::uint32_t*>(packed), ldw, packed + npairs * ldw, npairs, out,
          reinterpret_cast<const InputWord*>(xw), 1, ldxw, batch, z, ldz);
}

void DenseForwardBf16(const float* packed, int in, int out, const float* x, std::ptrdiff_t ldx, int batch, float* z,
                      std::ptrdiff_t ldz) {
  const int npairs = PairedRows(in);
  std::uint32_t* xp = Grow(ThreadScratch().a, static_cast<std::size_t>(npairs) * static_cast<std::size_t>(batch));
  ConvertColumns(x, ldx, in, batch, xp, npairs);
  DenseForwardBf16Paired(packed, in, out, reinterpret_cast<const float*>(xp), npairs, batch, z, ldz);
}

namespace {

// dL/dW^T [in x out]: output rows k, columns o, summed over pairs of samples. x plays the packed weight (pairs of
// samples, k contiguous: `pair_x` fills them), dz the input (pairs of samples for each o, o contiguous).
template <typename PairX>
void GradWeight(PairX&& pair_x, int in, const float* dz, std::ptrdiff_t lddz, int out, int batch, float* grad_wt) {
  const int ldx_pairs = PaddedWidth(in), ldz_pairs = PaddedWidth(out);
  const int npairs = (batch + 1) / 2;
  Scratch& s = ThreadScratch();
  std::uint32_t* xw = Grow(s.a, static_cast<std::size_t>(npairs) * static_cast<std::size_t>(ldx_pairs));
  std::uint32_t* zw = Grow(s.b, static_cast<std::size_t>(npairs) * static_cast<std::size_t>(ldz_pairs));
  pair_x(xw, ldx_pairs);
  PairColumns(dz, lddz, out, batch, zw, ldz_pairs);
  Product(xw, ldx_pairs, nullptr, npairs, in, zw, ldz_pairs, 1, out, grad_wt, in);
}

}  // namespace

void DenseGradWeightBf16(const float* x, std::ptrdiff_t ldx, int in, const float* dz, std::ptrdiff_t lddz, int out,
                         int batch, float* grad_wt) {
  GradWeight([&](std::uint32_t* xw, int ld) { PairColumns(x, ldx, in, batch, xw, ld); }, in, dz, lddz, out, batch,
             grad_wt);
}

void DenseGradWeightBf16Paired(const float* xw, std::ptrdiff_t ldxw, int in, const float* dz, std::ptrdiff_t lddz,
                               int out, int batch, float* grad_wt) {
  GradWeight([&](std::uint32_t* dst, int ld) { PairSampleWords(xw, ldxw, in, batch, dst, ld); }, in, dz, lddz, out,
             batch, grad_wt);
}

void DenseGradInputBf16(const float* w, int in, int out, const float* dz, std::ptrdiff_t lddz, int batch, float* dx,
                        std::ptrdiff_t lddx) {
  // W row-major [out, in] is W^T column-major [in x out]: pairing its columns (pairs of outputs o, k contiguous)
  // gives W^T in the packed layout, with the outputs of this product (k) side by side.
  const int ldw = PaddedWidth(in);
  const int npairs = (out + 1) / 2;
  Scratch& s = ThreadScratch();
  std::uint32_t* wp = Grow(s.a, static_cast<std::size_t>(npairs) * static_cast<std::size_t>(ldw));
  std::uint32_t* zp = Grow(s.b, static_cast<std::size_t>(npairs) * static_cast<std::size_t>(batch));
  PairColumns(w, in, in, out, wp, ldw);
  ConvertColumns(dz, lddz, out, batch, zp, npairs);
  Product(wp, ldw, nullptr, npairs, in, zp, 1, npairs, batch, dx, lddx);
}

#pragma GCC pop_options

}  // namespace gridppo::nn
