// Policy: pack the weights once per version and copy the statistics the actors normalize with.
#include "ppo/policy.h"
#include "engine/check.h"

#include <algorithm>

namespace gridppo::ppo {

Policy::Policy(const nn::ActorCritic& arch, const NormConfig& norm)
    : arch_(&arch),
      norm_obs_(norm.norm_obs),
      clip_obs_(norm.clip_obs),
      packed_(arch.packed_size()),
      mean_(static_cast<size_t>(arch.config().obs_dim)),
      std_dev_(mean_.size()) {}

void Policy::Set(std::span<const float> params, const VecNormalize& vecnorm) {
  GRIDPPO_CHECK(params.size() == arch_->num_params() && vecnorm.dim() == static_cast<int>(mean_.size()),
                "policy set from parameters or statistics of another network");
  arch_->Pack(params.data(), packed_.data());
  const ObsNormalization stats = vecnorm.obs_normalization();
  std::copy(stats.mean.begin(), stats.mean.end(), mean_.begin());
  std::copy(stats.std_dev.begin(), stats.std_dev.end(), std_dev_.begin());
}

}  // namespace gridppo::ppo
