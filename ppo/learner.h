// The PPO/OPPO+ learner, on one thread. One update reads top to bottom in the order things happen (CleanRL's):
//
//   rollout: K trajectory slabs collected with the policy held fixed (sync actor or async actor pool)
//            async: VecNormalize replayed from the slabs' raw obs and rewards, row by row in SB3's order
//   rewards: VecNormalize-scaled reward (+ timeout bootstrap) -> OPPO+ reward transforms
//   GAE(lambda) per slab -> advantages, returns = advantages + values
//   flatten: the K * n_steps * n_envs transitions are one index space
//   n_epochs x minibatches: clipped surrogate, value loss, entropy, global grad clip, Adam; optional KL stop
//   diagnostics: SB3's logger keys (train/approx_kl, train/clip_fraction, ..., time/fps) -> ProgressLogger
//
// Example:
//   gridppo::ppo::Learner learner(gridppo::ppo::LoadConfig("phase1", std::nullopt, {}));
//   while (!learner.Done()) learner.RunUpdate();
//
// Modes, over one Rollout (ppo/rollout.h) and its one env. sync: this thread runs the rollout inline with the current
// weights (lag 0), SB3's alternation. async (ppo/actor_pool.h): the actor pool drives the same rollout and fills the
// slabs of update u with policy version max(u0, u - L) while this thread trains, L = run.max_policy_lag >= 1, u0 the
// update the pool started at; the learner publishes its Policy (weights + obs statistics) after each update. The
// fixed lag keeps async runs deterministic for a seed whatever the thread count.
// Checkpoints in async mode hold the learner's state (weights, Adam, VecNormalize, counters, episodes, q_reward) and
// the env as it stood at the end of the last trained update (the resume point its last slab carries), not where the
// actors are (they run ahead); the pool's per-block bonus Lambdas are not saved (in the multi-batch scope they restart
// with every update anyway). An async resume restarts the actors there with lag 0 for its first L updates: it
// continues training but is not bit-exact. Sync resume is bit-exact.
//
// Data-parallel (a Communicator of R > 1 ranks, DD-PPO's pattern): each rank runs this learner over its slice of
// env.n_envs (ppo/rank_slice.h), keyed by the global env indices. VecNormalize (and the OPPO+ reward statistics)
// merge every batch over the ranks before they update (ppo/rank_moments.h). Every rank draws the same global
// permutation of the K * n_steps * n_envs transitions and takes the columns of each minibatch that live on it; the
// advantages are normalized with the whole minibatch's mean and std, and the ranks' gradients and loss sums are
// added in rank order (Communicator::AllreduceSum), so clipping, Adam and the schedules run identically everywhere
// and every rank holds the same parameters. Collectives make RunUpdate one: every rank calls it in step. A stop
// request is honoured between updates only (ppo/trainer.h agrees on it over the ranks). Rank 0's episode window
// holds every rank's episodes, in the order one process would see them; the others' stays empty.
//
// Threading: every method is for the one learner thread, except RequestStop (any thread). RunUpdate uses TBB workers
// for the rollout internally; in async mode the actor pool runs on its own driver thread plus TBB workers.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "nn/actor_critic.h"
#include "nn/adam.h"
#include "ppo/actor_pool.h"
#include "ppo/communicator.h"
#include "ppo/config.h"
#include "ppo/loss.h"
#include "ppo/policy.h"
#include "ppo/progress_logger.h"
#include "ppo/rank_moments.h"
#include "ppo/rank_slice.h"
#include "ppo/reward_scaling.h"
#include "ppo/rollout.h"
#include "ppo/trajectory_slab.h"
#include "ppo/vec_normalize.h"

namespace gridppo::ppo {

class StateRegistry;

// Wall-clock split of the work so far, in seconds.
struct TimeSplit {
  double rollout = 0;
  double gae = 0;
  double update = 0;
  double total() const { return rollout + gae + update; }
};

// The gradient allreduce of a data-parallel learner, over the run so far (this session).
struct AllreduceStats {
  int64_t minibatches = 0;
  double seconds = 0;     // wall time inside the minibatch collectives (advantage moments, gradient + loss sums)
  double gradient_seconds = 0;  // of which the gradient's sum alone
  int64_t bytes = 0;      // bytes this rank sent in them
};

// The SB3 logger keys the learner records, in progress.csv column order.
const std::vector<std::string>& LearnerLogKeys();

// Maps the config's policy section onto the network's config (obs width from the env's view size).
nn::ActorCriticConfig PolicyConfig(const Config& cfg);

// Everything a Learner of `cfg` on `ranks` ranks would refuse before it allocates, without allocating: the config's
// own rules, the split over the ranks (ppo/rank_slice.h), the async ring's lag, and one rank's rollout storage against
// the free memory (ppo/memory_budget.h). Throws ConfigError naming the key and value. The Learner's constructor runs
// exactly this, so a front-end that calls it first refuses a run before it touches the run directory (a --force
// that would otherwise have replaced the old run already).
void CheckTrainable(const Config& cfg, int ranks);

class Learner {
 public:
  // Throws ConfigError for run.mode = "async" with run.max_policy_lag < 1, and for what SliceOf refuses when comm
  // has more than one rank. comm: the data-parallel ranks (nullptr or one rank: a single process); it must outlive
  // the learner.
  explicit Learner(const Config& cfg, Communicator* comm = nullptr);
  // Stops the actor pool (async) and joins its threads.
  ~Learner();
  Learner(const Learner&) = delete;
  Learner& operator=(const Learner&) = delete;

