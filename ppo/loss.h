// One PPO minibatch step of SB3 2.3.2's PPO.train(): minibatch + network -> losses/diagnostics, and the gradient
// of the total loss in the network's flat grad vector (clipping and the Adam step are separate learner calls).
//
//   A   = normalize_advantage && B > 1 ? (adv - mean) / (std_unbiased + 1e-8) : adv
//   r   = exp(logp - old_logp)
//   policy_loss  = -mean(min(A r, A clamp(r, 1-c, 1+c)))
//   V'  = clip_range_vf ? old_v + clamp(V - old_v, -cv, cv) : V
//   value_loss   = mean((returns - V')^2)
//   entropy_loss = -mean(H)
//   loss = policy_loss + ent_coef * entropy_loss + vf_coef * value_loss
//   approx_kl = mean((r - 1) - log r),  clip_fraction = mean(|r - 1| > c)
//
// Threading: a PpoLoss belongs to the learner thread (it owns scratch buffers).
#pragma once
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "nn/actor_critic.h"

namespace gridppo::ppo {

struct PpoLossConfig {
  float clip_range = 0.2f;                // policy ratio clip c
  std::optional<float> clip_range_vf;     // value clip around old values (SB3 default: none)
  float ent_coef = 0.0f;                  // entropy bonus weight
  float vf_coef = 0.5f;                   // value loss weight
  bool normalize_advantage = true;        // per-minibatch advantage normalization
};

// One minibatch; all spans have B entries, obs is [obs_dim x B] contiguous and must outlive Compute().
struct PpoMinibatch {
  nn::ConstMatrixMap obs{nullptr, 0, 0};
  std::span<const std::int32_t> actions;
  std::span<const float> old_log_prob;
  std::span<const float> old_values;
  std::span<const float> advantages;
  std::span<const float> returns;
};

struct PpoLossStats {
  float policy_loss = 0;
  float value_loss = 0;
  float entropy_loss = 0;
  float loss = 0;
  float approx_kl = 0;
  float clip_fraction = 0;
};

class PpoLoss {
 public:
  explicit PpoLoss(const PpoLossConfig& config, int max_batch = 0);

  // Forward + backward: returns the scalars and leaves dL/dtheta in net.grads() (overwritten).
  PpoLossStats Compute(nn::ActorCritic& net, const PpoMinibatch& mb);

  // Per-sample values of the last Compute (for tests and diagnostics).
  std::span<const float> log_prob() const { return {log_prob_.data(), batch_}; }
  std::span<const float> entropy() const { return {entropy_.data(), batch_}; }
  std::span<const float> ratio() const { return {ratio_.data(), batch_}; }
  std::span<const float> advantages() const { return {adv_.data(), batch_}; }  // after normalization
  float advantages_mean() const { return adv_mean_; }
  float advantages_std() const { return adv_std_; }

 private:
  void Reserve(int batch, int n_actions);

  PpoLossConfig config_;
  std::size_t batch_ = 0;
  std::vector<float> log_prob_, entropy_, ratio_, adv_, c_logp_, c_entropy_;
  nn::Matrix logp_, probs_, dlogits_, dvalues_;  // probs_: softmax of each column, shared by entropy and backward
  float adv_mean_ = 0, adv_std_ = 0;
};

}  // namespace gridppo::ppo
