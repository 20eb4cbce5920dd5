// OPPO+ reward scaling ("the reward values are scaled and clipped"): rewards of n_envs envs per step ->
// clip(r, +-reward_clip) -> divided by the running std of the clipped reward stream + 1e-8 -> learner rewards.
//
// The std is a RunningMeanStd over every clipped reward seen in training (all envs, all steps; prior mean 0, var 1,
// count 1e-4, as SB3's), updated with this step's rewards first and then used to divide them, the same order as
// VecNormalize. It is the std of single rewards (mean-centred), not of discounted returns, and there is no mean
// subtraction in the output. (The published code divided by the std of one value, i.e. by 1e-8; not reproduced.)
//
// Composition when both are on: env reward -> VecNormalize (return-std scaling, clip_reward) -> RewardScaler
// (clip reward_clip, reward-std scaling) -> + exploration bonus, + q_reward -> learner. The second scaling then sees
// rewards that are already O(1) and mostly rescales them to unit std.
//
// Threading: not thread-safe; the learner thread owns it.
#pragma once

#include <memory>
#include <vector>

#include "ppo/communicator.h"
#include "ppo/rank_moments.h"
#include "ppo/running_mean_std.h"

namespace gridppo::ppo {

class RewardScaler {
 public:
  static constexpr double kStdEpsilon = 1e-8;

  RewardScaler(int n_envs, double reward_clip);

  // rewards/out: [n_envs]; updates the stats (when training) then scales. No allocation.
  void Scale(const float* rewards, float* out);
  // Scales with the current stats, no update.
  void ScaleFrozen(const float* rewards, float* out, int n) const;

  void set_training(bool training) { training_ = training; }
  // Data-parallel: the rewards are one rank's envs, and each update merges them over all ranks first.
  void MergeAcrossRanks(Communicator& comm) { merge_ = std::make_unique<RankMoments>(comm, 1); }
  const RunningMeanStd& rms() const { return rms_; }
  RunningMeanStd& mutable_rms() { return rms_; }  // checkpoint import

 private:
  int n_envs_;
  float clip_;
  bool training_ = true;
  RunningMeanStd rms_;
  std::vector<double> clipped_;  // [n_envs] scratch, allocated once
  std::unique_ptr<RankMoments> merge_;
};

}  // namespace gridppo::ppo
