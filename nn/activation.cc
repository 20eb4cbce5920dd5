// Element-wise activations; see activation.h.
#include "nn/activation.h"

#include <stdexcept>
#include <string>

namespace gridppo::nn {

std::string_view ToString(Activation activation) {
  switch (activation) {
    case Activation::kTanh: return "tanh";
    case Activation::kRelu: return "relu";
  }
  return "?";
}

Activation ParseActivation(std::string_view name) {
  if (name == "tanh") return Activation::kTanh;
  if (name == "relu") return Activation::kRelu;
  throw std::invalid_argument("activation must be one of tanh, relu (got '" + std::string(name) + "')");
}

void BiasActivationForward(Activation activation, const ConstVectorMap& bias, MatrixRef z) {
  // Column by column on plain vectors: a broadcast (colwise) expression would make Eigen fall back to the scalar
  // tanh, which was a third of the whole forward+backward time.
  switch (activation) {
    case Activation::kTanh:
      for (Eigen::Index c = 0; c < z.cols(); ++c) z.col(c) = (z.col(c) + bias).array().tanh().matrix();
      return;
    case Activation::kRelu:
      for (Eigen::Index c = 0; c < z.cols(); ++c) z.col(c) = (z.col(c) + bias).cwiseMax(0.0f);
      return;
  }
}

void ActivationForward(Activation activation, MatrixRef z) {
  switch (activation) {
    case Activation::kTanh:
      for (Eigen::Index c = 0; c < z.cols(); ++c) z.col(c) = z.col(c).array().tanh().matrix();
      return;
    case Activation::kRelu:
      for (Eigen::Index c = 0; c < z.cols(); ++c) z.col(c) = z.col(c).cwiseMax(0.0f);
      return;
  }
}

void ActivationBackward(Activation activation, const ConstMatrixRef& y, MatrixRef dy) {
  switch (activation) {
    case Activation::kTanh:
      dy.array() *= 1.0f - y.array().square();
      return;
    case Activation::kRelu:
      dy = (y.array() > 0.0f).select(dy, 0.0f);
      return;
  }
}

}  // namespace gridppo::nn
