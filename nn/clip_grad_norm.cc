// Global gradient-norm clipping; see clip_grad_norm.h.
#include "nn/clip_grad_norm.h"

#include <algorithm>
#include <cmath>

namespace gridppo::nn {

float ClipGradNorm(std::span<float> grads, float max_norm) {
  double sum_sq = 0.0;  // double accumulation: the float32 norm is then correctly rounded
  for (float g : grads) sum_sq += static_cast<double>(g) * g;
  const float norm = static_cast<float>(std::sqrt(sum_sq));
  const float coef = std::min(max_norm / (norm + 1e-6f), 1.0f);
  for (float& g : grads) g *= coef;
  return norm;
}

}  // namespace gridppo::nn
