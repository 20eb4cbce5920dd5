// Actor pool: driver thread -> Rollout::CollectSnapshot -> trajectory slabs, with the policy taken at fixed lag.
#include "ppo/actor_pool.h"
#include "engine/check.h"

#include <algorithm>

namespace gridppo::ppo {

namespace {
// The learner holds K slabs while the actors run at most L updates ahead.
int RingSize(const Config& cfg) { return (cfg.run.max_policy_lag + 1) * cfg.oppo.multi_batch; }
}  // namespace

ActorPool::ActorPool(const Config& cfg, Rollout& rollout, const Policy& prototype)
    : cfg_(cfg),
      rollout_(rollout),
      ring_(RingSize(cfg), /*writers=*/1,
            SlabSchema{.n_steps = cfg.ppo.n_steps,
                       .n_envs = cfg.env.n_envs,
                       .obs_size = cfg.env.ObsSize(),
                       .env_state_bytes = rollout.env_state_bytes()}),
      store_(prototype, /*max_readers=*/1) {
  GRIDPPO_CHECK(cfg.run.max_policy_lag >= 1, "actor pool with a policy lag below 1");
}

ActorPool::~ActorPool() { Stop(); }

void ActorPool::Start(uint32_t first_update, const Policy& policy) {
  GRIDPPO_CHECK(!driver_.joinable(), "actor pool started twice");
  first_update_ = first_update;
  rollout_.BeginPoolRun();
  gate_.store(static_cast<uint64_t>(first_update) << 1, std::memory_order_relaxed);
  store_.Publish(policy, first_update);
  arena_ = std::make_unique<engine::WorkerArena>(engine::AllowedParallelism() - 1);
  driver_ = std::thread([this] { arena_->Execute([this] { DriverLoop(); }); });
}

bool ActorPool::Publish(const Policy& policy, uint32_t version) {
  GRIDPPO_CHECK(version > first_update_, "publish of a stale policy");
  const uint64_t needed = static_cast<uint64_t>(version) + static_cast<uint64_t>(lag());
  uint64_t w = gate_.load(std::memory_order_acquire);
  while (!(w & 1) && (w >> 1) < needed) {
    gate_.wait(w, std::memory_order_acquire);
    w = gate_.load(std::memory_order_acquire);
  }
  if (w & 1) return false;
  store_.Publish(policy, version);
  return true;
}

TrajectorySlab* ActorPool::Acquire(int64_t update, int k) { return ring_.Acquire(SlabSequence(update, k)); }

void ActorPool::Release(int64_t update, int k) { ring_.Release(SlabSequence(update, k)); }

void ActorPool::RequestStop() {
  stop_.store(true, std::memory_order_release);
  ring_.Stop();
  store_.Stop();
  gate_.fetch_or(1, std::memory_order_acq_rel);
  gate_.notify_all();
}

void ActorPool::Stop() {
  RequestStop();
  if (driver_.joinable()) driver_.join();
}

void ActorPool::DriverLoop() {
  const int multi_batch = cfg_.oppo.multi_batch;
  for (int64_t u = first_update_;; ++u) {
    const int64_t want = std::max(first_update_, u - lag());
    if (!store_.WaitForVersion(static_cast<uint32_t>(want))) return;
    PolicyStore::Snapshot snap = store_.Acquire();
    // Publish(w) waits for this update's acquisition when w would be too new, so the latest is exactly `want`.
    GRIDPPO_CHECK(snap && snap.version() == static_cast<uint32_t>(want),
                  "actors would act with a policy of the wrong version");
    uint64_t w = gate_.load(std::memory_order_relaxed);
    while (!gate_.compare_exchange_weak(w, (static_cast<uint64_t>(u + 1) << 1) | (w & 1), std::memory_order_acq_rel,
                                        std::memory_order_relaxed)) {
    }
    gate_.notify_all();
    rollout_.BeginUpdate();
    for (int k = 0; k < multi_batch; ++k) {
      const uint64_t seq = SlabSequence(u, k);
      // The driver, not a TBB worker, waits for the slot to be free, so no worker ever blocks.
      TrajectorySlab* slab = ring_.BeginWrite(seq);
      if (slab == nullptr) return;
      if (!rollout_.CollectSnapshot(*snap, snap.version(), *slab, k + 1 == multi_batch, stop_)) return;
      ring_.EndWrite(seq);
    }
  }
}

}  // namespace gridppo::ppo
