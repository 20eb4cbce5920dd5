// Actor pool: driver thread -> TBB block tasks -> trajectory slabs, with the policy taken at fixed lag per update.
#include "ppo/actor_pool.h"
#include "engine/check.h"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cassert>
#include <cmath>
#include <cstring>

#include "engine/rng_domains.h"

namespace gridppo::ppo {

size_t PolicyPayloadSize(const nn::ActorCritic& net) {
  return net.packed_size() + 2 * static_cast<size_t>(net.config().obs_dim);
}

void WritePolicyPayload(const nn::ActorCritic& net, std::span<const float> params, const VecNormalize& vecnorm,
                        std::span<float> out) {
  const int dim = vecnorm.dim();
  GRIDPPO_CHECK(params.size() == net.num_params() && out.size() == PolicyPayloadSize(net),
                "policy payload of the wrong size");
  net.Pack(params.data(), out.data());
  float* mean = out.data() + net.packed_size();
  float* inv_std = mean + dim;
  for (int d = 0; d < dim; ++d) {
    mean[d] = static_cast<float>(vecnorm.obs_rms().mean()[d]);
    inv_std[d] = static_cast<float>(1.0 / std::sqrt(vecnorm.obs_rms().var()[d] + vecnorm.config().epsilon));
  }
}

namespace {
// The learner holds K slabs while the actors run at most L updates ahead.
int RingSize(const Config& cfg) { return (cfg.run.max_policy_lag + 1) * cfg.oppo.multi_batch; }

int NumBlocks(int n_envs, int block_size) { return (n_envs + block_size - 1) / block_size; }
}  // namespace

ActorPool::ActorPool(const Config& cfg, const nn::ActorCritic& net)
    : cfg_(cfg),
      net_(net),
      n_envs_(cfg.env.n_envs),
      obs_size_(cfg.env.ObsSize()),
      n_steps_(cfg.ppo.n_steps),
      multi_batch_(cfg.oppo.multi_batch),
      lag_(cfg.run.max_policy_lag),
      norm_obs_(cfg.norm.norm_obs),
      clip_obs_(static_cast<float>(cfg.norm.clip_obs)),
      env_(cfg.env, cfg.env.n_envs, static_cast<uint64_t>(cfg.run.seed)),
      buffer_(engine::SlabShape{.n_steps = cfg.ppo.n_steps,
                                .n_envs = cfg.env.n_envs,
                                .obs_size = cfg.env.ObsSize(),
                                .n_blocks = NumBlocks(cfg.env.n_envs, env_.block_size())},
              RingSize(cfg)),
      store_(PolicyPayloadSize(net), /*max_readers=*/1) {
  assert(lag_ >= 1);
  const int bs = env_.block_size();
  const int n_actions = net_.config().n_actions;
  const int phi_dim = cfg.policy.shared_trunk ? cfg.policy.pi.back() : cfg.policy.vf.back();
  for (int begin = 0; begin < n_envs_; begin += bs) {
    Block& b = blocks_.emplace_back();
    b.begin = begin;
    b.end = std::min(n_envs_, begin + bs);
    const int n = b.end - b.begin;
    b.step.Reserve(net_, n, cfg.oppo.bonus == BonusKind::kElliptical);
    b.terminal_norm.resize(obs_size_, n);
    b.timeouts.reserve(n);
    if (cfg.oppo.bonus == BonusKind::kElliptical) {
      b.bonus_slots = BonusLayout(cfg.oppo, n, n_actions);
      b.bonus = std::make_unique<EllipticalBonus>(phi_dim, cfg.oppo.bonus_lambda, b.bonus_slots.count());
    }
  }
  episode_starts_.assign(n_envs_, 1);
  current_raw_.resize(static_cast<size_t>(n_envs_) * obs_size_);
  terminal_raw_.resize(current_raw_.size());
}

ActorPool::~ActorPool() { Stop(); }

void ActorPool::Start(uint32_t first_update, int64_t vector_steps, std::span<const float> payload) {
  assert(!driver_.joinable() && payload.size() == store_.n_params());
  first_update_ = first_update;
  vector_steps0_ = vector_steps;
  std::copy(env_.obs().begin(), env_.obs().end(), current_raw_.begin());
  gate_.store(static_cast<uint64_t>(first_update) << 1, std::memory_order_relaxed);
  store_.Publish(payload.data(), first_update);
  const int allowed =
      static_cast<int>(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism));
  arena_ = std::make_unique<tbb::task_arena>(std::max(1, allowed - 1));
  driver_ = std::thread([this] { arena_->execute([this] { DriverLoop(); }); });
}

