// One fully connected layer; see linear.h for the storage convention.
#include "nn/linear.h"

namespace gridppo::nn {

void LinearForward(const ConstMatrixMap& wt, const ConstVectorMap& b, const ConstMatrixRef& x, MatrixRef z) {
  z.noalias() = wt.transpose() * x;
  z.colwise() += b;
}

void LinearBackward(const ConstMatrixMap& wt, const ConstMatrixRef& x, const ConstMatrixRef& dz, MatrixMap grad_wt,
                    VectorMap grad_b, MatrixRef* dx) {
  grad_wt.noalias() = x * dz.transpose();  // dL/dW^T = x dz^T
  grad_b.noalias() = dz.rowwise().sum();   // dL/db = sum over samples of dz
  if (dx != nullptr) dx->noalias() = wt * dz;  // dL/dx = W^T dz
}

}  // namespace gridppo::nn
