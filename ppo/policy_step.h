// The policy's step over a block of env columns, the one every loop acts through (sync rollout, the async actor
// pool, evaluation, render): normalized obs [obs x n] -> Infer (logits; values, and the critic's last hidden layer
// when the bonus needs it, unless the caller wants actions only) -> one action per column -> optionally log pi(a|s).
//
// An action is the argmax (greedy) or a categorical draw whose uniform is keyed by (seed, kRngPolicySample, step,
// env): it depends on which env at which step, never on the block, the batch or the thread, so every loop draws the
// same action for the same (seed, step, env). The log-probs come from the same log-softmax the update uses, so the
// first minibatch's ratio is exactly 1.
//
// Threading: one PolicyStep per worker (it owns its inference workspace); Act/Infer are const on the network.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

#include "engine/rng_domains.h"
#include "nn/actor_critic.h"
#include "nn/categorical.h"
#include "ppo/random_stream.h"

namespace gridppo::ppo {

struct ActionDraw {
  bool greedy = false;     // argmax instead of a draw
  std::uint64_t seed = 0;  // the run's (or the evaluation's) seed
  std::uint64_t step = 0;  // the vector step the draw belongs to
};

// What Act computes besides the actions. Values and the latent are bitwise the same whichever way they come.
enum class ActOutputs {
  kActionsOnly,      // the policy branch alone: evaluation, render, a rollout whose values are computed apart
  kValues,           // and V(s) of each column, value(k)
  kValuesAndLatent,  // and the critic's last hidden layer, latent(k) (the elliptical bonus's phi(s))
};

class PolicyStep {
 public:
  // Buffers for up to max_cols columns, and what each Act computes.
  void Reserve(const nn::ActorCritic& net, int max_cols, ActOutputs outputs);
  ActOutputs outputs() const { return outputs_; }

  // Actions for the n = obs.cols() columns; env_of(k) is column k's env (its draw key). With log_prob_out (n
  // floats), also log pi(a_k|s_k). Allocation-free after Reserve.
  template <typename EnvOf>
  void Act(const nn::ActorCritic& net, nn::PackedParams policy, const nn::ConstMatrixRef& obs, const ActionDraw& draw,
           EnvOf env_of, std::span<float> log_prob_out = {}) {
    Run(net, policy, obs, outputs_);
    const int a = net.config().n_actions;
    for (int k = 0; k < n_; ++k) {
      const float* z = logits_.col(k).data();
      actions_[k] = draw.greedy ? nn::Argmax(z, a)
                                : nn::Sample(z, a, Uniform01(draw.seed, engine::kRngPolicySample, draw.step,
                                                             static_cast<std::uint64_t>(env_of(k))));
    }
    if (!log_prob_out.empty()) {
      nn::LogSoftmax(logits_.leftCols(n_), logits_.leftCols(n_));
      nn::LogProb(logits_.leftCols(n_), std::span<const std::int32_t>(actions_.data(), n_), log_prob_out);
    }
  }
  // Values only (timeout bootstraps, the value of a rollout's last obs, a rollout's values computed apart):
  // value(k) for the n = obs.cols() columns, and latent(k) with kValuesAndLatent. The policy branch is not run.
  void Values(const nn::ActorCritic& net, nn::PackedParams policy, const nn::ConstMatrixRef& obs,
              ActOutputs outputs = ActOutputs::kValues);

  std::span<const std::int32_t> actions() const { return {actions_.data(), static_cast<size_t>(n_)}; }
  float value(int k) const { return values_(0, k); }
  const float* latent(int k) const { return latent_.col(k).data(); }

 private:
  void Run(const nn::ActorCritic& net, nn::PackedParams policy, const nn::ConstMatrixRef& obs, ActOutputs outputs);

  nn::InferenceWorkspace ws_;
  nn::Matrix logits_, values_, latent_;
  std::vector<std::int32_t> actions_;
  ActOutputs outputs_ = ActOutputs::kValues;
  int n_ = 0;
};

}  // namespace gridppo::ppo