bool ActorPool::Publish(std::span<const float> payload, uint32_t version) {
  GRIDPPO_CHECK(payload.size() == store_.n_params() && version > first_update_,
                "publish of a wrong-sized or stale policy");
  const uint64_t needed = static_cast<uint64_t>(version) + static_cast<uint64_t>(lag_);
  uint64_t w = gate_.load(std::memory_order_acquire);
  while (!(w & 1) && (w >> 1) < needed) {
    gate_.wait(w, std::memory_order_acquire);
    w = gate_.load(std::memory_order_acquire);
  }
  if (w & 1) return false;
  store_.Publish(payload.data(), version);
  return true;
}

engine::TrajectorySlab* ActorPool::Acquire(int64_t update, int k) { return buffer_.Acquire(SlabSequence(update, k)); }

void ActorPool::Release(int64_t update, int k) { buffer_.Release(SlabSequence(update, k)); }

void ActorPool::RequestStop() {
  buffer_.Stop();
  store_.Stop();
  gate_.fetch_or(1, std::memory_order_acq_rel);
  gate_.notify_all();
}

void ActorPool::Stop() {
  RequestStop();
  if (driver_.joinable()) driver_.join();
}

void ActorPool::DriverLoop() {
  for (int64_t u = first_update_;; ++u) {
    const int64_t want = std::max(first_update_, u - lag_);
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
    if (cfg_.oppo.bonus == BonusKind::kElliptical && cfg_.oppo.bonus_scope == BonusScope::kMultiBatch) {
      for (Block& b : blocks_) b.bonus->ResetAll();
    }
    for (int k = 0; k < multi_batch_; ++k) {
      const uint64_t seq = SlabSequence(u, k);
      // The driver, not a TBB worker, waits for the slot to be free, so no worker ever blocks.
      if (buffer_.BeginBlock(seq) == nullptr) return;
      const float* payload = snap.data();
      const uint32_t version = snap.version();
      if (blocks_.size() == 1) {
        FillBlock(blocks_[0], seq, payload, version);
      } else {
        tbb::parallel_for(size_t{0}, blocks_.size(), [&](size_t b) { FillBlock(blocks_[b], seq, payload, version); });
      }
      if (buffer_.stopped()) return;
    }
  }
}

void ActorPool::Normalize(const float* mean, const float* inv_std, const uint8_t* raw, float* out, int rows) const {
  for (int r = 0; r < rows; ++r) {
    const uint8_t* x = raw + static_cast<size_t>(r) * obs_size_;
    float* y = out + static_cast<size_t>(r) * obs_size_;
    if (norm_obs_) {
      for (int d = 0; d < obs_size_; ++d) {
        y[d] = std::clamp((static_cast<float>(x[d]) - mean[d]) * inv_std[d], -clip_obs_, clip_obs_);
      }
    } else {
      for (int d = 0; d < obs_size_; ++d) y[d] = static_cast<float>(x[d]);
    }
  }
}

