// Global gradient-norm clipping; see clip_grad_norm.h.
#include "nn/clip_grad_norm.h"

#include <algorithm>
#include <cmath>

namespace gridppo::nn {

double SumSquares(std::span<const float> grads) {
  // Double accumulation (the float32 norm is then correctly rounded), in kLanes interleaved partial sums added
  // pairwise at the end: a fixed order, and no chain of dependent adds, so it runs on vector registers.
  constexpr std::size_t kLanes = 16;
  double partial[kLanes] = {};
  const float* g = grads.data();
  const std::size_t n = grads.size();
  std::size_t i = 0;
  for (; i + kLanes <= n; i += kLanes) {
    for (std::size_t l = 0; l < kLanes; ++l) partial[l] += static_cast<double>(g[i + l]) * g[i + l];
  }
  for (std::size_t l = 0; i < n; ++i, ++l) partial[l] += static_cast<double>(g[i]) * g[i];
  for (std::size_t half = kLanes / 2; half >= 1; half /= 2) {
    for (std::size_t l = 0; l < half; ++l) partial[l] += partial[l + half];
  }
  return partial[0];
}

float GradNorm(std::span<const float> grads) { return static_cast<float>(std::sqrt(SumSquares(grads))); }

float NormOfSums(std::span<const double> sums) {
  double total = 0;
  for (double s : sums) total += s;
  return static_cast<float>(std::sqrt(total));
}

float ClipCoef(float norm, float max_norm) { return std::min(max_norm / (norm + 1e-6f), 1.0f); }

void ScaleGrads(std::span<float> grads, float coef) {
  for (float& v : grads) v *= coef;
}

float ClipGradNorm(std::span<float> grads, float max_norm) {
  const float norm = GradNorm(grads);
  ScaleGrads(grads, ClipCoef(norm, max_norm));
  return norm;
}

}  // namespace gridppo::nn
