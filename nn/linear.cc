// One fully connected layer; see linear.h for the storage convention.
#include "nn/linear.h"

#include <algorithm>
#include <cassert>

#include "nn/dense_forward.h"

namespace gridppo::nn {

void LinearForward(const float* packed, const ConstMatrixRef& x, MatrixRef z) {
  assert(z.cols() == x.cols());
  DenseForward(packed, static_cast<int>(x.rows()), static_cast<int>(z.rows()), x.data(), x.outerStride(),
               static_cast<int>(x.cols()), z.data(), z.outerStride());
}

void LinearBackward(const ConstMatrixMap& wt, const ConstMatrixRef& x, const ConstMatrixRef& dz, MatrixMap grad_wt,
                    VectorMap grad_b, MatrixRef* dx) {
  const Eigen::Index batch = x.cols();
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
