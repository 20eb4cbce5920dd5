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

void LinearForward(Precision precision, const float* packed, const ConstMatrixRef& x, MatrixRef z, InputForm form) {
  assert(z.cols() == x.cols() && (form == InputForm::kFloats || precision == Precision::kBf16));
  if (form == InputForm::kBf16Pairs) {
    // 2 * pairs stands for `in` (one more than it when `in` is odd): the forward depends on the pairs' count alone.
    DenseForwardBf16Paired(packed, 2 * static_cast<int>(x.rows()), static_cast<int>(z.rows()), x.data(),
                           x.outerStride(), static_cast<int>(x.cols()), z.data(), z.outerStride());
    return;
  }
  if (precision == Precision::kBf16) {
    DenseForwardBf16(packed, static_cast<int>(x.rows()), static_cast<int>(z.rows()), x.data(), x.outerStride(),
                     static_cast<int>(x.cols()), z.data(), z.outerStride());
    return;
  }
  DenseForward(packed, static_cast<int>(x.rows()), static_cast<int>(z.rows()), x.data(), x.outerStride(),
               static_cast<int>(x.cols()), z.data(), z.outerStride());
}

void LinearBackward(Precision precision, const ConstMatrixMap& wt, const ConstMatrixRef& x, const ConstMatrixRef& dz,
                    MatrixMap grad_wt, VectorMap grad_b, MatrixRef* dx, InputForm form) {
  const int in = static_cast<int>(grad_wt.rows()), out = static_cast<int>(dz.rows());
  const int batch = static_cast<int>(x.cols());
  assert(grad_wt.cols() == out);
  if (form == InputForm::kBf16Pairs) {
    assert(precision == Precision::kBf16 && x.rows() == PairedRows(in) && dx == nullptr);
    DenseGradWeightBf16Paired(x.data(), x.outerStride(), in, dz.data(), dz.outerStride(), out, batch, grad_wt.data());
  } else if (precision == Precision::kBf16) {
    assert(x.rows() == in);
    DenseGradWeightBf16(x.data(), x.outerStride(), in, dz.data(), dz.outerStride(), out, batch, grad_wt.data());
    if (dx != nullptr) {
      DenseGradInputBf16(wt.data(), in, out, dz.data(), dz.outerStride(), batch, dx->data(), dx->outerStride());
    }
  } else {
    assert(x.rows() == in);
    DenseGradWeight(x.data(), x.outerStride(), in, dz.data(), dz.outerStride(), out, batch, grad_wt.data());
    if (dx != nullptr) DenseGradInput(wt.data(), in, out, dz.data(), dz.outerStride(), batch, dx->data(), dx->outerStride());
  }
  grad_b.noalias() = dz.rowwise().sum();  // dL/db = sum over samples of dz, in float32 in both precisions
}

}  // namespace gridppo::nn
