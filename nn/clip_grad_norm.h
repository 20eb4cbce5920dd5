// Global gradient-norm clipping over one flat grad vector, like torch.nn.utils.clip_grad_norm_ (L2):
//   norm = ||g||_2 over all parameters (== the norm of the per-tensor norms)
//   g *= min(max_norm / (norm + 1e-6), 1)     (torch multiplies even when the factor is 1)
// Returns the norm before clipping. Stateless; the caller owns grads.
#pragma once
#include <span>

namespace gridppo::nn {

float ClipGradNorm(std::span<float> grads, float max_norm);

}  // namespace gridppo::nn
