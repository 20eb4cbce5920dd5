// PPO minibatch loss and its backward; see loss.h. Line numbers refer to SB3 2.3.2 stable_baselines3/ppo/ppo.py.
#include "ppo/loss.h"

#include <algorithm>
#include <cassert>
#include <cmath>

#include "nn/categorical.h"

namespace gridppo::ppo {

PpoLoss::PpoLoss(const PpoLossConfig& config, int max_batch) : config_(config) {
  if (max_batch > 0) Reserve(max_batch, 0);
}

void PpoLoss::Reserve(int batch, int n_actions) {
  const auto b = static_cast<std::size_t>(batch);
  if (log_prob_.size() < b) {
    for (auto* v : {&log_prob_, &entropy_, &ratio_, &adv_, &c_logp_, &c_entropy_}) v->resize(b);
    dvalues_.resize(1, batch);
  }
  if (n_actions > 0 && (logp_.rows() != n_actions || logp_.cols() < batch)) {
    logp_.resize(n_actions, std::max<Eigen::Index>(batch, logp_.cols()));
    probs_.resize(n_actions, logp_.cols());
    dlogits_.resize(n_actions, logp_.cols());
  }
}

PpoLossStats PpoLoss::Compute(nn::ActorCritic& net, const PpoMinibatch& mb) {
  const int b = static_cast<int>(mb.obs.cols());
  const int n_actions = net.config().n_actions;
  assert(mb.actions.size() == static_cast<std::size_t>(b) && mb.returns.size() == static_cast<std::size_t>(b));
  Reserve(b, n_actions);
  batch_ = static_cast<std::size_t>(b);
  const float inv_b = 1.0f / static_cast<float>(b);

  // l.217 evaluate_actions: logits -> Categorical log-probs, entropy; values.
  net.Forward(mb.obs);
  auto logp = logp_.leftCols(b);
  nn::LogSoftmax(net.logits(), logp);
  nn::LogProb(logp, mb.actions, {log_prob_.data(), batch_});
  auto probs = probs_.leftCols(b);
  nn::EntropyAndProbs(logp, {entropy_.data(), batch_}, probs);
  const auto values = net.values();

  // l.222-223: advantage normalization (unbiased std; accumulated in double, rounded to float like torch's result).
  if (config_.normalize_advantage && b > 1) {
    double sum = 0;
    for (float a : mb.advantages) sum += a;
    const float mean = static_cast<float>(sum / b);
    double ss = 0;
    for (float a : mb.advantages) ss += (static_cast<double>(a) - mean) * (static_cast<double>(a) - mean);
    const float std_unbiased = static_cast<float>(std::sqrt(ss / (b - 1)));
    adv_mean_ = mean;
    adv_std_ = std_unbiased;
    const float denom = std_unbiased + 1e-8f;
    for (int i = 0; i < b; ++i) adv_[static_cast<std::size_t>(i)] = (mb.advantages[static_cast<std::size_t>(i)] - mean) / denom;
  } else {
    adv_mean_ = 0;
    adv_std_ = 0;
    std::copy(mb.advantages.begin(), mb.advantages.end(), adv_.begin());
  }

  const float c = config_.clip_range;
  double policy_sum = 0, value_sum = 0, entropy_sum = 0, kl_sum = 0;
  int clipped = 0;
  auto dvalues = dvalues_.leftCols(b);
  for (int i = 0; i < b; ++i) {
    const auto s = static_cast<std::size_t>(i);
    const float log_ratio = log_prob_[s] - mb.old_log_prob[s];
    const float r = std::exp(log_ratio);  // l.226
    ratio_[s] = r;
    const float a = adv_[s];
    const float r_clamped = std::clamp(r, 1.0f - c, 1.0f + c);
    const float l1 = a * r, l2 = a * r_clamped;  // l.229-230
    policy_sum += std::min(l1, l2);
    // d(-mean(min(l1, l2)))/dr: torch.min sends the gradient to the smaller side, half to each on a tie;
    // clamp passes it only inside [1-c, 1+c] (inclusive, like torch's clamp backward).
    const float dl2_dr = (r >= 1.0f - c && r <= 1.0f + c) ? a : 0.0f;
    float dmin_dr;
    if (l1 < l2) {
      dmin_dr = a;
    } else if (l2 < l1) {
      dmin_dr = dl2_dr;
    } else {
      dmin_dr = 0.5f * a + 0.5f * dl2_dr;
    }
    // dL/dlogp = dL/dr * dr/dlogp, dr/dlogp = r.
    c_logp_[s] = -inv_b * dmin_dr * r;
    // l.256, l.260: ent_coef * -mean(H) -> dL/dH_i = -ent_coef / B.
    c_entropy_[s] = -config_.ent_coef * inv_b;
    entropy_sum += entropy_[s];
    if (std::fabs(r - 1.0f) > c) ++clipped;  // l.235, strict >
    kl_sum += (r - 1.0f) - log_ratio;       // l.268

    // l.240-248: value loss, optionally on values clipped around the rollout's values.
    const float v = values(0, i);
    float v_pred = v;
    float dvpred_dv = 1.0f;
    if (config_.clip_range_vf) {
      const float cv = *config_.clip_range_vf;
      const float diff = v - mb.old_values[s];
      v_pred = mb.old_values[s] + std::clamp(diff, -cv, cv);
      dvpred_dv = (diff >= -cv && diff <= cv) ? 1.0f : 0.0f;
    }
    const float err = mb.returns[s] - v_pred;
    value_sum += static_cast<double>(err) * err;
    // d(vf_coef * mean((R - V')^2))/dV = vf_coef * 2 (V' - R) / B * dV'/dV.
    dvalues(0, i) = config_.vf_coef * 2.0f * (v_pred - mb.returns[s]) * inv_b * dvpred_dv;
  }

  PpoLossStats st;
  st.policy_loss = static_cast<float>(-policy_sum / b);
  st.value_loss = static_cast<float>(value_sum / b);
  st.entropy_loss = static_cast<float>(-entropy_sum / b);
  st.loss = st.policy_loss + config_.ent_coef * st.entropy_loss + config_.vf_coef * st.value_loss;
  st.approx_kl = static_cast<float>(kl_sum / b);
  st.clip_fraction = static_cast<float>(clipped) / static_cast<float>(b);

  // l.279 loss.backward(): through the categorical head, then the network.
  auto dlogits = dlogits_.leftCols(b);
  nn::CategoricalBackward(logp, probs, {entropy_.data(), batch_}, mb.actions, {c_logp_.data(), batch_},
                          {c_entropy_.data(), batch_}, dlogits);
  net.Backward(dlogits, dvalues);
  return st;
}

}  // namespace gridppo::ppo
