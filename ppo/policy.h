// A policy as the actors use it: the architecture, the packed weights of one version and a snapshot of the obs
// statistics it was trained with. The learner makes one per published version; the actors read it for whole slabs.
//
//   learner: Set(params, vecnorm) --pack once, copy mean and sqrt(var + eps)--> Policy --VersionedStore--> actors
//   actors:  obs_normalization().Apply(raw obs) -> PolicyStep::Act(arch(), weights(), ...)
//
// Every buffer is sized at construction, so copy-assigning one Policy onto another of the same network never
// allocates (the store's slots reuse theirs).
//
// Threading: Set from one thread; the const accessors from any number of threads while nobody calls Set.
#pragma once

#include <span>
#include <vector>

#include "nn/actor_critic.h"
#include "ppo/config.h"
#include "ppo/obs_normalization.h"
#include "ppo/vec_normalize.h"

namespace gridppo::ppo {

class Policy {
 public:
  // `arch` gives the architecture only and must outlive the policy; weights and statistics start at zero.
  Policy(const nn::ActorCritic& arch, const NormConfig& norm);

  // Packs `params` (arch().num_params() floats, SB3's flat layout) and snapshots vecnorm's obs statistics.
  void Set(std::span<const float> params, const VecNormalize& vecnorm);

  const nn::ActorCritic& arch() const { return *arch_; }
  nn::PackedParams weights() const { return {packed_.data()}; }
  ObsNormalization obs_normalization() const {
    return {.enabled = norm_obs_, .clip = clip_obs_, .mean = mean_, .std_dev = std_dev_};
  }

 private:
  const nn::ActorCritic* arch_;
  bool norm_obs_;
  double clip_obs_;
  std::vector<float> packed_;
  std::vector<double> mean_, std_dev_;
};

}  // namespace gridppo::ppo
