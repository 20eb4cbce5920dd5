// One fully connected layer; see linear.h for the storage convention.
#include "nn/linear.h"

#include <algorithm>
#include <cassert>

#include "nn/dense_bf16.h"
#include "nn/dense_forward.h"

namespace gridppo::nn {

std::size_t PackedLinearSize(Precision precision, int in, int out) {
  return precision == Precision::kBf16 ? PackedDenseBf16Size(in, out) : PackedDenseSize(in, out);
}

void PackLinear(Precision precision, const float* w, const float* b, int in, int out, float* packed) {
  if (precision == Precision::kBf16) {
    PackDenseBf16(w, b, in, out, packed);
  } else {
    PackDense(w, b, in, out, packed);
  }
}

void LinearForward(Precision precision, const float* packed, const ConstMatrixRef& x, MatrixRef z) {
  assert(z.cols() == x.cols());
  if (precision == Precision::kBf16) {
    DenseForwardBf16(packed, static_cast<int>(x.rows()), static_cast<int>(z.rows()), x.data(), x.outerStride(),
                     static_cast<int>(x.cols()), z.data(), z.outerStride());
    return;
  }
  DenseForward(packed, static_cast<int>(x.rows()), static_cast<int>(z.rows()), x.data(), x.outerStride(),
               static_cast<int>(x.cols()), z.data(), z.outerStride());
}

void LinearBackward(Precision precision, const ConstMatrixMap& wt, const ConstMatrixRef& x, const ConstMatrixRef& dz,
                    MatrixMap grad_wt, VectorMap grad_b, MatrixRef* dx) {
  const Eigen::Index batch = x.cols();
  if (precision == Precision::kBf16) {
    const int in = static_cast<int>(x.rows()), out = static_cast<int>(dz.rows()), b = static_cast<int>(batch);
    assert(grad_wt.rows() == in && grad_wt.cols() == out);
    DenseGradWeightBf16(x.data(), x.outerStride(), in, dz.data(), dz.outerStride(), out, b, grad_wt.data());
    if (dx != nullptr) {
      DenseGradInputBf16(wt.data(), in, out, dz.data(), dz.outerStride(), b, dx->data(), dx->outerStride());
    }
    grad_b.noalias() = dz.rowwise().sum();
    return;
  }
  for (Eigen::Index c0 = 0; c0 < batch; c0 += kBatchChunk) {
    const Eigen::Index n = std::min(kBatchChunk, batch - c0);
    if (c0 == 0) {
      grad_wt.noalias() = x.leftCols(n) * dz.leftCols(n).transpose();  // dL/dW^T = x dz^T
    } else {
      grad_wt.noalias() += x.middleCols(c0, n) * dz.middleCols(c0, n).transpose();
    }
    if (dx != nullptr) dx->middleCols(c0, n).noalias() = wt * dz.middleCols(c0, n);  // dL/dx = W^T dz
  }
  if (batch == 0) grad_wt.setZero();
  grad_b.noalias() = dz.rowwise().sum();  // dL/db = sum over samples of dz
}

}  // namespace gridppo::nn
