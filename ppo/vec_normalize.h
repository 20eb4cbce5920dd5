// SB3 VecNormalize's statistics, step by step: raw obs/rewards of n_envs envs -> running stats -> normalized
// obs/rewards for the learner. Bit-exact with stable-baselines3 2.3.2 (see the reference's section (a)):
//
//   OnReset(obs):  obs_rms.Update(obs) [training, norm_obs]; returns = 0; out = normalize(obs)
//   OnStep(...):   obs_rms.Update(obs) [training, norm_obs]          (obs of done envs = first obs of the next episode)
//                  out_obs = clip((f64(obs) - mean) / sqrt(var + eps), +-clip_obs) -> f32   (stats include this step)
//                  returns = returns * gamma + r; ret_rms.Update(returns)   [training]
//                  out_r = clip(f32(r) / f32(sqrt(ret_var + eps)), +-clip_reward)  in float32 [norm_reward]
//                  returns[done] = 0                                   (after the update)
//   Terminal obs:  call NormalizeObs() after OnStep: the updated stats, and the terminal obs never enters them.
//
// The engine's uint8 cells are fed as float32, as the study's flattened float observations were.
// Threading: not thread-safe; the learner thread owns it. NormalizeObs is const and may run concurrently with
// other const calls (evaluation workers) while no one calls OnStep/OnReset.
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "ppo/config.h"
#include "ppo/communicator.h"
#include "ppo/obs_normalization.h"
#include "ppo/rank_moments.h"
#include "ppo/running_mean_std.h"

namespace gridppo::ppo {

// Everything a checkpoint needs to resume normalization exactly.
struct VecNormalizeState {
  std::vector<double> obs_mean, obs_var;
  double obs_count = RunningMeanStd::kInitialCount;
  double ret_mean = 0.0, ret_var = 1.0, ret_count = RunningMeanStd::kInitialCount;
  std::vector<double> returns;  // [n_envs] discounted returns of the running episodes
};

class VecNormalize {
 public:
  VecNormalize(int dim, int n_envs, const NormConfig& config, double gamma);

  // obs: [n_envs][dim]. Writes [n_envs][dim] into norm_obs_out.
  void OnReset(const float* obs, float* norm_obs_out);
  // obs [n_envs][dim] (post-reset obs for done envs), rewards [n_envs] raw float32, dones [n_envs] (terminated or
  // truncated). Writes norm_obs_out [n_envs][dim] and norm_rewards_out [n_envs]. No allocation.
  void OnStep(const float* obs, const float* rewards, const std::uint8_t* dones, float* norm_obs_out,
              float* norm_rewards_out);

  // With the current stats; no update. rows x dim. Identity (a copy) when norm_obs is off.
  void NormalizeObs(const float* obs, float* out, int rows) const;
  // The current statistics as the one normalization kernel's view; valid until the next OnStep/OnReset/ImportState.
  ObsNormalization obs_normalization() const;
  void NormalizeRewards(const float* rewards, float* out, int n) const;

  // Data-parallel training: this VecNormalize holds one rank's envs, and every statistics update merges the batch
  // over all ranks first (ppo/rank_moments.h), so every rank normalizes with the same statistics. OnStep and
  // OnReset then become collectives: every rank calls them at the same steps.
  void MergeAcrossRanks(Communicator& comm);
  // false freezes every statistic (evaluation); returns still accumulate and reset as in SB3.
  void set_training(bool training) { training_ = training; }
  bool training() const { return training_; }

  const RunningMeanStd& obs_rms() const { return obs_rms_; }
  const RunningMeanStd& ret_rms() const { return ret_rms_; }
  const std::vector<double>& returns() const { return returns_; }
  int dim() const { return dim_; }
  const NormConfig& config() const { return config_; }
  double gamma() const { return gamma_; }
  int n_envs() const { return n_envs_; }

  VecNormalizeState ExportState() const;
  // Throws std::invalid_argument when the state's sizes do not match this (dim, n_envs).
  void ImportState(const VecNormalizeState& state);

 private:
  int dim_;
  int n_envs_;
  NormConfig config_;
  double gamma_;
  bool training_ = true;
  RunningMeanStd obs_rms_;
  RunningMeanStd ret_rms_;
  std::vector<double> returns_;
  std::vector<double> obs_std_;  // sqrt(obs var + eps), refreshed whenever the obs statistics change
  std::unique_ptr<RankMoments> obs_merge_, ret_merge_;  // data-parallel only

  void UpdateObsStats(const float* obs);
};

}  // namespace gridppo::ppo
