// PPO minibatch loss and its backward; see loss.h. Line numbers refer to SB3 2.3.2 stable_baselines3/ppo/ppo.py.
#include "ppo/loss.h"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/worker_team.h"
#include "nn/categorical.h"
#include "nn/clip_grad_norm.h"

namespace gridppo::ppo {

PpoLoss::PpoLoss(const PpoLossConfig& config, int max_batch) : config_(config) {
  if (config_.shards < 1) {
    throw std::invalid_argument("ppo.shards must be >= 1 (got " + std::to_string(config_.shards) + ")");
  }
  shards_.resize(static_cast<std::size_t>(config_.shards));
  sums_.resize(shards_.size());
  cuts_.resize(shards_.size() + 1);
  if (max_batch > 0) ReserveColumns(max_batch, 0);
}

std::pair<int, int> PpoLoss::ShardColumns(int batch, int shards, int s) {
  const auto edge = [batch, shards](int k) {
    return static_cast<int>(static_cast<std::int64_t>(k) * batch / shards);
  };
  return {edge(s), edge(s + 1)};
}

void PpoLoss::ReserveColumns(int batch, int n_actions) {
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

void PpoLoss::Reserve(const nn::ActorCritic& net, int max_batch) {
  ReserveColumns(max_batch, net.config().n_actions);
  tensor_sum_sq_.resize(net.tensors().size());
  // The widest shard of any batch up to max_batch (sizes differ by at most one column).
  const int widest = (max_batch + config_.shards - 1) / config_.shards;
  if (config_.shards == 1) net.ReserveTraining(value_ws_, max_batch);
  for (Shard& shard : shards_) {
    net.ReserveTraining(shard.ws, widest);
    if (shard.grads.size() != static_cast<Eigen::Index>(net.num_params())) {
      shard.grads.resize(static_cast<Eigen::Index>(net.num_params()));
    }
  }
}

void PpoLoss::NormalizeAdvantages(const PpoMinibatch& mb) {
  Prepare(mb, static_cast<int>(mb.advantages.size()), nullptr);
}

void PpoLoss::Prepare(const PpoMinibatch& mb, int scale_batch, const WholeMinibatch* whole) {
  const int b = static_cast<int>(mb.advantages.size());
  ReserveColumns(b, 0);
  batch_ = static_cast<std::size_t>(b);
  scale_batch_ = scale_batch;
  active_ = std::max(1, std::min(config_.shards, b));
  if (whole != nullptr) {
    const bool normalize = config_.normalize_advantage && whole->batch > 1;
    adv_mean_ = normalize ? whole->adv_mean : 0.f;
    adv_std_ = normalize ? whole->adv_std : 0.f;
    const float denom = adv_std_ + 1e-8f;
    for (int i = 0; i < b; ++i) {
      const float a = mb.advantages[static_cast<std::size_t>(i)];
      adv_[static_cast<std::size_t>(i)] = normalize ? (a - adv_mean_) / denom : a;
    }
    return;
  }
  // l.222-223: advantage normalization over the whole minibatch, whatever the shards (unbiased std; accumulated in
  // double, rounded to float like torch's result).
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
}

// The policy terms of columns [begin, begin + n) (l.217-235, l.256-268): log-probs, entropy, ratio, the clipped
// surrogate and its gradient wrt logp and H, into the per-sample arrays; then dL/dlogits. logits: [A x n].
PpoShardSums PpoLoss::PolicyTerms(const PpoMinibatch& mb, const nn::ConstMatrixRef& logits, int begin, int n) {
  const auto cols = static_cast<std::size_t>(begin);
  const auto count = static_cast<std::size_t>(n);
  const float inv_b = 1.0f / static_cast<float>(scale_batch_);
  const std::span<const std::int32_t> actions = mb.actions.subspan(cols, count);
  auto logp = logp_.middleCols(begin, n);
  nn::LogSoftmax(logits, logp);
  nn::LogProb(logp, actions, {log_prob_.data() + cols, count});
  auto probs = probs_.middleCols(begin, n);
  nn::EntropyAndProbs(logp, {entropy_.data() + cols, count}, probs);
  nn::ProbabilityRatio({log_prob_.data() + cols, count}, mb.old_log_prob.subspan(cols, count),
                       {ratio_.data() + cols, count});  // l.226
  const float c = config_.clip_range;
  PpoShardSums sums;
  for (int j = 0; j < n; ++j) {
    const auto i = cols + static_cast<std::size_t>(j);
    const float log_ratio = log_prob_[i] - mb.old_log_prob[i];
    const float r = ratio_[i];
    const float a = adv_[i];
    const float r_clamped = std::clamp(r, 1.0f - c, 1.0f + c);
    const float l1 = a * r, l2 = a * r_clamped;  // l.229-230
    sums.policy += std::min(l1, l2);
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
    c_logp_[i] = -inv_b * dmin_dr * r;
    // l.256, l.260: ent_coef * -mean(H) -> dL/dH_i = -ent_coef / B.
    c_entropy_[i] = -config_.ent_coef * inv_b;
    sums.entropy += entropy_[i];
    if (std::fabs(r - 1.0f) > c) ++sums.clipped;  // l.235, strict >
    sums.kl += (r - 1.0f) - log_ratio;           // l.268
  }
  // l.279 loss.backward(), through the categorical head.
  auto dlogits = dlogits_.middleCols(begin, n);
  nn::CategoricalBackward(logp, probs, {entropy_.data() + cols, count}, actions, {c_logp_.data() + cols, count},
                          {c_entropy_.data() + cols, count}, dlogits);
  return sums;
}

// The value term of columns [begin, begin + n) (l.240-248): the value loss, optionally on values clipped around the
// rollout's, and dL/dvalues. values: [1 x n].
PpoShardSums PpoLoss::ValueTerms(const PpoMinibatch& mb, const nn::ConstMatrixRef& values, int begin, int n) {
  const auto cols = static_cast<std::size_t>(begin);
  const float inv_b = 1.0f / static_cast<float>(scale_batch_);
  PpoShardSums sums;
  auto dvalues = dvalues_.middleCols(begin, n);
  for (int j = 0; j < n; ++j) {
    const auto i = cols + static_cast<std::size_t>(j);
    const float v = values(0, j);
    float v_pred = v;
    float dvpred_dv = 1.0f;
    if (config_.clip_range_vf) {
      const float cv = *config_.clip_range_vf;
      const float diff = v - mb.old_values[i];
      v_pred = mb.old_values[i] + std::clamp(diff, -cv, cv);
      dvpred_dv = (diff >= -cv && diff <= cv) ? 1.0f : 0.0f;
    }
    const float err = mb.returns[i] - v_pred;
    sums.value += static_cast<double>(err) * err;
    // d(vf_coef * mean((R - V')^2))/dV = vf_coef * 2 (V' - R) / B * dV'/dV.
    dvalues(0, j) = config_.vf_coef * 2.0f * (v_pred - mb.returns[i]) * inv_b * dvpred_dv;
  }
  return sums;
}

PpoShardSums PpoLoss::ComputeShard(const nn::ActorCritic& net, nn::PackedParams packed, const PpoMinibatch& mb,
                                   int s, std::span<float> grads) {
  const int b = static_cast<int>(batch_);
  assert(mb.obs.cols() == b && mb.actions.size() == batch_ && mb.returns.size() == batch_);
  assert(logp_.rows() == net.config().n_actions && logp_.cols() >= b);
  const auto [begin, end] = ShardColumns(b, active_, s);
  const int n = end - begin;
  nn::TrainingWorkspace& ws = shards_[static_cast<std::size_t>(s)].ws;
  // l.217 evaluate_actions: logits -> Categorical log-probs, entropy; values. Every loss term is a mean over the
  // whole minibatch: a shard's share of the gradient is scaled by 1/B.
  net.Forward(packed, mb.obs.middleCols(begin, n), ws);
  PpoShardSums sums = PolicyTerms(mb, ws.logits(), begin, n);
  sums.value = ValueTerms(mb, ws.values(), begin, n).value;
  net.Backward(ws, dlogits_.middleCols(begin, n), dvalues_.middleCols(begin, n), grads);
  return sums;
}

PpoShardSums PpoLoss::ComputeBranch(const nn::ActorCritic& net, nn::PackedParams packed, const PpoMinibatch& mb,
                                    nn::ActorCritic::Branch branch, std::span<float> grads) {
  const int b = static_cast<int>(batch_);
  assert(mb.obs.cols() == b && mb.actions.size() == batch_ && mb.returns.size() == batch_);
  const bool policy = branch == nn::ActorCritic::Branch::kPolicy;
  nn::TrainingWorkspace& ws = policy ? shards_[0].ws : value_ws_;
  net.ForwardBranch(branch, packed, mb.obs, ws);
  if (policy) {
    const PpoShardSums sums = PolicyTerms(mb, ws.logits(), 0, b);
    net.BackwardBranch(branch, ws, dlogits_.leftCols(b), grads);
    return sums;
  }
  const PpoShardSums sums = ValueTerms(mb, ws.values(), 0, b);
  net.BackwardBranch(branch, ws, dvalues_.leftCols(b), grads);
  return sums;
}

void PpoLoss::BranchSumSquares(const nn::ActorCritic& net, nn::ActorCritic::Branch branch, std::span<const float> grads) {
  net.ForEachBranchLayer(branch, [&](std::size_t begin, std::size_t end) {
    net.TensorSumSquares(grads, begin, end, tensor_sum_sq_);
  });
}

PpoLossStats PpoLoss::Combine(std::span<const PpoShardSums> sums) const {
  return Combine(sums, static_cast<int>(batch_));
}

PpoShardSums PpoLoss::Total(std::span<const PpoShardSums> sums) {
  PpoShardSums total;
  for (const PpoShardSums& part : sums) {
    total.policy += part.policy;
    total.value += part.value;
    total.entropy += part.entropy;
    total.kl += part.kl;
    total.clipped += part.clipped;
  }
  return total;
}

PpoLossStats PpoLoss::Combine(std::span<const PpoShardSums> sums, int b) const {
  const PpoShardSums total = Total(sums);
  PpoLossStats st;
  st.policy_loss = static_cast<float>(-total.policy / b);
  st.value_loss = static_cast<float>(total.value / b);
  st.entropy_loss = static_cast<float>(-total.entropy / b);
  st.loss = st.policy_loss + config_.ent_coef * st.entropy_loss + config_.vf_coef * st.value_loss;
  st.approx_kl = static_cast<float>(total.kl / b);
  st.clip_fraction = static_cast<float>(total.clipped) / static_cast<float>(b);
  return st;
}

void PpoLoss::RunBranches(nn::ActorCritic& net, const PpoMinibatch& mb, nn::PackedParams packed,
                          const std::function<void()>* side) {
  PpoShardSums parts[2];
  engine::RunOnTeam(team_, 2, [&](int r) {
    const nn::ActorCritic::Branch branch = BranchOf(r);
    parts[r] = ComputeBranch(net, packed, mb, branch, net.grads());
    BranchSumSquares(net, branch, net.grads());
    if (branch == nn::ActorCritic::Branch::kValue && side != nullptr) (*side)();
  });
  sums_[0] = parts[0];
  sums_[0].value = parts[1].value;
}

void PpoLoss::RunShards(nn::ActorCritic& net, const PpoMinibatch& mb, nn::PackedParams packed,
                        const std::function<void()>* side) {
  branches_ = active_ == 1 && !net.config().shared_trunk;
  if (branches_) {
    RunBranches(net, mb, packed, side);
    return;
  }
  engine::RunOnTeam(team_, active_, [&](int s) {
    sums_[static_cast<std::size_t>(s)] = ComputeShard(net, packed, mb, s, shard_grads(s));
  });
  // The minibatch's gradient: the shard gradients added in shard order, element by element.
  float* total = net.grads().data();
  ForEachParamRange(net, [&](int, std::size_t begin, std::size_t end) {
    const auto len = static_cast<Eigen::Index>(end - begin), at = static_cast<Eigen::Index>(begin);
    nn::VectorMap part(total + begin, len);
    part = shards_[0].grads.segment(at, len);
    for (std::size_t s = 1; s < static_cast<std::size_t>(active_); ++s) part += shards_[s].grads.segment(at, len);
    net.TensorSumSquares(net.grads(), begin, end, tensor_sum_sq_);
  });
  if (side != nullptr) (*side)();
}

float PpoLoss::grad_norm() const { return nn::NormOfSums(tensor_sum_sq_); }

float PpoLoss::GradNormNow(const nn::ActorCritic& net) {
  tensor_sum_sq_.resize(net.tensors().size());  // sized by Reserve already: no allocation after the first call
  net.TensorSumSquares(net.grads(), 0, net.num_params(), tensor_sum_sq_);
  return grad_norm();
}

PpoLossStats PpoLoss::Compute(nn::ActorCritic& net, const PpoMinibatch& mb) {
  return Compute(net, mb, net.PackParams());
}

PpoLossStats PpoLoss::Compute(nn::ActorCritic& net, const PpoMinibatch& mb, nn::PackedParams packed) {
  return ComputeWith(net, mb, packed, nullptr);
}

PpoLossStats PpoLoss::Compute(nn::ActorCritic& net, const PpoMinibatch& mb, nn::PackedParams packed,
                              const std::function<void()>& side) {
  return ComputeWith(net, mb, packed, &side);
}

PpoLossStats PpoLoss::ComputeWith(nn::ActorCritic& net, const PpoMinibatch& mb, nn::PackedParams packed,
                                  const std::function<void()>* side) {
  Reserve(net, static_cast<int>(mb.obs.cols()));
  NormalizeAdvantages(mb);
  RunShards(net, mb, packed, side);
  return Combine({sums_.data(), static_cast<std::size_t>(active_)});
}

PpoShardSums PpoLoss::ComputePart(nn::ActorCritic& net, const PpoMinibatch& mb, const WholeMinibatch& whole) {
  Reserve(net, whole.batch);  // the same width every call: sized once
  Prepare(mb, whole.batch, &whole);
  if (mb.obs.cols() == 0) {
    std::fill(net.grads().begin(), net.grads().end(), 0.0f);
    return {};
  }
  RunShards(net, mb, net.PackParams());
  return Total({sums_.data(), static_cast<std::size_t>(active_)});
}

}  // namespace gridppo::ppo
