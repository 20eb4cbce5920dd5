// PolicyStep: buffers sized once, then Infer into them.
#include "ppo/policy_step.h"

#include <cassert>

namespace gridppo::ppo {

void PolicyStep::Reserve(const nn::ActorCritic& net, int max_cols, bool with_latent) {
  const nn::ActorCriticConfig& c = net.config();
  net.ReserveInference(ws_, max_cols);
  logits_.resize(c.n_actions, max_cols);
  values_.resize(1, max_cols);
  actions_.resize(max_cols);
  with_latent_ = with_latent;
  if (with_latent) latent_.resize(c.shared_trunk ? c.pi_widths.back() : c.vf_widths.back(), max_cols);
}

void PolicyStep::Run(const nn::ActorCritic& net, nn::PackedParams policy, const nn::ConstMatrixRef& obs,
                     bool with_latent) {
  n_ = static_cast<int>(obs.cols());
  assert(n_ <= logits_.cols());
  if (with_latent) {
    net.Infer(policy, obs, ws_, logits_.leftCols(n_), values_.leftCols(n_), latent_.leftCols(n_));
  } else {
    net.Infer(policy, obs, ws_, logits_.leftCols(n_), values_.leftCols(n_));
  }
}

}  // namespace gridppo::ppo
