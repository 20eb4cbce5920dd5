// The asynchronous actors: a driver thread and TBB block tasks that fill trajectory slabs while the learner trains.
//
//   learner: Publish(params + obs-normalization snapshot, version) --PolicyStore--> driver (once per update)
//   driver:  update u: WaitForVersion(max(u0, u - L)) -> Acquire -> per slab: BeginBlock -> parallel_for(blocks)
//   block:   n_steps x [normalize (snapshot) -> Infer -> sample -> log-prob -> StepBlock into the slab's columns
//            -> timeout bootstrap V(terminal obs) -> elliptical bonus] -> V(last obs) -> EndBlock
//   learner: Acquire(u, k) ... Release(u, k)
//
// Fixed policy lag, for determinism. The slabs of update u are always collected with exactly policy version
// max(u0, u - L), where L = run.max_policy_lag >= 1, u0 the update the pool started at (0 for a fresh run) and version
// v the weights after v updates. This deviates from "the newest published policy" on purpose: with "newest" the
// version an actor sees depends on timing, so results would change with the thread count and the machine load. Here
// actors wait for version u - L, and Publish(w) waits until the actors have taken the policy for update w + L - 1,
// so they never see a version newer than the lag prescribes. With L = 1 the actors fill update u + 1 while the learner
// trains on update u: the lag is exactly 1 after the first update. The ring holds (L + 1) * K slabs (K =
// oppo.multi_batch): the learner's K plus L updates the actors may run ahead.
//
// Payload of a published version (PolicyPayloadSize floats): the network's packed weights (ActorCritic::Pack, so
// that each version is packed once, by the learner, not by every actor), then the obs normalization
// snapshot, obs_size float means and obs_size float 1/sqrt(var + eps). Actors normalize as
// clip((x - mean) * inv_std, +-clip_obs) in float32 (identity when norm.norm_obs is off): they do not share
// VecNormalize with the learner, which replays the statistics in SB3's order from the slabs' raw obs.
//
// Elliptical bonus: each env block owns its EllipticalBonus, so no block waits for another. In the multi-batch scope a
// block's single Lambda sees the block's envs in time order and restarts at each update (sync mode shares one Lambda
// across all envs); in the episode scope each env has its own Lambda, reset at its episode start (as in sync mode).
//
// Cores: the learner trains on its own thread, so the actors run in a TBB arena of (allowed parallelism - 1) slots
// (at least 1): actors and learner together use the cores without oversubscribing them.
//
// Threading: construct, Start, Publish, Acquire and Release from the one learner (owner) thread; RequestStop from any
// thread at any moment; Stop (RequestStop + join, within 1 s from any state) and the destructor from the owner.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <span>
#include <thread>
#include <vector>

#include <tbb/task_arena.h>

#include "engine/batched_env.h"
#include "engine/trajectory_buffer.h"
#include "nn/actor_critic.h"
#include "ppo/config.h"
#include "ppo/elliptical_bonus.h"
#include "ppo/policy_step.h"
#include "ppo/policy_store.h"
#include "ppo/vec_normalize.h"

namespace gridppo::ppo {

// Floats in one published version: params, obs means, obs inverse stds.
size_t PolicyPayloadSize(const nn::ActorCritic& net);
// Writes net.Pack(params) and vecnorm's current obs statistics into `out` (PolicyPayloadSize floats).
void WritePolicyPayload(const nn::ActorCritic& net, std::span<const float> params, const VecNormalize& vecnorm,
                        std::span<float> out);

class ActorPool {
 public:
  // Builds the envs (cfg.env, cfg.env.n_envs, cfg.run.seed), the ring and the store; no thread runs yet. `net` gives
  // the architecture only (weights come from the payloads) and must outlive the pool.
  ActorPool(const Config& cfg, const nn::ActorCritic& net);
  ~ActorPool();
  ActorPool(const ActorPool&) = delete;
  ActorPool& operator=(const ActorPool&) = delete;

  // Before Start the owner may overwrite the env state (env().StateColumns()) and the episode-start flags.
  engine::BatchedEnv& env() { return env_; }
  std::span<uint8_t> episode_starts() { return episode_starts_; }

  // Publishes `payload` as version `first_update` and starts the driver at update `first_update`; action sampling is
  // keyed from vector step `vector_steps` on. Call once.
  void Start(uint32_t first_update, int64_t vector_steps, std::span<const float> payload);
  // Publishes version `version` (> first_update, in order) once the actors have taken the policy for update
  // version + L - 1. False if stopped first.
  bool Publish(std::span<const float> payload, uint32_t version);
  // Slab k (of K) of update `update`; waits until it is full. nullptr once stopped.
  engine::TrajectorySlab* Acquire(int64_t update, int k);
  void Release(int64_t update, int k);

  // Wakes every waiter on every side; the driver and the blocks finish within a step. Idempotent, any thread.
  void RequestStop();
  // RequestStop, then joins the driver. Owner thread.
  void Stop();
  bool stopped() const { return buffer_.stopped(); }

  int lag() const { return lag_; }
  int ring_size() const { return buffer_.ring_size(); }
  // Updates whose policy the driver has taken so far (first_update + count); for tests.
  int64_t acquired_updates() const { return static_cast<int64_t>(gate_.load(std::memory_order_acquire) >> 1); }

 private:
  struct Block {
    int begin = 0, end = 0;
    PolicyStep step;
    nn::Matrix terminal_norm;
    std::vector<int> timeouts;  // block-local indices of truncated-not-terminated envs this step
    std::unique_ptr<EllipticalBonus> bonus;
    BonusSlots bonus_slots;
  };

  void DriverLoop();
  // One block's share of slab `seq`: all n_steps for envs [begin, end), then V(last obs); EndBlock.
  void FillBlock(Block& b, uint64_t seq, const float* payload, uint32_t version);
  void Normalize(const float* mean, const float* inv_std, const uint8_t* raw, float* out, int rows) const;
  uint64_t SlabSequence(int64_t update, int k) const {
    return static_cast<uint64_t>(update - first_update_) * multi_batch_ + k;
  }

  const Config& cfg_;
  const nn::ActorCritic& net_;
  int n_envs_, obs_size_, n_steps_, multi_batch_, lag_;
  bool norm_obs_;
  float clip_obs_;
  engine::BatchedEnv env_;
  engine::TrajectoryBuffer buffer_;
  PolicyStore store_;
  std::vector<Block> blocks_;
  std::vector<uint8_t> episode_starts_;  // [n_envs] owned by the env's block between slabs
  std::vector<uint8_t> current_raw_;     // [n_envs][obs] raw obs the next slab starts from, per block
  std::vector<uint8_t> terminal_raw_;    // [n_envs][obs] StepBlock's terminal obs, per block

  int64_t first_update_ = 0;
  int64_t vector_steps0_ = 0;
  // (updates whose policy the driver has taken << 1) | stopped: one word so that Stop wakes Publish.
  std::atomic<uint64_t> gate_{0};
  std::unique_ptr<tbb::task_arena> arena_;
  std::thread driver_;
};

}  // namespace gridppo::ppo
