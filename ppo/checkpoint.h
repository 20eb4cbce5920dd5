// Learner checkpoints: the whole state of a run -> one safetensors file -> a learner that continues bit-exactly, or
// (LoadPolicy) just the policy and its statistics, for evaluation, rendering and a Python policy.
//
// Tensors (all little-endian; names are stable and documented in the README):
//   <SB3 parameter names>                     F32  the policy (mlp_extractor.policy_net.0.weight, ..., value_net.bias)
//   adam.exp_avg.<name>, adam.exp_avg_sq.<name> F32 Adam moments; adam.step I64 [1]
//   vecnorm.obs_mean/obs_var F64 [obs], vecnorm.obs_count F64 [1], vecnorm.ret_mean/ret_var/ret_count F64 [1],
//   vecnorm.returns F64 [n_envs]
//   env.<column> U8 [bytes]                   every engine state column (walls, agent, step counts, episode RNG)
//   rollout.obs F32 [n_envs, obs], rollout.episode_starts U8 [n_envs], rollout.vector_steps I64 [1]
//   learner.counters I64 [3] = update, num_timesteps, gradient epochs (train/n_updates)
//   episodes.returns F64 [k], episodes.lengths I32 [k]   the last-100-episodes window
//   oppo.reward_rms F64 [3] (mean, var, count of the OPPO+ reward scaler), oppo.q_reward F32 [n_envs],
//   oppo.bonus_inverse F64 [slots, d, d] (only with the elliptical bonus, in sync mode; async actors own theirs)
//   run.identity I64 [2] = config hash, seed: which run the state belongs to (RunIdentity below)
//   learner.seconds F64 [4] = wall-clock training time, rollout, GAE, update, cumulative over resumes
// __metadata__: "config" = the effective config as TOML, "policy" = the network config as JSON, "gridppo" = format.
//
// Every random stream is counter-based (keyed by seed, update, vector step), so the counters above are the RNG state.
// Async mode (run.mode = "async", lag L): the env columns are the resume point the last trained update's final slab
// carried, not where the actors had run to. Not saved: the slabs in flight and the policies of versions r-L .. r-1
// that collected them. A resume from update r therefore replays updates r .. r+L-1 on slabs collected with version r
// (lag 0) and later updates u with u - L: deterministic (the same checkpoint resumes to the same bytes), not the
// uninterrupted run (tests/ppo/actor_pool_test.cc pins this). Sync resume is bit-exact.
//
// Loading checks every tensor's dtype and shape, every value's domain (the engine state through
// engine::FindStateError, counters non-negative, flags 0/1) and, before any of that, the CRC over header and payload;
// anything wrong is refused naming the tensor, the env index and the value, before anything is restored.
// The list lives in one place, LearnerState (ppo/state_registry.h): saving and loading are one loop over it.
// Threading: call from the learner thread while the learner is idle.
#pragma once

#include <cstdint>
#include <span>
#include <string>

#include "ppo/config.h"
#include "ppo/learner.h"
#include "ppo/state_registry.h"

namespace gridppo::ppo {

inline constexpr const char* kCheckpointFormat = "gridppo-checkpoint-2";
// Metadata of a data-parallel run's checkpoint: how many ranks wrote it (absent: one process). Its per-env tensors
// hold every rank's envs in rank order, so the file reads as one process's with all the envs (eval, render).
inline constexpr const char* kRanksMetadata = "data_parallel_ranks";

// The one list of a learner's state tensors (the names above) over its live components: SaveCheckpoint writes it,
// LoadCheckpoint reads it back. Build it right before use: value entries snapshot their state when written.
StateRegistry LearnerState(Learner& learner);

// Which run a checkpoint belongs to: a hash of its config (FNV-1a 64 of the TOML of every key but the two a
// resumed run may differ in without being another run: run.threads, which does not change results, and
// run.total_timesteps, which a resume may raise to train on; ppo.lr and ppo.lr_floor enter as they were before the
// ppo.lr_rollbacks halvings of --on-nonfinite=rollback) and its seed. Resume refuses a checkpoint whose identity is not its run
// directory's config.toml's, or which is past the config's budget.
struct RunIdentity {
  std::uint64_t config_hash = 0;
  std::int64_t seed = 0;
  bool operator==(const RunIdentity&) const = default;
};
RunIdentity IdentityOf(const Config& cfg);
// FNV-1a 64 of some bytes: the hash of run identities, and of the parameters data-parallel ranks compare.
std::uint64_t Fnv1a64(std::span<const unsigned char> bytes);
// "config hash 0123456789abcdef, seed 1"
std::string Describe(const RunIdentity& id);

// What a run's checks need from a checkpoint without building a learner: whose it is and how far it got.
struct CheckpointProgress {
  RunIdentity identity;
  std::int64_t update = 0;
  std::int64_t timesteps = 0;
  double train_seconds = 0;  // cumulative wall-clock training time
};
// Throws nn::CheckpointError for a bad or foreign file (and for one without run.identity, from an older gridppo).
CheckpointProgress ReadCheckpointProgress(const std::string& path);

// A checkpoint's run state as bytes: every metadata entry and tensor, except the wall-clock times (learner.seconds'
// values) and the CRC that covers them. Two runs are bit-identical when these are equal: what the determinism and
// "a resume is bit-exact" tests compare. Throws nn::CheckpointError for a bad file.
std::string RunStateBytes(const std::string& path);

// Atomic (temp file, fsync, rename): a crash leaves the previous file intact. A data-parallel learner's save is a
// collective: every rank's per-env state is gathered on rank 0, which alone writes the file.
void SaveCheckpoint(const std::string& path, Learner& learner);
// The config stored in a checkpoint (throws nn::CheckpointError for a bad file, ConfigError for a bad config).
Config CheckpointConfig(const std::string& path);
// What evaluation, rendering and a Python policy need from a checkpoint: the run's config, the network with its
// weights, and the normalization statistics (to be used frozen). No env, optimizer or rollout is built.
struct LoadedPolicy {
  Config config;
  nn::ActorCritic net;
  VecNormalize vecnorm;
};
// Throws nn::CheckpointError (a bad or foreign file, a tensor of the wrong shape), ConfigError (a bad config).
LoadedPolicy LoadPolicy(const std::string& path);

// Restores every piece of state into a learner built from the same config; throws nn::CheckpointError naming the
// file and the tensor on any mismatch, leaving the learner unusable only if it throws mid-way (callers rebuild).
// Data-parallel: a collective; rank 0 reads the file and sends it, each rank restores its slice. A checkpoint is
// refused unless it was written on as many ranks as the learner has (metadata kRanksMetadata).
void LoadCheckpoint(const std::string& path, Learner& learner);

}  // namespace gridppo::ppo
