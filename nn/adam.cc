// Adam with torch 1.13 semantics; see adam.h.
// The update runs 16 parameters per AVX-512 instruction (8 per AVX2 one); the FMAs are written out and contraction
// is off, so the vector body and the scalar tail round identically (sqrt, division and FixedDivisor are correctly
// rounded in both). The pragma is pushed and popped so that it ends with this file in a unity build, too.
#pragma GCC push_options
#pragma GCC optimize("fp-contract=off")

#include "nn/adam.h"

#include <cassert>
#include <cmath>
#if defined(__AVX512F__) || defined(__AVX2__)
#include <immintrin.h>
#endif
#include <stdexcept>
#include <string>

namespace gridppo::nn {

Adam::Adam(std::size_t num_params, AdamOptions options)
    : options_(options), m_(num_params, 0.0f), v_(num_params, 0.0f) {}

void Adam::Step(std::span<float> params, std::span<const float> grads, double lr) {
  StepRange(BeginStep(lr), params, grads, 0, m_.size());
}

AdamStepScalars Adam::BeginStep(double lr) {
  ++step_;
  const double bc1 = 1.0 - std::pow(options_.beta1, static_cast<double>(step_));
  const double bc2 = 1.0 - std::pow(options_.beta2, static_cast<double>(step_));
  return {.b1 = static_cast<float>(options_.beta1),
          .one_minus_b1 = static_cast<float>(1.0 - options_.beta1),
          .b2 = static_cast<float>(options_.beta2),
          .one_minus_b2 = static_cast<float>(1.0 - options_.beta2),
          .bc2_sqrt = FixedDivisor(static_cast<float>(std::sqrt(bc2))),
          .eps = static_cast<float>(options_.eps),
          .neg_step_size = static_cast<float>(-(lr / bc1))};
}

void Adam::StepRange(const AdamStepScalars& k, std::span<float> params, std::span<const float> grads,
                     std::size_t begin, std::size_t end, float grad_scale) {
  assert(params.size() == m_.size() && grads.size() == m_.size() && begin <= end && end <= m_.size());
  float* __restrict p = params.data();
  const float* __restrict g = grads.data();
  float* __restrict m = m_.data();
  float* __restrict v = v_.data();
  std::size_t i = begin;
#if defined(__AVX512F__)
  const __m512 vb1 = _mm512_set1_ps(k.b1), vomb1 = _mm512_set1_ps(k.one_minus_b1), vb2 = _mm512_set1_ps(k.b2),
               vomb2 = _mm512_set1_ps(k.one_minus_b2), veps = _mm512_set1_ps(k.eps),
               vstep = _mm512_set1_ps(k.neg_step_size), vscale = _mm512_set1_ps(grad_scale);
  for (; i + 16 <= end; i += 16) {
    const __m512 gi = _mm512_mul_ps(_mm512_loadu_ps(g + i), vscale);
    const __m512 mi = _mm512_fmadd_ps(_mm512_loadu_ps(m + i), vb1, _mm512_mul_ps(vomb1, gi));
    const __m512 vi = _mm512_fmadd_ps(_mm512_loadu_ps(v + i), vb2, _mm512_mul_ps(_mm512_mul_ps(vomb2, gi), gi));
    const __m512 denom = _mm512_add_ps(k.bc2_sqrt.Divide(_mm512_sqrt_ps(vi)), veps);
    _mm512_storeu_ps(m + i, mi);
    _mm512_storeu_ps(v + i, vi);
    _mm512_storeu_ps(p + i, _mm512_fmadd_ps(vstep, _mm512_div_ps(mi, denom), _mm512_loadu_ps(p + i)));
  }
#elif defined(__AVX2__) && defined(__FMA__)
  // The same operations 8 at a time. The scalar loop alone does not vectorize: std::sqrt may set errno.
  const __m256 vb1 = _mm256_set1_ps(k.b1), vomb1 = _mm256_set1_ps(k.one_minus_b1), vb2 = _mm256_set1_ps(k.b2),
               vomb2 = _mm256_set1_ps(k.one_minus_b2), veps = _mm256_set1_ps(k.eps),
               vstep = _mm256_set1_ps(k.neg_step_size), vscale = _mm256_set1_ps(grad_scale);
  for (; i + 8 <= end; i += 8) {
    const __m256 gi = _mm256_mul_ps(_mm256_loadu_ps(g + i), vscale);
    const __m256 mi = _mm256_fmadd_ps(_mm256_loadu_ps(m + i), vb1, _mm256_mul_ps(vomb1, gi));
    const __m256 vi = _mm256_fmadd_ps(_mm256_loadu_ps(v + i), vb2, _mm256_mul_ps(_mm256_mul_ps(vomb2, gi), gi));
    const __m256 denom = _mm256_add_ps(k.bc2_sqrt.Divide(_mm256_sqrt_ps(vi)), veps);
    _mm256_storeu_ps(m + i, mi);
    _mm256_storeu_ps(v + i, vi);
    _mm256_storeu_ps(p + i, _mm256_fmadd_ps(vstep, _mm256_div_ps(mi, denom), _mm256_loadu_ps(p + i)));
  }
#endif
  for (; i < end; ++i) {
    const float gi = g[i] * grad_scale;
    m[i] = std::fma(m[i], k.b1, k.one_minus_b1 * gi);
    v[i] = std::fma(v[i], k.b2, k.one_minus_b2 * gi * gi);
    const float denom = k.bc2_sqrt.Divide(std::sqrt(v[i])) + k.eps;
    p[i] = std::fma(k.neg_step_size, m[i] / denom, p[i]);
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
