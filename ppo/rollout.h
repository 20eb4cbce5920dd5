// The rollout: one BatchedEnv, its fixed env blocks and one block-level act-and-step, driven two ways.
//
//   block step t (either way):  obs_t (normalized, slab row t) -> PolicyStep::Act -> action, log_prob, value,
//                               policy_version [-> elliptical bonus when the block owns one] -> engine StepBlock
//                               straight into the slab's raw obs, reward, flag and episode columns -> episode
//                               starts, the timeouts of this step
//   inline (sync mode, lag 0, the learner thread, SB3's collect_rollouts):
//     per t: a WorkerTeam, the block steps -> shared bonus, env order -> VecNormalize.OnStep (statistics update, normalize,
//            reward scaling) -> V(normalized terminal obs) of the timeouts
//   pool (async mode, the actor pool's driver thread):
//     TBB, each block all n_steps on its own: block step -> normalize with the policy's statistics snapshot ->
//     V(terminal obs) of the timeouts; then the env's state into the slab (the resume point)
//   then V(last obs) per block, for GAE's bootstrap at the slab's end.
//
// The value lane (inline, one env block, separate trunks: the study's single env). The block step then runs the
// policy branch alone, and each row's V(s_t) and bonus come from the value branch, batched over up to
// kInferChunk columns, in row order (so the one Lambda sees env order, as above). With a second core the lane runs
// on it while the owner steps on, up to a pass of 64 rows behind (row t is the lane's once its action is drawn),
// and sleeps between passes; without one the owner runs it after its last step. A column's value and phi(s) do not
// depend on the batch (nn/actor_critic.h), so both ways give the same bits as a value computed in the block step.
//
// Sync mode is thus the pool's step run inline at lag 0, on the same env: there is one env, no hand-off, and the two
// ways differ only where the policy's input comes from (VecNormalize's live statistics, which SB3 updates every step
// with all envs' obs, or the snapshot that travels with the policy) and in who owns the elliptical bonus (one Lambda
// shared by all envs in env order, or one per block so that no block waits for another). The learner adds
// gamma * bootstrap_value to the reward after its own reward transforms (SB3 adds it to the VecNormalize-scaled
// reward; with no OPPO+ transform the two orders are the same computation).
//
// Actions are keyed by (seed, vector step, env) and blocks are fixed (engine::BatchedEnv::block_size), each with its
// own inference workspace, so results do not depend on the thread count.
//
// Threading: the owner (the learner thread) calls everything, except that between ActorPool::Start and Stop the
// pool's driver thread owns the env and calls CollectSnapshot; meanwhile the owner may only call KeepResumePoint and
// CheckpointState (which then read the resume point, never the env). Collect* fan out to worker threads internally;
// inside CollectInline the value lane's thread owns the shared bonus and writes the slab's value and bonus rows,
// and only reads the rows the owner has published (lane_rows_, release/acquire).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "engine/batched_env.h"
#include "engine/worker_team.h"
#include "nn/actor_critic.h"
#include "ppo/config.h"
#include "ppo/elliptical_bonus.h"
#include "ppo/policy.h"
#include "ppo/policy_step.h"
#include "ppo/trajectory_slab.h"
#include "ppo/vec_normalize.h"

namespace gridppo::ppo {

// What a checkpoint holds of the rollout: live storage, or the last resume point while the pool runs.
struct RolloutState {
  std::vector<engine::StateColumn> env;  // the env's state columns (engine::BatchedEnv::StateColumns)
  std::span<float> obs;                  // [n_envs][obs] normalized obs the next action is chosen from
  std::span<uint8_t> episode_starts;     // [n_envs]
  int64_t* vector_steps;                 // the step counter that keys action sampling
};

class Rollout {
 public:
  // `net` gives the architecture (weights come with each Policy); `vecnorm` holds the live statistics the inline
  // way updates. Both must outlive the rollout. Builds and resets the env (cfg.env, cfg.env.n_envs, cfg.run.seed);
  // first_env: the global index of its env 0 (a data-parallel rank's slice), which keys layouts and actions.
  Rollout(const Config& cfg, const nn::ActorCritic& net, VecNormalize& vecnorm, int first_env = 0);

