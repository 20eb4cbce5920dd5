// The synchronous actor: SB3's collect_rollouts as a batched, multithreaded loop that writes one trajectory slab.
//
//   per vector step t:
//     TBB, one task per env block:  obs_t -> policy inference -> sample action -> log_prob -> engine StepBlock
//     learner thread:               raw obs -> VecNormalize (stats update, normalize) -> slab row t+1
//                                   raw reward -> VecNormalize reward scaling -> rewards[t]
//                                   truncated-not-terminated -> V(normalized terminal obs) -> slab.bootstrap_value
//                                   elliptical bonus on: phi(obs_t) -> Sherman-Morrison -> slab.bonus
//
// The learner adds gamma * bootstrap_value to the reward after its own reward transforms (SB3 adds it to the
// VecNormalize-scaled reward; with no OPPO+ transform the two orders are the same computation).
//
// The statistics are updated after every vector step with all envs' obs, exactly as VecNormalize does, so with the
// same seed this loop is the reference the asynchronous pipeline is compared against. Blocks are fixed
// (engine::BatchedEnv::block_size), each with its own inference workspace, so results do not depend on thread count.
//
// Threading: one owner (the learner thread) calls everything; Collect fans out to TBB workers internally.
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "engine/batched_env.h"
#include "engine/trajectory_buffer.h"
#include "nn/actor_critic.h"
#include "ppo/config.h"
#include "ppo/elliptical_bonus.h"
#include "ppo/policy_step.h"
#include "ppo/progress_logger.h"
#include "ppo/vec_normalize.h"

namespace gridppo::ppo {

class SyncRollout {
 public:
  SyncRollout(const Config& cfg, const nn::ActorCritic& net, VecNormalize& vecnorm);

  // Resets every env (episode 0 layouts), feeds the first obs to VecNormalize, marks every env as episode start.
  void Reset();

  // Fills `slab` (n_steps x n_envs) with the policy given by `params` and writes the VecNormalize-scaled reward
  // into rewards [n_steps][n_envs]. Finished episodes are recorded in slab.episode_return/episode_length.
  void Collect(const float* params, uint32_t policy_version, engine::TrajectorySlab& slab, std::span<float> rewards);

  // A new update: the multi-batch scope of the elliptical bonus starts from lambda * I again.
  void BeginUpdate();

  // run.loop = "study": the published scripts' steps between two learn() calls, which train nothing but move the
  // env and the VecNormalize statistics (training mode). The learn rollout's pending obs and episode-start flags
  // (SB3's _last_obs, _last_episode_starts) are left as they are: the next learn() acts on them, on an env that has
  // moved on meanwhile.
  //   StudyReset:   env.reset() (every env begins its next episode; VecNormalize sees the obs) -> collection obs.
  //                 first = true takes the construction's Reset() as this reset (the run's first env.reset()).
  //   StudyEpisode: up to n_steps steps from the collection obs with stochastic actions of `params`, stopping at
  //                 env 0's done, which is followed by env.reset(). Nothing is recorded.
  //   StudyLearnReset: learn()'s first call resets because _last_obs is None: env.reset(), episode starts = 1.
  void StudyReset(bool first);
  void StudyEpisode(const float* params);
  void StudyLearnReset();

  engine::BatchedEnv& env() { return env_; }
  EllipticalBonus* bonus() { return bonus_.get(); }
  int64_t vector_steps() const { return vector_steps_; }
  // Checkpoint state beyond the env: the pending normalized obs and episode-start flags, and the step counter that
  // keys action sampling.
  std::span<float> current_obs() { return current_obs_; }
  std::span<uint8_t> episode_starts() { return episode_starts_; }
  void set_vector_steps(int64_t steps) { vector_steps_ = steps; }

 private:
  struct Block {
    int begin = 0, end = 0;
    PolicyStep step;
  };

  // Inference, sampling and stepping for one env block at vector step t.
  void ActAndStep(Block& block, nn::PackedParams policy, engine::TrajectorySlab& slab, int t);
  // V(normalized terminal obs) for the truncated-but-not-terminated envs of step t, into slab.bootstrap_value.
  void BootstrapTimeouts(nn::PackedParams policy, engine::TrajectorySlab& slab, int t);
  // Elliptical bonus of step t's obs, env by env in order (the multi-batch scope shares one Lambda).
  void ObserveBonus(engine::TrajectorySlab& slab, int t);
  // Every env begins its next episode; VecNormalize::OnReset normalizes the obs into norm_obs_out.
  void ResetToNextEpisode(float* norm_obs_out);

  const Config& cfg_;
  const nn::ActorCritic& net_;
  VecNormalize& vecnorm_;
  engine::BatchedEnv env_;
  int n_envs_, obs_size_;
  int64_t vector_steps_ = 0;

  std::vector<Block> blocks_;
  std::vector<float> current_obs_;      // [n_envs][obs] normalized obs the next action is chosen from
  std::vector<uint8_t> episode_starts_;  // [n_envs]
  std::vector<float> raw_obs_f_;         // [n_envs][obs] engine obs as float32
  std::vector<float> raw_rewards_f_;     // [n_envs]
  std::vector<uint8_t> dones_;           // [n_envs]
  std::vector<int> timeout_envs_;
  nn::Matrix terminal_raw_, terminal_norm_;
  PolicyStep terminal_step_;
  nn::PackedPolicy policy_;  // Collect's params, packed once per slab
  std::unique_ptr<EllipticalBonus> bonus_;  // null unless oppo.bonus = "elliptical"
  BonusSlots bonus_slots_;
  // run.loop = "study" only: a one-step slab for ActAndStep, the collection loop's obs, all env indices.
  std::unique_ptr<engine::TrajectorySlab> study_step_;
  std::vector<float> study_obs_, study_rewards_;
  std::vector<int> all_envs_;
};

}  // namespace gridppo::ppo
