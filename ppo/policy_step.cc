// PolicyStep: buffers sized once, then Infer into them.
#include "ppo/policy_step.h"

#include <cassert>

namespace gridppo::ppo {

void PolicyStep::Reserve(const nn::ActorCritic& net, int max_cols, ActOutputs outputs) {
  const nn::ActorCriticConfig& c = net.config();
  net.ReserveInference(ws_, max_cols);
  logits_.resize(c.n_actions, max_cols);
  values_.resize(1, max_cols);
  actions_.resize(max_cols);
  outputs_ = outputs;
  // Values() may ask for the latent whatever Act computes.
  latent_.resize(c.shared_trunk ? c.pi_widths.back() : c.vf_widths.back(), max_cols);
}

void PolicyStep::Run(const nn::ActorCritic& net, nn::PackedParams policy, const nn::ConstMatrixRef& obs,
                     ActOutputs outputs) {
  n_ = static_cast<int>(obs.cols());
  assert(n_ <= logits_.cols());
  switch (outputs) {
    case ActOutputs::kActionsOnly:
      net.InferBranch(nn::ActorCritic::Branch::kPolicy, policy, obs, ws_, logits_.leftCols(n_));
      return;
    case ActOutputs::kValues:
      net.Infer(policy, obs, ws_, logits_.leftCols(n_), values_.leftCols(n_));
      return;
    case ActOutputs::kValuesAndLatent:
      net.Infer(policy, obs, ws_, logits_.leftCols(n_), values_.leftCols(n_), latent_.leftCols(n_));
      return;
  }
}

void PolicyStep::Values(const nn::ActorCritic& net, nn::PackedParams policy, const nn::ConstMatrixRef& obs,
                        ActOutputs outputs) {
  assert(outputs != ActOutputs::kActionsOnly);
  n_ = static_cast<int>(obs.cols());
  assert(n_ <= values_.cols());
  nn::MatrixRef latent = latent_.leftCols(n_);
  net.InferBranch(nn::ActorCritic::Branch::kValue, policy, obs, ws_, values_.leftCols(n_),
                  outputs == ActOutputs::kValuesAndLatent ? &latent : nullptr);
}

}  // namespace gridppo::ppo