  // The run's config (env.n_envs over all ranks), and the slice of it this rank steps.
  const Config& config() const { return cfg_; }
  const RankSlice& slice() const { return slice_; }
  // The data-parallel ranks, or nullptr in a single process.
  Communicator* communicator() const { return comm_; }
  const AllreduceStats& allreduce_stats() const { return allreduce_; }
  // The first minibatch's gradient of the last update (summed over ranks), before clipping: what the data-parallel
  // numerics test compares across rank counts.
  const std::vector<float>& first_minibatch_gradient() const { return first_grad_; }
  bool Done() const { return update_ >= num_updates_; }
  // One PPO update (K rollouts, GAE, epochs); records diagnostics into the logger if one is attached. After
  // RequestStop it returns early without counting the update (async mode). Throws std::logic_error once Done().
  void RunUpdate();
  // Any thread: makes a running or later RunUpdate return as soon as it can and wakes every actor (async mode).
  void RequestStop();
  bool stop_requested() const { return stop_requested_.load(std::memory_order_acquire); }

  void set_logger(ProgressLogger* logger) { logger_ = logger; }
  // Diagnostics of the last update, by SB3 key (a superset of what goes to the logger).
  const std::map<std::string, double>& diagnostics() const { return diagnostics_; }

  int64_t update() const { return update_; }
  int64_t num_updates() const { return num_updates_; }
  int64_t num_timesteps() const { return num_timesteps_; }
  int64_t n_gradient_epochs() const { return n_epochs_done_; }
  const TimeSplit& time_split() const { return time_; }
  // Wall-clock training time of the run so far, over every session (the run loop sets it; checkpoints keep it).
  double train_seconds() const { return train_seconds_; }
  void set_train_seconds(double s) { train_seconds_ = s; }
  // max |ratio - 1| over the first minibatch of the last update: 0 exactly when the rollout's and the update's
  // forward passes agree bit for bit (they must: the policy has not changed yet).
  double first_minibatch_ratio_deviation() const { return first_ratio_dev_; }
  // The input rows the last update's passes ran on (nn/input_rows.h): the rows nonzero in some obs of its slabs.
  const nn::InputRows& input_rows() const { return input_rows_; }

  nn::ActorCritic& net() { return net_; }
  const nn::ActorCritic& net() const { return net_; }
  const VecNormalize& vecnorm() const { return vecnorm_; }
  Rollout& rollout() { return rollout_; }
  const EpisodeInfoBuffer& episodes() const { return episodes_; }
  // The K slabs of the last update (their policy_version column records the behaviour policy). Sync mode only: in
  // async mode they have been handed back to the actors.
  const TrajectorySlab& slab(int k) const { return *slabs_[k]; }
  // Lowest and highest policy_version over every transition of the last update.
  uint32_t policy_version_min() const { return version_min_; }
  uint32_t policy_version_max() const { return version_max_; }
  ActorPool* actor_pool() { return pool_.get(); }
  size_t update_size() const { return samples_; }  // over all ranks

 private:
  // The one list of the learner's state tensors (ppo/checkpoint.h) reads and writes its components directly, so
  // that none of them needs a mutable accessor.
  friend StateRegistry LearnerState(Learner& learner);
  // Checkpoint restore of the counters.
  void RestoreCounters(int64_t update, int64_t num_timesteps, int64_t n_epochs_done);
  void RestoreTimes(double train_seconds, const TimeSplit& split) {
    train_seconds_ = train_seconds;
    time_ = split;
  }

