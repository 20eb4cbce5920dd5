// Adam with torch 1.13 semantics; see adam.h.
#include "nn/adam.h"

#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>

namespace gridppo::nn {

Adam::Adam(std::size_t num_params, AdamOptions options)
    : options_(options), m_(num_params, 0.0f), v_(num_params, 0.0f) {}

void Adam::Step(std::span<float> params, std::span<const float> grads, double lr) {
  assert(params.size() == m_.size() && grads.size() == m_.size());
  ++step_;
  const double bc1 = 1.0 - std::pow(options_.beta1, static_cast<double>(step_));
  const double bc2 = 1.0 - std::pow(options_.beta2, static_cast<double>(step_));
  // Tensor-scalar ops in torch run in the tensor's dtype: every scalar below is rounded to float once.
  const float b1 = static_cast<float>(options_.beta1), one_minus_b1 = static_cast<float>(1.0 - options_.beta1);
  const float b2 = static_cast<float>(options_.beta2), one_minus_b2 = static_cast<float>(1.0 - options_.beta2);
  const float bc2_sqrt = static_cast<float>(std::sqrt(bc2));
  const float eps = static_cast<float>(options_.eps);
  const float neg_step_size = static_cast<float>(-(lr / bc1));
  float* p = params.data();
  const float* g = grads.data();
  float* m = m_.data();
  float* v = v_.data();
  const std::size_t n = m_.size();
  for (std::size_t i = 0; i < n; ++i) {
    m[i] = m[i] * b1 + one_minus_b1 * g[i];
    v[i] = v[i] * b2 + one_minus_b2 * g[i] * g[i];
    const float denom = std::sqrt(v[i]) / bc2_sqrt + eps;
    p[i] += neg_step_size * (m[i] / denom);
  }
}

void Adam::SetState(std::int64_t step, std::span<const float> exp_avg, std::span<const float> exp_avg_sq) {
  if (step < 0) throw std::invalid_argument("adam.step must be >= 0 (got " + std::to_string(step) + ")");
  if (exp_avg.size() != m_.size() || exp_avg_sq.size() != v_.size()) {
    throw std::invalid_argument("adam state must have " + std::to_string(m_.size()) + " entries (got " +
                                std::to_string(exp_avg.size()) + " and " + std::to_string(exp_avg_sq.size()) + ")");
  }
  step_ = step;
  m_.assign(exp_avg.begin(), exp_avg.end());
  v_.assign(exp_avg_sq.begin(), exp_avg_sq.end());
}

}  // namespace gridppo::nn
