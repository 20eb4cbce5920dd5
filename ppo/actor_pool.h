// The asynchronous actors: a driver thread that runs the learner's Rollout, the pool way, into a ring of trajectory
// slabs while the learner trains.
//
//   learner: Publish(Policy: packed weights + obs statistics snapshot, version) --PolicyStore--> driver
//   driver:  update u: WaitForVersion(max(u0, u - L)) -> Acquire -> per slab: BeginWrite ->
//            Rollout::CollectSnapshot (TBB, one task per env block; the last slab of u also records the env's state)
//            -> EndWrite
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
// A published version is a Policy: the network's packed weights (packed once, by the learner, not by every actor)
// and a snapshot of VecNormalize's obs statistics, applied by the one obs normalization (ppo/obs_normalization.h).
// The actors do not share VecNormalize with the learner, which replays the statistics in SB3's order from the slabs'
// raw obs.
//
// One env: the pool drives the learner's Rollout, so sync and async step the same env through the same block step
// (ppo/rollout.h), and nothing is handed over or copied when the pool starts. The last slab of each update carries
// the env's state after it, which the learner keeps as the resume point it checkpoints.
//
// Elliptical bonus: in this mode each env block owns its EllipticalBonus, so no block waits for another. In the
// multi-batch scope a block's single Lambda sees the block's envs in time order and restarts at each update (sync
// mode shares one Lambda across all envs); in the episode scope each env has its own Lambda, reset at its episode
// start (as in sync mode).
//
// Cores: the learner trains on its own thread, so the actors run in a worker arena (engine/parallel_for.h) of
// (allowed parallelism - 1) slots (at least 1): actors and learner together use the cores without oversubscribing
// them.
//
// Threading: construct, Start, Publish, Acquire and Release from the one learner (owner) thread; RequestStop from any
// thread at any moment; Stop (RequestStop + join, within 1 s from any state) and the destructor from the owner.
// Between Start and Stop the driver owns the Rollout (see Rollout's contract).
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>

#include "engine/parallel_for.h"
#include "engine/slot_ring.h"
#include "ppo/config.h"
#include "ppo/policy.h"
#include "ppo/policy_store.h"
#include "ppo/rollout.h"
#include "ppo/trajectory_slab.h"

namespace gridppo::ppo {

using PolicyStore = VersionedStore<Policy>;

class ActorPool {
 public:
  // Sizes the ring and the store; no thread runs yet. `rollout` is the learner's, `prototype` any policy of the
  // network (it sizes the store's slots); both, and cfg, must outlive the pool.
  ActorPool(const Config& cfg, Rollout& rollout, const Policy& prototype);
  ~ActorPool();
  ActorPool(const ActorPool&) = delete;
  ActorPool& operator=(const ActorPool&) = delete;

  // Publishes `policy` as version `first_update` and starts the driver at update `first_update`, on the rollout as
  // it stands (fresh, or a loaded checkpoint). Call once.
  void Start(uint32_t first_update, const Policy& policy);
  // Publishes version `version` (> first_update, in order) once the actors have taken the policy for update
  // version + L - 1. False if stopped first.
  bool Publish(const Policy& policy, uint32_t version);
  // Slab k (of K) of update `update`; waits until it is full. nullptr once stopped. The last slab of an update
  // carries the env's state after it (end_state).
  TrajectorySlab* Acquire(int64_t update, int k);
  void Release(int64_t update, int k);

  // Wakes every waiter on every side; the driver and the blocks finish within a step. Idempotent, any thread.
  void RequestStop();
  // RequestStop, then joins the driver. Owner thread.
  void Stop();
  bool stopped() const { return ring_.stopped(); }

  int lag() const { return cfg_.run.max_policy_lag; }
  int ring_size() const { return ring_.ring_size(); }
  // Updates whose policy the driver has taken so far (first_update + count); for tests.
  int64_t acquired_updates() const { return static_cast<int64_t>(gate_.load(std::memory_order_acquire) >> 1); }

 private:
  void DriverLoop();
  uint64_t SlabSequence(int64_t update, int k) const {
    return static_cast<uint64_t>(update - first_update_) * cfg_.oppo.multi_batch + k;
  }

  const Config& cfg_;
  Rollout& rollout_;
  engine::SlotRing<TrajectorySlab> ring_;
  PolicyStore store_;
  std::atomic<bool> stop_{false};

  int64_t first_update_ = 0;
  // (updates whose policy the driver has taken << 1) | stopped: one word so that Stop wakes Publish.
  std::atomic<uint64_t> gate_{0};
  std::unique_ptr<engine::WorkerArena> arena_;
  std::thread driver_;
};

}  // namespace gridppo::ppo