void ActorPool::FillBlock(Block& b, uint64_t seq, const float* payload, uint32_t version) {
  engine::TrajectorySlab* slab_ptr = buffer_.BeginBlock(seq);
  if (slab_ptr == nullptr) return;
  engine::TrajectorySlab& slab = *slab_ptr;
  const nn::PackedParams policy{payload};
  const float* mean = payload + net_.packed_size();  // the statistics follow the packed weights
  const float* inv_std = mean + obs_size_;
  const int n = b.end - b.begin;
  const size_t obs_off = static_cast<size_t>(b.begin) * obs_size_;
  const uint64_t seed = static_cast<uint64_t>(cfg_.run.seed);
  const int64_t step0 = vector_steps0_ + static_cast<int64_t>(seq) * n_steps_;

  // Row 0: the obs the previous slab ended on, normalized with this slab's snapshot.
  std::copy_n(current_raw_.data() + obs_off, static_cast<size_t>(n) * obs_size_, slab.raw_obs.data() + obs_off);
  Normalize(mean, inv_std, current_raw_.data() + obs_off, slab.obs.data() + obs_off, n);
  std::copy_n(episode_starts_.data() + b.begin, n, slab.episode_start.data() + b.begin);

  for (int t = 0; t < n_steps_; ++t) {
    if (buffer_.stopped()) return;
    const size_t row = slab.Index(t, 0);
    const bool last = t + 1 == n_steps_;
    nn::ConstMatrixMap obs(slab.obs.data() + (row + b.begin) * obs_size_, obs_size_, n);
    const ActionDraw draw{.seed = seed, .step = static_cast<uint64_t>(step0 + t)};
    b.step.Act(net_, policy, obs, draw, [&b](int k) { return b.begin + k; },
               std::span<float>(slab.log_prob.data() + row + b.begin, n));
    for (int k = 0; k < n; ++k) {
      const int env = b.begin + k;
      slab.action[row + env] = static_cast<uint8_t>(b.step.actions()[k]);
      slab.value[row + env] = b.step.value(k);
      slab.policy_version[row + env] = version;
    }
    if (b.bonus) {
      for (int k = 0; k < n; ++k) {
        const size_t i = row + b.begin + k;
        slab.bonus[i] = static_cast<float>(
            b.bonus->Observe(b.bonus_slots, k, slab.action[i], slab.episode_start[i] != 0, b.step.latent(k)));
      }
    }

    // The engine writes the step straight into the slab's columns (absolute env indices, only [begin, end)).
    uint8_t* next_raw = last ? slab.last_raw_obs.data() : slab.raw_obs.data() + slab.Index(t + 1, 0) * obs_size_;
    float* next_norm = last ? slab.last_obs.data() : slab.obs.data() + slab.Index(t + 1, 0) * obs_size_;
    uint8_t* next_start = last ? slab.last_episode_start.data() : slab.episode_start.data() + slab.Index(t + 1, 0);
    const engine::StepOutputs out{.obs = next_raw,
                                  .reward = slab.reward.data() + row,
                                  .terminated = slab.terminated.data() + row,
                                  .truncated = slab.truncated.data() + row,
                                  .terminal_obs = terminal_raw_.data(),
                                  .episode_return = slab.episode_return.data() + row,
                                  .episode_length = slab.episode_length.data() + row};
    env_.StepBlock(b.begin, b.end, slab.action.data() + row, out);

    b.timeouts.clear();
    for (int k = 0; k < n; ++k) {
      const size_t i = row + b.begin + k;
      const uint8_t done = slab.terminated[i] | slab.truncated[i];
      if (!done) slab.episode_return[i] = 0.0, slab.episode_length[i] = 0;
      next_start[b.begin + k] = done;
      slab.bootstrap_value[i] = 0.f;
      if (slab.truncated[i] && !slab.terminated[i]) b.timeouts.push_back(k);
    }
    Normalize(mean, inv_std, next_raw + obs_off, next_norm + obs_off, n);
    if (!b.timeouts.empty()) {
      const int m = static_cast<int>(b.timeouts.size());
      for (int j = 0; j < m; ++j) {
        const size_t src = static_cast<size_t>(b.begin + b.timeouts[j]) * obs_size_;
        Normalize(mean, inv_std, terminal_raw_.data() + src, b.terminal_norm.col(j).data(), 1);
      }
      b.step.Values(net_, policy, b.terminal_norm.leftCols(m));
      for (int j = 0; j < m; ++j) slab.bootstrap_value[row + b.begin + b.timeouts[j]] = b.step.value(j);
    }
  }
  // V(last obs) with the same policy, for GAE's bootstrap at the slab's end.
  nn::ConstMatrixMap last_obs(slab.last_obs.data() + obs_off, obs_size_, n);
  b.step.Values(net_, policy, last_obs);
  for (int k = 0; k < n; ++k) slab.last_value[b.begin + k] = b.step.value(k);
  std::copy_n(slab.last_raw_obs.data() + obs_off, static_cast<size_t>(n) * obs_size_, current_raw_.data() + obs_off);
  std::copy_n(slab.last_episode_start.data() + b.begin, n, episode_starts_.data() + b.begin);
  buffer_.EndBlock(seq);
}

}  // namespace gridppo::ppo
