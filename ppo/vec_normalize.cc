// VecNormalize: per-step update order and dtypes exactly as SB3 2.3.2 (float64 stats, float32 reward arithmetic).
// Bit-exactness with numpy needs every product rounded before it is added: no fused multiply-add contraction.
#pragma GCC optimize("fp-contract=off")

#include "ppo/vec_normalize.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>
#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace gridppo::ppo {

VecNormalize::VecNormalize(int dim, int n_envs, const NormConfig& config, double gamma)
    : dim_(dim),
      n_envs_(n_envs),
      config_(config),
      gamma_(gamma),
      obs_rms_(dim),
      ret_rms_(1),
      returns_(static_cast<size_t>(n_envs), 0.0) {
  assert(dim >= 1 && n_envs >= 1);
}

void VecNormalize::OnReset(const float* obs, float* norm_obs_out) {
  std::fill(returns_.begin(), returns_.end(), 0.0);
  if (training_ && config_.norm_obs) obs_rms_.Update(obs, n_envs_, dim_);
  NormalizeObs(obs, norm_obs_out, n_envs_);
}

void VecNormalize::OnStep(const float* obs, const float* rewards, const std::uint8_t* dones, float* norm_obs_out,
                          float* norm_rewards_out) {
  if (training_ && config_.norm_obs) obs_rms_.Update(obs, n_envs_, dim_);
  NormalizeObs(obs, norm_obs_out, n_envs_);
  if (training_) {
    // returns is float64; the float32 reward widens exactly.
    for (int e = 0; e < n_envs_; ++e) returns_[e] = returns_[e] * gamma_ + static_cast<double>(rewards[e]);
    ret_rms_.Update(returns_.data(), n_envs_, 1);
  }
  NormalizeRewards(rewards, norm_rewards_out, n_envs_);
  for (int e = 0; e < n_envs_; ++e) {
    if (dones[e]) returns_[e] = 0.0;
  }
}

void VecNormalize::NormalizeObs(const float* obs, float* out, int rows) const {
  const size_t n = static_cast<size_t>(rows) * dim_;
  if (!config_.norm_obs) {
    std::copy(obs, obs + n, out);
    return;
  }
  const double* mean = obs_rms_.mean().data();
  const double* var = obs_rms_.var().data();
  const double clip = config_.clip_obs;
  const double eps = config_.epsilon;
  // In blocks of dims so that the per-dim std is taken once per call, not once per row, in a stack buffer (this
  // is const and may run on several threads at once). The same sqrt and division per element either way.
  // Eight dims per AVX-512 instruction: sqrt, subtraction, division and the float conversion are correctly rounded
  // there as in scalar code, so the bits are the same.
  constexpr int kBlock = 64;
  double std_dev[kBlock];
  for (int d0 = 0; d0 < dim_; d0 += kBlock) {
    const int nd = std::min(kBlock, dim_ - d0);
    int j0 = 0;
#if defined(__AVX512F__)
    for (; j0 + 8 <= nd; j0 += 8) {
      _mm512_storeu_pd(std_dev + j0, _mm512_sqrt_pd(_mm512_add_pd(_mm512_loadu_pd(var + d0 + j0), _mm512_set1_pd(eps))));
    }
#endif
    for (int j = j0; j < nd; ++j) std_dev[j] = std::sqrt(var[d0 + j] + eps);
    for (int r = 0; r < rows; ++r) {
      const float* x = obs + static_cast<size_t>(r) * dim_ + d0;
      float* y = out + static_cast<size_t>(r) * dim_ + d0;
      const double* m = mean + d0;
      int j = 0;
#if defined(__AVX512F__)
      const __m512d lo = _mm512_set1_pd(-clip), hi = _mm512_set1_pd(clip);
      for (; j + 8 <= nd; j += 8) {
        const __m512d xd = _mm512_cvtps_pd(_mm256_loadu_ps(x + j));
        __m512d z = _mm512_div_pd(_mm512_sub_pd(xd, _mm512_loadu_pd(m + j)), _mm512_loadu_pd(std_dev + j));
        // std::clamp's order: below -clip wins, then above clip; NaN compares false and passes through.
        z = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(hi, z, _CMP_LT_OQ), z, hi);
        z = _mm512_mask_blend_pd(_mm512_cmp_pd_mask(z, lo, _CMP_LT_OQ), z, lo);
        _mm256_storeu_ps(y + j, _mm512_cvtpd_ps(z));
      }
#endif
      for (; j < nd; ++j) {
        const double z = (static_cast<double>(x[j]) - m[j]) / std_dev[j];
        y[j] = static_cast<float>(std::clamp(z, -clip, clip));
      }
    }
  }
}

void VecNormalize::NormalizeRewards(const float* rewards, float* out, int n) const {
  if (!config_.norm_reward) {
    std::copy(rewards, rewards + n, out);
    return;
  }
  // numpy 1.24 value-based casting keeps float32 / float64-scalar in float32: the std is rounded to float32 first.
  const float std32 = static_cast<float>(std::sqrt(ret_rms_.var()[0] + config_.epsilon));
  const float clip = static_cast<float>(config_.clip_reward);
  for (int e = 0; e < n; ++e) out[e] = std::clamp(rewards[e] / std32, -clip, clip);
}

VecNormalizeState VecNormalize::ExportState() const {
  return {obs_rms_.mean(), obs_rms_.var(), obs_rms_.count(), ret_rms_.mean()[0], ret_rms_.var()[0],
          ret_rms_.count(), returns_};
}

void VecNormalize::ImportState(const VecNormalizeState& state) {
  if (state.returns.size() != returns_.size()) {
    throw std::invalid_argument("VecNormalize state must have " + std::to_string(returns_.size()) +
                                " returns (got " + std::to_string(state.returns.size()) + ")");
  }
  obs_rms_.SetState(state.obs_mean, state.obs_var, state.obs_count);
  const double ret_mean[1] = {state.ret_mean};
  const double ret_var[1] = {state.ret_var};
  ret_rms_.SetState(ret_mean, ret_var, state.ret_count);
  returns_ = state.returns;
}

}  // namespace gridppo::ppo
