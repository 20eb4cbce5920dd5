// Float32 backward products of a dense layer; see dense_backward.h for the order and where each path runs.
#include "nn/dense_backward.h"

#include <algorithm>
#include <cmath>

#include "nn/dense_panel_avx2.h"
#include "nn/dense_panel_avx512.h"
#include "nn/types.h"

namespace gridppo::nn {

float DenseBackwardReference(const float* a, std::ptrdiff_t stride_a, const float* b, std::ptrdiff_t stride_b,
                             int n) {
  float s = 0.0f;
  for (int k = 0; k < n; ++k) s = std::fma(a[k * stride_a], b[k * stride_b], s);
  return s;
}

#if defined(__AVX512F__) || (defined(__AVX2__) && defined(__FMA__))

// The panels' product: 16 rows per vector with AVX-512, 8 with AVX2; the same bits either way.
template <bool kMaskedLoads>
inline void Product(const float* a, std::ptrdiff_t lda, int rows, int depth, const float* b, std::ptrdiff_t sk,
                    std::ptrdiff_t sc, int cols, float* z, std::ptrdiff_t ldz) {
#if defined(__AVX512F__)
  detail::Product16<kMaskedLoads>(a, lda, nullptr, rows, depth, b, sk, sc, cols, z, ldz);
#else
  detail::Product8<kMaskedLoads>(a, lda, nullptr, rows, depth, b, sk, sc, cols, z, ldz);
#endif
}

void DenseGradWeight(const float* x, std::ptrdiff_t ldx, int in, const float* dz, std::ptrdiff_t lddz, int out,
                     int batch, float* grad_wt) {
  detail::CheckColumns(x, batch, static_cast<std::size_t>(in), ldx);
  detail::CheckColumns(dz, batch, static_cast<std::size_t>(out), lddz);
  detail::CheckColumns(grad_wt, out, static_cast<std::size_t>(in), in);
  // Rows i (x's columns as the vectors, one per sample), depth b, columns o (dz's rows, one broadcast per sample).
  Product<true>(x, ldx, in, batch, dz, lddz, 1, out, grad_wt, in);
}

void DenseGradInput(const float* w, int in, int out, const float* dz, std::ptrdiff_t lddz, int batch, float* dx,
                    std::ptrdiff_t lddx) {
  detail::CheckColumns(w, out, static_cast<std::size_t>(in), in);
  detail::CheckColumns(dz, batch, static_cast<std::size_t>(out), lddz);
  detail::CheckColumns(dx, batch, static_cast<std::size_t>(in), lddx);
  // Rows i (W^T's columns as the vectors, one per output o), depth o, columns b (dz's columns).
  Product<true>(w, in, in, out, dz, 1, lddz, batch, dx, lddx);
}

#else

void DenseGradWeight(const float* x, std::ptrdiff_t ldx, int in, const float* dz, std::ptrdiff_t lddz, int out,
                     int batch, float* grad_wt) {
  using Stride = Eigen::OuterStride<>;
  const Eigen::Map<const Matrix, 0, Stride> xm(x, in, batch, Stride(ldx));
  const Eigen::Map<const Matrix, 0, Stride> dzm(dz, out, batch, Stride(lddz));
  MatrixMap g(grad_wt, in, out);
  if (batch == 0) g.setZero();
  for (std::ptrdiff_t c0 = 0; c0 < batch; c0 += kBatchChunk) {
    const std::ptrdiff_t n = std::min<std::ptrdiff_t>(kBatchChunk, batch - c0);
    if (c0 == 0) {
      g.noalias() = xm.leftCols(n) * dzm.leftCols(n).transpose();
    } else {
      g.noalias() += xm.middleCols(c0, n) * dzm.middleCols(c0, n).transpose();
    }
  }
}

void DenseGradInput(const float* w, int in, int out, const float* dz, std::ptrdiff_t lddz, int batch, float* dx,
                    std::ptrdiff_t lddx) {
  using Stride = Eigen::OuterStride<>;
  const ConstMatrixMap wt(w, in, out);
  const Eigen::Map<const Matrix, 0, Stride> dzm(dz, out, batch, Stride(lddz));
  Eigen::Map<Matrix, 0, Stride> dxm(dx, in, batch, Stride(lddx));
  for (std::ptrdiff_t c0 = 0; c0 < batch; c0 += kBatchChunk) {
    const std::ptrdiff_t n = std::min<std::ptrdiff_t>(kBatchChunk, batch - c0);
    dxm.middleCols(c0, n).noalias() = wt * dzm.middleCols(c0, n);
  }
}

#endif

}  // namespace gridppo::nn
