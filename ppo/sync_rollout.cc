// SB3 collect_rollouts over a BatchedEnv: inference + sampling + stepping on TBB blocks, normalization in order.
#include "ppo/sync_rollout.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cassert>


namespace gridppo::ppo {

SyncRollout::SyncRollout(const Config& cfg, const nn::ActorCritic& net, VecNormalize& vecnorm)
    : cfg_(cfg),
      net_(net),
      vecnorm_(vecnorm),
      env_(cfg.env, cfg.env.n_envs, static_cast<uint64_t>(cfg.run.seed)),
      n_envs_(cfg.env.n_envs),
      obs_size_(env_.obs_size()) {
  const int bs = env_.block_size();
  for (int begin = 0; begin < n_envs_; begin += bs) {
    Block& b = blocks_.emplace_back();
    b.begin = begin;
    b.end = std::min(n_envs_, begin + bs);
    b.step.Reserve(net_, b.end - b.begin, cfg.oppo.bonus == BonusKind::kElliptical);
  }
  if (cfg.oppo.bonus == BonusKind::kElliptical) {
    const int phi_dim = cfg.policy.shared_trunk ? cfg.policy.pi.back() : cfg.policy.vf.back();
    bonus_slots_ = BonusLayout(cfg.oppo, n_envs_, net_.config().n_actions);
    bonus_ = std::make_unique<EllipticalBonus>(phi_dim, cfg.oppo.bonus_lambda, bonus_slots_.count());
  }
  current_obs_.resize(static_cast<size_t>(n_envs_) * obs_size_);
  episode_starts_.assign(n_envs_, 1);
  raw_obs_f_.resize(current_obs_.size());
  raw_rewards_f_.resize(n_envs_);
  dones_.resize(n_envs_);
  timeout_envs_.reserve(n_envs_);
  if (cfg.run.loop == RunLoop::kStudy) {
    study_step_ = std::make_unique<engine::TrajectorySlab>(
        engine::SlabShape{.n_steps = 1, .n_envs = n_envs_, .obs_size = obs_size_, .n_blocks = 1});
    study_obs_.resize(current_obs_.size());
    study_rewards_.resize(n_envs_);
    for (int e = 0; e < n_envs_; ++e) all_envs_.push_back(e);
  }
}

namespace {
void ToFloat(std::span<const uint8_t> in, std::span<float> out) {
  for (size_t i = 0; i < in.size(); ++i) out[i] = static_cast<float>(in[i]);
}
}  // namespace

void SyncRollout::Reset() {
  env_.Reset();
  ToFloat(env_.obs(), raw_obs_f_);
  vecnorm_.OnReset(raw_obs_f_.data(), current_obs_.data());
  std::fill(episode_starts_.begin(), episode_starts_.end(), 1);
}

void SyncRollout::ResetToNextEpisode(float* norm_obs_out) {
  env_.ResetEnvs(all_envs_);
  ToFloat(env_.obs(), raw_obs_f_);
  vecnorm_.OnReset(raw_obs_f_.data(), norm_obs_out);
}

void SyncRollout::StudyReset(bool first) {
  assert(study_step_ != nullptr);
  if (first) {
    std::copy(current_obs_.begin(), current_obs_.end(), study_obs_.begin());
  } else {
    ResetToNextEpisode(study_obs_.data());
  }
}

void SyncRollout::StudyEpisode(const float* params) {
  assert(study_step_ != nullptr && n_envs_ == 1);
  const nn::PackedParams policy = policy_.Pack(net_, params);
  engine::TrajectorySlab& step = *study_step_;
  for (int t = 0; t < cfg_.ppo.n_steps; ++t) {
    std::copy(study_obs_.begin(), study_obs_.end(), step.obs.begin());
    for (Block& b : blocks_) ActAndStep(b, policy, step, 0);
    ++vector_steps_;
    const auto reward = env_.reward();
    for (int e = 0; e < n_envs_; ++e) {
      dones_[e] = env_.terminated()[e] | env_.truncated()[e];
      raw_rewards_f_[e] = static_cast<float>(reward[e]);
    }
    ToFloat(env_.obs(), raw_obs_f_);
    vecnorm_.OnStep(raw_obs_f_.data(), raw_rewards_f_.data(), dones_.data(), study_obs_.data(), study_rewards_.data());
    if (dones_[0]) {
      ResetToNextEpisode(study_obs_.data());
      return;
    }
  }
}

void SyncRollout::StudyLearnReset() {
  assert(study_step_ != nullptr);
  ResetToNextEpisode(current_obs_.data());
  std::fill(episode_starts_.begin(), episode_starts_.end(), 1);
}

void SyncRollout::ActAndStep(Block& block, nn::PackedParams policy, engine::TrajectorySlab& slab, int t) {
  const int n = block.end - block.begin;
  const size_t row = slab.Index(t, 0);
  nn::ConstMatrixMap obs(slab.obs.data() + (row + block.begin) * obs_size_, obs_size_, n);
  const ActionDraw draw{.seed = static_cast<uint64_t>(cfg_.run.seed), .step = static_cast<uint64_t>(vector_steps_)};
  block.step.Act(net_, policy, obs, draw, [&block](int k) { return block.begin + k; },
                 std::span<float>(slab.log_prob.data() + row + block.begin, n));
  for (int k = 0; k < n; ++k) {
    slab.action[row + block.begin + k] = static_cast<uint8_t>(block.step.actions()[k]);
    slab.value[row + block.begin + k] = block.step.value(k);
  }
  engine::StepOutputs out = env_.outputs();
  env_.StepBlock(block.begin, block.end, slab.action.data() + row, out);
}

void SyncRollout::BeginUpdate() {
  if (bonus_ && cfg_.oppo.bonus_scope == BonusScope::kMultiBatch) bonus_->ResetAll();
}

void SyncRollout::ObserveBonus(engine::TrajectorySlab& slab, int t) {
  const size_t row = slab.Index(t, 0);
  for (const Block& b : blocks_) {
    for (int k = 0; k < b.end - b.begin; ++k) {
      const int env = b.begin + k;
      slab.bonus[row + env] = static_cast<float>(bonus_->Observe(
          bonus_slots_, env, slab.action[row + env], slab.episode_start[row + env] != 0, b.step.latent(k)));
    }
  }
}

void SyncRollout::BootstrapTimeouts(nn::PackedParams policy, engine::TrajectorySlab& slab, int t) {
  timeout_envs_.clear();
  const size_t row = slab.Index(t, 0);
  for (int e = 0; e < n_envs_; ++e) {
    slab.bootstrap_value[row + e] = 0.f;
    if (slab.truncated[row + e] && !slab.terminated[row + e]) timeout_envs_.push_back(e);
  }
  if (timeout_envs_.empty()) return;
  const int m = static_cast<int>(timeout_envs_.size());
  if (terminal_raw_.cols() < m) {
    // Timeouts come in bursts of at most n_envs; growing once to that size keeps later steps allocation-free.
    terminal_raw_.resize(obs_size_, n_envs_);
    terminal_norm_.resize(obs_size_, n_envs_);
    terminal_step_.Reserve(net_, n_envs_, false);
  }
  const std::span<const uint8_t> term = env_.terminal_obs();
  for (int k = 0; k < m; ++k) {
    const uint8_t* src = term.data() + static_cast<size_t>(timeout_envs_[k]) * obs_size_;
    for (int d = 0; d < obs_size_; ++d) terminal_raw_(d, k) = static_cast<float>(src[d]);
  }
  vecnorm_.NormalizeObs(terminal_raw_.data(), terminal_norm_.data(), m);
  terminal_step_.Values(net_, policy, terminal_norm_.leftCols(m));
  for (int k = 0; k < m; ++k) slab.bootstrap_value[row + timeout_envs_[k]] = terminal_step_.value(k);
}

void SyncRollout::Collect(const float* params, uint32_t policy_version, engine::TrajectorySlab& slab,
                          std::span<float> rewards) {
  const int T = slab.shape.n_steps;
  assert(slab.shape.n_envs == n_envs_ && slab.shape.obs_size == obs_size_);
  assert(rewards.size() == slab.transitions());
  const nn::PackedParams policy = policy_.Pack(net_, params);
  std::copy(current_obs_.begin(), current_obs_.end(), slab.obs.begin());
  std::copy(episode_starts_.begin(), episode_starts_.end(), slab.episode_start.begin());
  for (int t = 0; t < T; ++t) {
    if (blocks_.size() == 1) {
      ActAndStep(blocks_[0], policy, slab, t);
    } else {
      tbb::parallel_for(size_t{0}, blocks_.size(), [&](size_t b) { ActAndStep(blocks_[b], policy, slab, t); });
    }
    const size_t row = slab.Index(t, 0);
    if (bonus_) ObserveBonus(slab, t);
    const auto reward = env_.reward();
    const auto terminated = env_.terminated();
    const auto truncated = env_.truncated();
    for (int e = 0; e < n_envs_; ++e) {
      slab.reward[row + e] = reward[e];
      slab.terminated[row + e] = terminated[e];
      slab.truncated[row + e] = truncated[e];
      slab.policy_version[row + e] = policy_version;
      dones_[e] = terminated[e] | truncated[e];
      // DummyVecEnv stores rewards in a float32 buffer before VecNormalize sees them.
      raw_rewards_f_[e] = static_cast<float>(reward[e]);
      slab.episode_return[row + e] = dones_[e] ? env_.episode_return()[e] : 0.0;
      slab.episode_length[row + e] = dones_[e] ? env_.episode_length()[e] : 0;
    }
    ToFloat(env_.obs(), raw_obs_f_);
    float* next_obs = t + 1 < T ? slab.obs.data() + slab.Index(t + 1, 0) * obs_size_ : slab.last_obs.data();
    vecnorm_.OnStep(raw_obs_f_.data(), raw_rewards_f_.data(), dones_.data(), next_obs, rewards.data() + row);
    BootstrapTimeouts(policy, slab, t);
    uint8_t* next_starts = t + 1 < T ? slab.episode_start.data() + slab.Index(t + 1, 0) : slab.last_episode_start.data();
    std::copy(dones_.begin(), dones_.end(), next_starts);
    ++vector_steps_;
  }
  // V(last obs) with the same policy, for GAE's bootstrap at the slab's end.
  for (Block& b : blocks_) {
    const int n = b.end - b.begin;
    nn::ConstMatrixMap obs(slab.last_obs.data() + static_cast<size_t>(b.begin) * obs_size_, obs_size_, n);
    b.step.Values(net_, policy, obs);
    for (int k = 0; k < n; ++k) slab.last_value[b.begin + k] = b.step.value(k);
  }
  std::copy(slab.last_obs.begin(), slab.last_obs.end(), current_obs_.begin());
  std::copy(slab.last_episode_start.begin(), slab.last_episode_start.end(), episode_starts_.begin());
}

}  // namespace gridppo::ppo