  // --- inline (owner thread) ---
  // Resets every env (episode 0 layouts), feeds the first obs to VecNormalize, marks every env as episode start.
  void Reset();
  // A new update: the multi-batch scope of the elliptical bonus starts from lambda * I again.
  void BeginUpdate();
  // Fills `slab` (n_steps x n_envs) with `policy`'s weights, VecNormalize normalizing, and writes the
  // VecNormalize-scaled reward into rewards [n_steps][n_envs].
  void CollectInline(const Policy& policy, uint32_t version, TrajectorySlab& slab, std::span<float> rewards);

  // run.loop = "study": the published scripts' steps between two learn() calls, which train nothing but move the
  // env and the VecNormalize statistics (training mode). The learn rollout's pending obs and episode-start flags
  // (SB3's _last_obs, _last_episode_starts) are left as they are: the next learn() acts on them, on an env that has
  // moved on meanwhile.
  //   StudyReset:   env.reset() (every env begins its next episode; VecNormalize sees the obs) -> collection obs.
  //                 first = true takes the construction's Reset() as this reset (the run's first env.reset()).
  //   StudyEpisode: up to n_steps steps from the collection obs with stochastic actions of `policy`, stopping at
  //                 env 0's done, which is followed by env.reset(). Nothing is recorded.
  //   StudyLearnReset: learn()'s first call resets because _last_obs is None: env.reset(), episode starts = 1.
  void StudyReset(bool first);
  void StudyEpisode(const Policy& policy);
  void StudyLearnReset();

  // --- pool (driver thread, between ActorPool::Start and Stop) ---
  // Fills `slab` block by block in parallel with `policy` and its statistics snapshot, continuing from where the
  // last slab ended. With keep_end_state, records the env's state after the last step into slab.end_state. False
  // (slab incomplete) as soon as `stop` is seen.
  bool CollectSnapshot(const Policy& policy, uint32_t version, TrajectorySlab& slab, bool keep_end_state,
                       const std::atomic<bool>& stop);

  // --- the pool's hand-over and checkpoints (owner thread) ---
  // From now on the pool's driver owns the env; the resume point starts as the current state.
  void BeginPoolRun();
  // The state a slab ended on (written by CollectSnapshot with keep_end_state) becomes the resume point.
  void KeepResumePoint(const TrajectorySlab& slab);
  // Live storage before the pool runs (sync mode, or before the first async update: a loaded checkpoint lands
  // here), else the resume point.
  RolloutState CheckpointState();
  // The elliptical bonus the inline way shares (its Lambdas are checkpointed); nullptr when the bonus is off or
  // the pool's blocks own theirs (per block, restarting with every update in the multi-batch scope).
  EllipticalBonus* shared_bonus();

  engine::BatchedEnv& env() { return env_; }
  int64_t vector_steps() const { return vector_steps_; }
  // Bytes of the env's state columns, concatenated (TrajectorySlab's end_state).
  size_t env_state_bytes() const { return env_state_bytes_; }

 private:
  struct Block {
    int begin = 0, end = 0;
    PolicyStep step;
    nn::Matrix terminal_norm;   // [obs][n] normalized terminal obs of this step's timeouts
    std::vector<int> timeouts;  // block-local indices of truncated-not-terminated envs this step
    int bonus_group = 0;        // the bonus this block observes into, and its first env there
    int bonus_offset = 0;
  };
  struct BonusGroup {
    std::unique_ptr<EllipticalBonus> bonus;
    BonusSlots slots;
  };

