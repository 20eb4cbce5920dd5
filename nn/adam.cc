// Adam with torch 1.13 semantics; see adam.h.
// The update runs 16 parameters per AVX-512 instruction; the FMAs are written out and contraction is off, so the
// vector body and the scalar tail round identically (sqrt and division are correctly rounded in both). The pragma
// is pushed and popped so that it ends with this file in a unity build, too.
#pragma GCC push_options
#pragma GCC optimize("fp-contract=off")

#include "nn/adam.h"

#include <cassert>
#include <cmath>
#if defined(__AVX512F__)
#include <immintrin.h>
#endif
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
  float* __restrict p = params.data();
  const float* __restrict g = grads.data();
  float* __restrict m = m_.data();
  float* __restrict v = v_.data();
  const std::size_t n = m_.size();
  std::size_t i = 0;
#if defined(__AVX512F__)
  const __m512 vb1 = _mm512_set1_ps(b1), vomb1 = _mm512_set1_ps(one_minus_b1), vb2 = _mm512_set1_ps(b2),
               vomb2 = _mm512_set1_ps(one_minus_b2), vbc2 = _mm512_set1_ps(bc2_sqrt), veps = _mm512_set1_ps(eps),
               vstep = _mm512_set1_ps(neg_step_size);
  for (; i + 16 <= n; i += 16) {
    const __m512 gi = _mm512_loadu_ps(g + i);
    const __m512 mi = _mm512_fmadd_ps(_mm512_loadu_ps(m + i), vb1, _mm512_mul_ps(vomb1, gi));
    const __m512 vi = _mm512_fmadd_ps(_mm512_loadu_ps(v + i), vb2, _mm512_mul_ps(_mm512_mul_ps(vomb2, gi), gi));
    const __m512 denom = _mm512_add_ps(_mm512_div_ps(_mm512_sqrt_ps(vi), vbc2), veps);
    _mm512_storeu_ps(m + i, mi);
    _mm512_storeu_ps(v + i, vi);
    _mm512_storeu_ps(p + i, _mm512_fmadd_ps(vstep, _mm512_div_ps(mi, denom), _mm512_loadu_ps(p + i)));
  }
#endif
  for (; i < n; ++i) {
    m[i] = std::fma(m[i], b1, one_minus_b1 * g[i]);
    v[i] = std::fma(v[i], b2, one_minus_b2 * g[i] * g[i]);
    const float denom = std::sqrt(v[i]) / bc2_sqrt + eps;
    p[i] = std::fma(neg_step_size, m[i] / denom, p[i]);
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

#pragma GCC pop_options
