// One fully connected layer; see linear.h for the storage convention.
#include "nn/linear.h"

#include <cassert>

#include "nn/dense_backward.h"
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
  const int in = static_cast<int>(x.rows()), out = static_cast<int>(dz.rows()), batch = static_cast<int>(x.cols());
  assert(grad_wt.rows() == in && grad_wt.cols() == out);
  if (precision == Precision::kBf16) {
    DenseGradWeightBf16(x.data(), x.outerStride(), in, dz.data(), dz.outerStride(), out, batch, grad_wt.data());
    if (dx != nullptr) {
      DenseGradInputBf16(wt.data(), in, out, dz.data(), dz.outerStride(), batch, dx->data(), dx->outerStride());
    }
  } else {
    DenseGradWeight(x.data(), x.outerStride(), in, dz.data(), dz.outerStride(), out, batch, grad_wt.data());
    if (dx != nullptr) DenseGradInput(wt.data(), in, out, dz.data(), dz.outerStride(), batch, dx->data(), dx->outerStride());
  }
  grad_b.noalias() = dz.rowwise().sum();  // dL/db = sum over samples of dz, in float32 in both precisions
}

}  // namespace gridppo::nn