  // The block step at row t of slab (see the top of this file).
  void ActAndStep(Block& b, nn::PackedParams weights, TrajectorySlab& slab, int t, uint64_t step, uint32_t version);
  // Observes the block's step-t obs into its bonus group, env by env in order; env k's phi(s) is
  // phi.latent(phi_col + k).
  void ObserveBonus(Block& b, TrajectorySlab& slab, int t, const PolicyStep& phi, int phi_col);
  // The inline way's rows: block steps, the shared bonus (unless the lane has it), VecNormalize, the timeouts'
  // bootstraps. With the lane, each row is published to it once its actions are in the slab.
  void StepRows(nn::PackedParams weights, uint32_t version, TrajectorySlab& slab, std::span<float> rewards);
  // The value lane's side (see the top): values and bonus of every row of `slab`, as the owner publishes them.
  void RunValueLane(nn::PackedParams weights, TrajectorySlab& slab);
  // Owner: wakes the lane if it sleeps (it then re-reads lane_rows_).
  void WakeLane();
  // V(normalized terminal obs) for the block's timeouts of step t, into slab.bootstrap_value.
  void BootstrapTimeouts(Block& b, nn::PackedParams weights, const ObsNormalization& norm, TrajectorySlab& slab, int t);
  // V(last obs) for the block's envs; the env's own obs and the pending episode starts move to the slab's end.
  void FinishSlab(Block& b, nn::PackedParams weights, TrajectorySlab& slab);
  // One block's whole slab in the pool way.
  void FillBlock(Block& b, const Policy& policy, uint32_t version, TrajectorySlab& slab, uint64_t step0,
                 const std::atomic<bool>& stop);
  // Every env begins its next episode; VecNormalize::OnReset normalizes the obs into norm_obs_out.
  void ResetToNextEpisode(float* norm_obs_out);
  // raw obs rows -> float32, VecNormalize.OnStep over all envs for the step whose results sit in row `row` of
  // `slab` (next raw obs in next_raw): normalized obs -> next_norm, scaled rewards -> rewards.
  void NormalizeStep(const TrajectorySlab& slab, size_t row, const uint8_t* next_raw, float* next_norm,
                     float* rewards);
  template <typename F>
  void ForEachBlock(F&& f);

  const Config& cfg_;
  const nn::ActorCritic& net_;
  VecNormalize& vecnorm_;
  engine::BatchedEnv env_;
  int64_t vector_steps_ = 0;
  std::vector<Block> blocks_;
  std::vector<BonusGroup> bonus_groups_;  // empty unless oppo.bonus = "elliptical"
  bool blocks_own_bonus_ = false;          // async mode: one bonus group per block

  // The value lane (see the top): its own inference buffers, and the owner's progress through the slab: rows
  // published so far, or kLaneAborted when the owner's loop ended early (an exception), so the lane stops waiting;
  // the row count the sleeping lane wants to be woken at; and the word it sleeps on.
  static constexpr int kLaneAborted = -1;
  bool value_lane_ = false;
  int lane_rows_per_pass_ = 1;
  PolicyStep lane_step_;
  alignas(64) std::atomic<int> lane_rows_{0};
  alignas(64) std::atomic<int> lane_wake_at_{1};
  std::atomic<uint32_t> lane_signal_{0};  // bumped by the owner for each wake-up (WakeLane)

  std::vector<float> current_obs_;       // [n_envs][obs] normalized obs the next action is chosen from (inline)
  std::vector<uint8_t> episode_starts_;  // [n_envs], each block's slice owned by that block during a slab
  std::vector<float> raw_obs_f_;         // [n_envs][obs] engine obs as float32
  std::vector<float> raw_rewards_f_;     // [n_envs]
  std::vector<uint8_t> dones_;           // [n_envs]
  std::vector<engine::StateColumn> columns_;  // the env's state columns (stable spans into its storage)
  size_t env_state_bytes_ = 0;

  // The resume point the owner checkpoints while the pool runs.
  bool pool_running_ = false;
  std::vector<std::byte> resume_env_;
  std::vector<float> resume_obs_;
  std::vector<uint8_t> resume_starts_;
  int64_t resume_vector_steps_ = 0;

  // run.loop = "study" only: a one-step slab for ActAndStep, the collection loop's obs, all env indices.
  std::unique_ptr<TrajectorySlab> study_step_;
  std::unique_ptr<engine::WorkerTeam> team_;  // the inline way's loop per vector step, as BatchedEnv::Step's
  std::vector<float> study_obs_, study_rewards_;
  std::vector<int> all_envs_;
};

}  // namespace gridppo::ppo
