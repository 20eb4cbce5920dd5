// ObsNormalization: one kernel for float32 and uint8 rows, eight dims per AVX-512 instruction where available.
// Bit-exactness with numpy needs every operation rounded on its own: no fused multiply-add contraction.
#pragma GCC push_options  // popped at the end, so the pragma ends with this file in a unity build too
#pragma GCC optimize("fp-contract=off")

#include "ppo/obs_normalization.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#if defined(__AVX__)
#include <immintrin.h>
#endif

namespace gridppo::ppo {

namespace {

#if defined(__AVX512F__)
__m512d Load8(const float* x) { return _mm512_cvtps_pd(_mm256_loadu_ps(x)); }
__m512d Load8(const std::uint8_t* x) {
  return _mm512_cvtepi32_pd(_mm256_cvtepu8_epi32(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(x))));
}
#endif

template <typename T>
void Normalize(const ObsNormalization& n, const T* obs, float* out, int rows) {
  const int dim = n.dim();
  const size_t total = static_cast<size_t>(rows) * dim;
  if (!n.enabled) {
    for (size_t i = 0; i < total; ++i) out[i] = static_cast<float>(obs[i]);
    return;
  }
  assert(n.std_dev.size() == n.mean.size());
  const double* mean = n.mean.data();
  const double* sd = n.std_dev.data();
  const double clip = n.clip;
  for (int r = 0; r < rows; ++r) {
    const T* x = obs + static_cast<size_t>(r) * dim;
    float* y = out + static_cast<size_t>(r) * dim;
    int j = 0;
#if defined(__AVX512F__)
    // sqrt, subtraction, division and the float conversion are correctly rounded here as in scalar code.
    const __m512d lo = _mm512_set1_pd(-clip), hi = _mm512_set1_pd(clip);
    for (; j + 8 <= dim; j += 8) {
      __m512d z = _mm512_div_pd(_mm512_sub_pd(Load8(x + j), _mm512_loadu_pd(mean + j)), _mm512_loadu_pd(sd + j));
      // std::clamp's order: below -clip wins, then above clip; NaN compares false and passes through.
      z = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(hi, z, _CMP_LT_OQ), z, hi);
      z = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(z, lo, _CMP_LT_OQ), z, lo);
      _mm256_storeu_ps(y + j, _mm512_cvtpd_ps(z));
    }
#endif
    for (; j < dim; ++j) {
      const double z = (static_cast<double>(x[j]) - mean[j]) / sd[j];
      y[j] = static_cast<float>(std::clamp(z, -clip, clip));
    }
  }
}

}  // namespace

void ObsNormalization::Apply(const float* obs, float* out, int rows) const { Normalize(*this, obs, out, rows); }
void ObsNormalization::Apply(const std::uint8_t* obs, float* out, int rows) const { Normalize(*this, obs, out, rows); }

void StdDevOf(std::span<const double> var, double eps, std::span<double> std_dev_out) {
  assert(var.size() == std_dev_out.size());
  size_t d = 0;
#if defined(__AVX__)
  // std::sqrt may set errno, which keeps the compiler from vectorizing the loop below: 147 scalar square roots on
  // every rollout step. The add and the square root round correctly either way, so the bits are the same.
  const __m256d e = _mm256_set1_pd(eps);
  for (; d + 4 <= var.size(); d += 4) {
    _mm256_storeu_pd(std_dev_out.data() + d, _mm256_sqrt_pd(_mm256_add_pd(_mm256_loadu_pd(var.data() + d), e)));
  }
#endif
  for (; d < var.size(); ++d) std_dev_out[d] = std::sqrt(var[d] + eps);
}

}  // namespace gridppo::ppo

#pragma GCC pop_options