  // Fills cur_ with K slabs and rewards_ with the VecNormalize-scaled rewards; false if stopped (async).
  void CollectSync();
  bool CollectAsync();
  void StartActorPool();
  // Finished episodes, the policy versions and the lag of the K slabs in cur_.
  void RecordSlabStats();
  void ComputeAdvantages();
  void TrainEpochs(double lr);
  // The update's obs in the form the net trains on, from the K slabs in cur_: input_rows_ (every row when the net
  // cannot skip any), and live_obs_ when it skips some or takes pair words.
  void PrepareTrainingObs();
  // Only where skipping leaves every bit as it was (nn::kInputRowsExact): results never depend on it.
  bool SkipsInputRows() const { return net_.CanSkipInputRows() && nn::kInputRowsExact; }
  // bf16: the obs are rounded and paired once per update instead of in every pass over them (the same bits).
  bool PairsObs() const { return net_.CanPairObs(); }
  // One minibatch's columns, gathered from the slabs. There are two: while the policy branch's loss terms run, the
  // value branch's thread gathers the next minibatch into the other one (PpoLoss's side task).
  struct MinibatchColumns {
    nn::Matrix obs;     // [obs_size x b] of storage; the first m columns of obs_rows floats each, contiguous
    int obs_rows = 0;   // floats per column: the net's TrainingObsRows()
    std::vector<int32_t> actions;
    std::vector<float> old_log_prob, old_values, advantages, returns;
    int m = 0;  // columns gathered
    void Resize(int obs_size, int b);
    PpoMinibatch View() const;
  };
  // The minibatch columns among indices[0..n) that live on this rank (all of them in one process), into out.m.
  void GatherMinibatch(const int32_t* indices, int n, MinibatchColumns& out);
  // Data-parallel: this rank's columns of a minibatch of b -> the whole minibatch's loss and gradient.
  PpoLossStats ComputeAcrossRanks(const PpoMinibatch& mine, int b);
  // Rank 0 adds every rank's finished episodes of cur_ in (slab, step, global env) order.
  void GatherEpisodes();
  double GlobalExplainedVariance(const std::vector<float>& values) const;
  void RecordDiagnostics(double lr, double seconds_this_update);

  Communicator* comm_;  // nullptr unless data-parallel (more than one rank)
  RankSlice slice_;
  Config cfg_;
  Config rank_cfg_;  // cfg_ with env.n_envs = this rank's slice: what the rollout and per-env state are sized by
  int64_t num_updates_;
  size_t samples_;        // K * n_steps * n_envs over all ranks: the permutation's index space
  size_t local_samples_;  // this rank's share

  nn::ActorCritic net_;
  nn::Adam adam_;
  VecNormalize vecnorm_;
  Rollout rollout_;
  Policy policy_;  // the current weights and statistics, as the rollout acts with them
  PpoLoss loss_;
  RewardScaler reward_scaler_;
  std::vector<float> q_;  // [n_envs] running q_reward
  EpisodeInfoBuffer episodes_;
  ProgressLogger* logger_ = nullptr;

  std::vector<std::unique_ptr<TrajectorySlab>> slabs_;  // K slabs of one update (sync mode)
  std::vector<TrajectorySlab*> cur_;                    // the K slabs being trained on (either mode)
  // Async mode: the pool (started at the first RunUpdate, so a checkpoint can be loaded first) and VecNormalize
  // replay scratch.
  std::unique_ptr<ActorPool> pool_;
  std::vector<float> raw_obs_f_, raw_rewards_f_, norm_scratch_;
  std::vector<uint8_t> dones_;
  std::atomic<bool> stop_requested_{false};
  bool pool_started_ = false;
  uint32_t version_min_ = 0, version_max_ = 0;
  double lag_mean_ = 0, lag_max_ = 0;
  size_t truncated_ = 0;  // returns clamped by oppo.truncate in the last update
  // [K][n_steps][n_envs], the flattened index space of the update.
  std::vector<float> rewards_, advantages_, returns_;
  std::vector<int32_t> permutation_;
  // The input rows that are nonzero somewhere in the update's obs (cur_'s slabs): the minibatches hold those rows
  // only, and the net's training passes skip the others (nn/input_rows.h), with the same bits (SkipsInputRows).
  nn::InputRows input_rows_;
  // [local samples][net_.TrainingObsRows()]: the update's obs over the live rows, or in bf16 pair words
  // (nn::ConvertToPairWords), in sample order (PrepareTrainingObs). The minibatches gather from it: a random column
  // is then one contiguous copy of the live rows, against scalar picks over the slab's whole column, whose cache
  // misses dominated the gather; pair words halve the bytes, and the passes no longer convert the obs (10 epochs
  // each converted every obs twice per branch, in the forward and in dW).
  std::vector<float> live_obs_;
  // Minibatch gather buffers: the current one, and the next one the side task fills.
  MinibatchColumns mb_[2];
  std::function<void()> gather_next_;  // gathers next_indices_ into mb_[next_buffer_]
  const int32_t* next_indices_ = nullptr;
  int next_buffer_ = 1;
  // Data-parallel scratch: the advantage moments, the episode records.
  std::unique_ptr<RankMoments> adv_moments_, study_bonus_moments_;
  std::vector<unsigned char> episodes_mine_, episodes_all_;
  AllreduceStats allreduce_;
  std::vector<float> first_grad_;

  int64_t update_ = 0;
  int64_t num_timesteps_ = 0;
  int64_t n_epochs_done_ = 0;  // SB3's train/n_updates
  TimeSplit time_;
  double train_seconds_ = 0;
  std::chrono::steady_clock::time_point start_time_;
  int64_t start_timesteps_ = 0;

  // Per-update diagnostics accumulators.
  std::vector<float> pg_losses_, value_losses_, entropy_losses_, clip_fractions_, approx_kls_last_epoch_;
  float last_loss_ = 0;
  double first_ratio_dev_ = 0;
  std::map<std::string, double> diagnostics_;
};

}  // namespace gridppo::ppo
