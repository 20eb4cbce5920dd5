// VecNormalize: per-step update order and dtypes exactly as SB3 2.3.2 (float64 stats, float32 reward arithmetic).
// Bit-exactness with numpy needs every product rounded before it is added: no fused multiply-add contraction.
#pragma GCC push_options  // popped at the end, so the pragma ends with this file in a unity build too
#pragma GCC optimize("fp-contract=off")

#include "ppo/vec_normalize.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>

namespace gridppo::ppo {

VecNormalize::VecNormalize(int dim, int n_envs, const NormConfig& config, double gamma)
    : dim_(dim),
      n_envs_(n_envs),
      config_(config),
      gamma_(gamma),
      obs_rms_(dim),
      ret_rms_(1),
      returns_(static_cast<size_t>(n_envs), 0.0),
      obs_std_(static_cast<size_t>(dim)) {
  assert(dim >= 1 && n_envs >= 1);
  StdDevOf(obs_rms_.var(), config_.epsilon, obs_std_);
}

void VecNormalize::OnReset(const float* obs, float* norm_obs_out) {
  std::fill(returns_.begin(), returns_.end(), 0.0);
  if (training_ && config_.norm_obs) UpdateObsStats(obs);
  NormalizeObs(obs, norm_obs_out, n_envs_);
}

void VecNormalize::OnStep(const float* obs, const float* rewards, const std::uint8_t* dones, float* norm_obs_out,
                          float* norm_rewards_out) {
  if (training_ && config_.norm_obs) UpdateObsStats(obs);
  NormalizeObs(obs, norm_obs_out, n_envs_);
  if (training_) {
    // returns is float64; the float32 reward widens exactly.
    for (int e = 0; e < n_envs_; ++e) returns_[e] = returns_[e] * gamma_ + static_cast<double>(rewards[e]);
    if (ret_merge_) {
      ret_merge_->Update(ret_rms_, returns_.data(), n_envs_);
    } else {
      ret_rms_.Update(returns_.data(), n_envs_, 1);
    }
  }
  NormalizeRewards(rewards, norm_rewards_out, n_envs_);
  for (int e = 0; e < n_envs_; ++e) {
    if (dones[e]) returns_[e] = 0.0;
  }
}

void VecNormalize::NormalizeObs(const float* obs, float* out, int rows) const {
  obs_normalization().Apply(obs, out, rows);
}

ObsNormalization VecNormalize::obs_normalization() const {
  return {.enabled = config_.norm_obs, .clip = config_.clip_obs, .mean = obs_rms_.mean(), .std_dev = obs_std_};
}

void VecNormalize::MergeAcrossRanks(Communicator& comm) {
  obs_merge_ = std::make_unique<RankMoments>(comm, dim_);
  ret_merge_ = std::make_unique<RankMoments>(comm, 1);
}

void VecNormalize::UpdateObsStats(const float* obs) {
  if (obs_merge_) {
    obs_merge_->Update(obs_rms_, obs, n_envs_);
  } else {
    obs_rms_.Update(obs, n_envs_, dim_);
  }
  StdDevOf(obs_rms_.var(), config_.epsilon, obs_std_);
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
  StdDevOf(obs_rms_.var(), config_.epsilon, obs_std_);
  const double ret_mean[1] = {state.ret_mean};
  const double ret_var[1] = {state.ret_var};
  ret_rms_.SetState(ret_mean, ret_var, state.ret_count);
  returns_ = state.returns;
}

}  // namespace gridppo::ppo

#pragma GCC pop_options
