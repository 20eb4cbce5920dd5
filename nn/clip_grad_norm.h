// Global gradient-norm clipping over one flat grad vector, like torch.nn.utils.clip_grad_norm_ (L2):
//   norm = ||g||_2 over all parameters (== the norm of the per-tensor norms)
//   g *= min(max_norm / (norm + 1e-6), 1)     (torch multiplies even when the factor is 1)
// Returns the norm before clipping. Stateless; the caller owns grads. GradNorm, ClipCoef and ScaleGrads are its
// three parts; the learner takes the norm from per-tensor sums (SumSquares, NormOfSums) and hands ClipCoef's
// factor to Adam::StepRange, which scales each gradient as it reads it.
#pragma once
#include <span>

namespace gridppo::nn {

float ClipGradNorm(std::span<float> grads, float max_norm);
float GradNorm(std::span<const float> grads);
// GradNorm's sum of squares (double), so a caller can add ranges' sums in a fixed order: GradNorm(g) ==
// float(sqrt(SumSquares(g))).
double SumSquares(std::span<const float> grads);
// float(sqrt(sums[0] + sums[1] + ...)), added in order: the norm from parts' sums of squares (per tensor, say).
float NormOfSums(std::span<const double> sums);
float ClipCoef(float norm, float max_norm);
void ScaleGrads(std::span<float> grads, float coef);

}  // namespace gridppo::nn
