// Rollout: the block step, and the two ways of driving it (inline with VecNormalize, pool with a snapshot).
#include "ppo/rollout.h"

#include <algorithm>
#include <cassert>
#include <cstring>

#include "engine/parallel_for.h"

namespace gridppo::ppo {

namespace {
void ToFloat(const uint8_t* in, size_t n, float* out) {
  for (size_t i = 0; i < n; ++i) out[i] = static_cast<float>(in[i]);
}
}  // namespace

Rollout::Rollout(const Config& cfg, const nn::ActorCritic& net, VecNormalize& vecnorm, int first_env)
    : cfg_(cfg),
      net_(net),
      vecnorm_(vecnorm),
      env_(cfg.env, cfg.env.n_envs, static_cast<uint64_t>(cfg.run.seed), engine::BatchedEnv::kDefaultBlockSize,
           first_env) {
  const int n_envs = env_.num_envs(), obs = env_.obs_size(), bs = env_.block_size();
  const bool elliptical = cfg.oppo.bonus == BonusKind::kElliptical;
  blocks_own_bonus_ = cfg.run.mode == RunMode::kAsync;
  const int phi_dim = cfg.policy.shared_trunk ? cfg.policy.pi.back() : cfg.policy.vf.back();
  const auto add_group = [&](int envs) {
    BonusGroup& g = bonus_groups_.emplace_back();
    g.slots = BonusLayout(cfg.oppo, envs, net_.config().n_actions);
    g.bonus = std::make_unique<EllipticalBonus>(phi_dim, cfg.oppo.bonus_lambda, g.slots.count());
  };
  if (elliptical && !blocks_own_bonus_) add_group(n_envs);
  value_lane_ = cfg.run.mode == RunMode::kSync && n_envs <= bs && !cfg.policy.shared_trunk;
  const ActOutputs with_values = elliptical ? ActOutputs::kValuesAndLatent : ActOutputs::kValues;
  if (value_lane_) {
    lane_rows_per_pass_ = std::max(1, nn::kInferChunk / n_envs);
    lane_step_.Reserve(net_, lane_rows_per_pass_ * n_envs, with_values);
  }
  for (int begin = 0; begin < n_envs; begin += bs) {
    Block& b = blocks_.emplace_back();
    b.begin = begin;
    b.end = std::min(n_envs, begin + bs);
    const int n = b.end - b.begin;
    b.step.Reserve(net_, n, value_lane_ ? ActOutputs::kActionsOnly : with_values);
    b.terminal_norm.resize(obs, n);
    b.timeouts.reserve(n);
    if (elliptical && blocks_own_bonus_) {
      b.bonus_group = static_cast<int>(bonus_groups_.size());
      add_group(n);
    } else {
      b.bonus_offset = b.begin;
    }
  }
  current_obs_.resize(static_cast<size_t>(n_envs) * obs);
  episode_starts_.assign(n_envs, 1);
  raw_obs_f_.resize(current_obs_.size());
  raw_rewards_f_.resize(n_envs);
  dones_.resize(n_envs);
  columns_ = env_.StateColumns();
  for (const engine::StateColumn& c : columns_) env_state_bytes_ += c.bytes.size();
  if (cfg.run.loop == RunLoop::kStudy) {
    study_step_ = std::make_unique<TrajectorySlab>(SlabSchema{.n_steps = 1, .n_envs = n_envs, .obs_size = obs});
    study_obs_.resize(current_obs_.size());
    study_rewards_.resize(n_envs);
    for (int e = 0; e < n_envs; ++e) all_envs_.push_back(e);
  }
}

template <typename F>
void Rollout::ForEachBlock(F&& f) {
  engine::ParallelFor(static_cast<int>(blocks_.size()), [&](int b) { f(blocks_[b]); });
}

void Rollout::Reset() {
  env_.Reset();
  ToFloat(env_.obs().data(), env_.obs().size(), raw_obs_f_.data());
  vecnorm_.OnReset(raw_obs_f_.data(), current_obs_.data());
  std::fill(episode_starts_.begin(), episode_starts_.end(), 1);
}

void Rollout::BeginUpdate() {
  if (cfg_.oppo.bonus_scope != BonusScope::kMultiBatch) return;
  for (BonusGroup& g : bonus_groups_) g.bonus->ResetAll();
}

void Rollout::ActAndStep(Block& b, nn::PackedParams weights, TrajectorySlab& slab, int t, uint64_t step,
                         uint32_t version) {
  const int n = b.end - b.begin, obs_size = env_.obs_size();
  const size_t row = slab.Index(t, 0);
  nn::ConstMatrixMap obs(slab.obs.data() + (row + b.begin) * obs_size, obs_size, n);
  const ActionDraw draw{.seed = static_cast<uint64_t>(cfg_.run.seed), .step = step};
  const int first = env_.first_env();
  b.step.Act(net_, weights, obs, draw, [&b, first](int k) { return first + b.begin + k; },
             std::span<float>(slab.log_prob.data() + row + b.begin, n));
  const bool values = b.step.outputs() != ActOutputs::kActionsOnly;  // else the value lane writes them
  for (int k = 0; k < n; ++k) {
    const size_t i = row + b.begin + k;
    slab.action[i] = static_cast<uint8_t>(b.step.actions()[k]);
    if (values) slab.value[i] = b.step.value(k);
    slab.policy_version[i] = version;
  }
  if (blocks_own_bonus_ && !bonus_groups_.empty()) ObserveBonus(b, slab, t, b.step, 0);

  // The engine writes the step straight into the slab's columns (absolute env indices, only [begin, end)).
  const bool last = t + 1 == slab.schema.n_steps;
  const size_t next = last ? 0 : slab.Index(t + 1, 0);
  uint8_t* next_start = last ? slab.last_episode_start.data() : slab.episode_start.data() + next;
  const engine::StepOutputs out{.obs = last ? slab.last_raw_obs.data() : slab.raw_obs.data() + next * obs_size,
                                .reward = slab.reward.data() + row,
                                .terminated = slab.terminated.data() + row,
                                .truncated = slab.truncated.data() + row,
                                .terminal_obs = env_.outputs().terminal_obs,
                                .episode_return = slab.episode_return.data() + row,
                                .episode_length = slab.episode_length.data() + row};
  env_.StepBlock(b.begin, b.end, slab.action.data() + row, out);

  b.timeouts.clear();
  for (int k = 0; k < n; ++k) {
    const size_t i = row + b.begin + k;
    const uint8_t done = slab.terminated[i] | slab.truncated[i];
    // The engine writes episode statistics only where an episode ended.
    if (!done) slab.episode_return[i] = 0.0, slab.episode_length[i] = 0;
    next_start[b.begin + k] = done;
    slab.bootstrap_value[i] = 0.f;
    if (slab.truncated[i] && !slab.terminated[i]) b.timeouts.push_back(k);
  }
}

void Rollout::ObserveBonus(Block& b, TrajectorySlab& slab, int t, const PolicyStep& phi, int phi_col) {
  BonusGroup& g = bonus_groups_[b.bonus_group];
  const size_t row = slab.Index(t, 0);
  for (int k = 0; k < b.end - b.begin; ++k) {
    const size_t i = row + b.begin + k;
    slab.bonus[i] = static_cast<float>(g.bonus->Observe(g.slots, b.bonus_offset + k, slab.action[i],
                                                        slab.episode_start[i] != 0, phi.latent(phi_col + k)));
  }
}

void Rollout::BootstrapTimeouts(Block& b, nn::PackedParams weights, const ObsNormalization& norm,
                                TrajectorySlab& slab, int t) {
  if (b.timeouts.empty()) return;
  const int m = static_cast<int>(b.timeouts.size()), obs_size = env_.obs_size();
  const uint8_t* terminal = env_.outputs().terminal_obs;
  for (int j = 0; j < m; ++j) {
    norm.Apply(terminal + static_cast<size_t>(b.begin + b.timeouts[j]) * obs_size, b.terminal_norm.col(j).data(), 1);
  }
  b.step.Values(net_, weights, b.terminal_norm.leftCols(m));
  const size_t row = slab.Index(t, 0);
  for (int j = 0; j < m; ++j) slab.bootstrap_value[row + b.begin + b.timeouts[j]] = b.step.value(j);
}

void Rollout::FinishSlab(Block& b, nn::PackedParams weights, TrajectorySlab& slab) {
  const int n = b.end - b.begin, obs_size = env_.obs_size();
  const size_t obs_off = static_cast<size_t>(b.begin) * obs_size;
  nn::ConstMatrixMap last_obs(slab.last_obs.data() + obs_off, obs_size, n);
  b.step.Values(net_, weights, last_obs);
  for (int k = 0; k < n; ++k) slab.last_value[b.begin + k] = b.step.value(k);
  // The engine wrote every step into the slab, so its own obs buffer catches up here: the env's state columns stay
  // whole (checkpoints, the next slab's first row).
  std::copy_n(slab.last_raw_obs.data() + obs_off, static_cast<size_t>(n) * obs_size, env_.outputs().obs + obs_off);
  std::copy_n(slab.last_episode_start.data() + b.begin, n, episode_starts_.data() + b.begin);
}

void Rollout::NormalizeStep(const TrajectorySlab& slab, size_t row, const uint8_t* next_raw, float* next_norm,
                            float* rewards) {
  const int n_envs = env_.num_envs();
  for (int e = 0; e < n_envs; ++e) {
    dones_[e] = slab.terminated[row + e] | slab.truncated[row + e];
    // DummyVecEnv stores rewards in a float32 buffer before VecNormalize sees them.
    raw_rewards_f_[e] = static_cast<float>(slab.reward[row + e]);
  }
  ToFloat(next_raw, raw_obs_f_.size(), raw_obs_f_.data());
  vecnorm_.OnStep(raw_obs_f_.data(), raw_rewards_f_.data(), dones_.data(), next_norm, rewards);
}

void Rollout::StepRows(nn::PackedParams weights, uint32_t version, TrajectorySlab& slab, std::span<float> rewards) {
  const int T = slab.schema.n_steps, obs_size = env_.obs_size();
  // The lane must stop waiting however this loop ends.
  struct AbortLaneUnlessDone {
    Rollout* r;
    bool done = false;
    ~AbortLaneUnlessDone() {
      if (done || !r->value_lane_) return;
      r->lane_rows_.store(kLaneAborted, std::memory_order_seq_cst);
      r->WakeLane();
    }
  } guard{this};
  for (int t = 0; t < T; ++t) {
    const uint64_t step = static_cast<uint64_t>(vector_steps_);
    // A loop per vector step: on the team that stays awake between steps, not a TBB fork and join each time.
    engine::RunOnTeam(team_, static_cast<int>(blocks_.size()),
                      [&](int b) { ActAndStep(blocks_[b], weights, slab, t, step, version); });
    if (value_lane_) {
      // Row t's obs, actions and episode starts are in the slab: the lane may take it. The lane sleeps on
      // lane_signal_ until the row it asked for, so the owner wakes it once per pass, not once per row. Both sides
      // store, then load the other's word, in one total order (seq_cst): the lane sees the row, or the owner sees
      // the request.
      lane_rows_.store(t + 1, std::memory_order_seq_cst);
      if (t + 1 >= lane_wake_at_.load(std::memory_order_seq_cst)) WakeLane();
    } else if (!bonus_groups_.empty()) {
      // One Lambda for all envs, fed in env order: the blocks' turns must not interleave.
      for (Block& b : blocks_) ObserveBonus(b, slab, t, b.step, 0);
    }
    const size_t row = slab.Index(t, 0);
    const bool last = t + 1 == T;
    const uint8_t* next_raw = last ? slab.last_raw_obs.data() : slab.raw_obs.data() + slab.Index(t + 1, 0) * obs_size;
    float* next_norm = last ? slab.last_obs.data() : slab.obs.data() + slab.Index(t + 1, 0) * obs_size;
    NormalizeStep(slab, row, next_raw, next_norm, rewards.data() + row);
    // The terminal obs is normalized with the statistics this step just updated, as SB3 does.
    const ObsNormalization norm = vecnorm_.obs_normalization();
    for (Block& b : blocks_) BootstrapTimeouts(b, weights, norm, slab, t);
    ++vector_steps_;
  }
  guard.done = true;
}

void Rollout::RunValueLane(nn::PackedParams weights, TrajectorySlab& slab) {
  const int T = slab.schema.n_steps, n = env_.num_envs(), obs_size = env_.obs_size();
  const ActOutputs outputs = bonus_groups_.empty() ? ActOutputs::kValues : ActOutputs::kValuesAndLatent;
  // Rows are taken many at a time: a batch of columns runs the value branch at GEMM speed, where one column is a
  // matrix-vector product, and in between the lane sleeps rather than spin beside the owner. The owner waits for
  // at most one pass at the slab's end.
  constexpr int kMinRowsPerPass = 64;
  int done = 0;
  while (done < T) {
    const int want = done + std::min(kMinRowsPerPass, T - done);
    lane_wake_at_.store(want, std::memory_order_seq_cst);
    // The rows word changes with every row, so the lane sleeps on the signal, which changes only when it is woken.
    int ready = 0;
    for (;;) {
      const uint32_t signal = lane_signal_.load(std::memory_order_seq_cst);
      ready = lane_rows_.load(std::memory_order_seq_cst);
      if (ready == kLaneAborted) return;
      if (ready >= want) break;
      lane_signal_.wait(signal, std::memory_order_seq_cst);
    }
    const int rows = std::min(ready - done, lane_rows_per_pass_);
    const size_t first = slab.Index(done, 0);
    const nn::ConstMatrixMap obs(slab.obs.data() + first * obs_size, obs_size, static_cast<Eigen::Index>(rows) * n);
    lane_step_.Values(net_, weights, obs, outputs);
    for (int c = 0; c < rows * n; ++c) slab.value[first + c] = lane_step_.value(c);
    if (!bonus_groups_.empty()) {
      for (int r = 0; r < rows; ++r) ObserveBonus(blocks_[0], slab, done + r, lane_step_, r * n);
    }
    done += rows;
  }
}

void Rollout::WakeLane() {
  lane_signal_.fetch_add(1, std::memory_order_seq_cst);
  lane_signal_.notify_one();
}

void Rollout::CollectInline(const Policy& policy, uint32_t version, TrajectorySlab& slab, std::span<float> rewards) {
  assert(slab.schema.n_envs == env_.num_envs() && slab.schema.obs_size == env_.obs_size());
  assert(rewards.size() == slab.transitions());
  assert(!pool_running_);
  const nn::PackedParams weights = policy.weights();
  std::copy(current_obs_.begin(), current_obs_.end(), slab.obs.begin());
  std::copy(env_.obs().begin(), env_.obs().end(), slab.raw_obs.begin());
  std::copy(episode_starts_.begin(), episode_starts_.end(), slab.episode_start.begin());
  if (value_lane_) {
    // Index 0 (the owner, worker_team.h) steps the env; index 1 follows it with the values, on the second core if
    // there is one, else after it.
    lane_rows_.store(0, std::memory_order_relaxed);
    lane_wake_at_.store(1, std::memory_order_relaxed);
    engine::RunOnTeam(team_, 2, [&](int i) {
      if (i == 0) {
        StepRows(weights, version, slab, rewards);
      } else {
        RunValueLane(weights, slab);
      }
    });
  } else {
    StepRows(weights, version, slab, rewards);
  }
  for (Block& b : blocks_) FinishSlab(b, weights, slab);
  std::copy(slab.last_obs.begin(), slab.last_obs.end(), current_obs_.begin());
}

void Rollout::ResetToNextEpisode(float* norm_obs_out) {
  env_.ResetEnvs(all_envs_);
  ToFloat(env_.obs().data(), env_.obs().size(), raw_obs_f_.data());
  vecnorm_.OnReset(raw_obs_f_.data(), norm_obs_out);
}

void Rollout::StudyReset(bool first) {
  assert(study_step_ != nullptr);
  if (first) {
    std::copy(current_obs_.begin(), current_obs_.end(), study_obs_.begin());
  } else {
    ResetToNextEpisode(study_obs_.data());
  }
}

void Rollout::StudyEpisode(const Policy& policy) {
  assert(study_step_ != nullptr && env_.num_envs() == 1);
  const nn::PackedParams weights = policy.weights();
  TrajectorySlab& step = *study_step_;
  for (int t = 0; t < cfg_.ppo.n_steps; ++t) {
    std::copy(study_obs_.begin(), study_obs_.end(), step.obs.begin());
    for (Block& b : blocks_) ActAndStep(b, weights, step, 0, static_cast<uint64_t>(vector_steps_), 0);
    ++vector_steps_;
    std::copy(step.last_raw_obs.begin(), step.last_raw_obs.end(), env_.outputs().obs);
    NormalizeStep(step, 0, step.last_raw_obs.data(), study_obs_.data(), study_rewards_.data());
    if (dones_[0]) {
      ResetToNextEpisode(study_obs_.data());
      return;
    }
  }
}

void Rollout::StudyLearnReset() {
  assert(study_step_ != nullptr);
  ResetToNextEpisode(current_obs_.data());
  std::fill(episode_starts_.begin(), episode_starts_.end(), 1);
}

void Rollout::FillBlock(Block& b, const Policy& policy, uint32_t version, TrajectorySlab& slab, uint64_t step0,
                        const std::atomic<bool>& stop) {
  const int n = b.end - b.begin, obs_size = env_.obs_size();
  const size_t obs_off = static_cast<size_t>(b.begin) * obs_size, obs_n = static_cast<size_t>(n) * obs_size;
  const nn::PackedParams weights = policy.weights();
  const ObsNormalization norm = policy.obs_normalization();
  // Row 0: the obs the previous slab ended on, normalized with this slab's snapshot.
  std::copy_n(env_.obs().data() + obs_off, obs_n, slab.raw_obs.data() + obs_off);
  norm.Apply(slab.raw_obs.data() + obs_off, slab.obs.data() + obs_off, n);
  std::copy_n(episode_starts_.data() + b.begin, n, slab.episode_start.data() + b.begin);
  for (int t = 0; t < slab.schema.n_steps; ++t) {
    if (stop.load(std::memory_order_relaxed)) return;
    ActAndStep(b, weights, slab, t, step0 + t, version);
    const bool last = t + 1 == slab.schema.n_steps;
    const size_t next = last ? 0 : slab.Index(t + 1, 0) * obs_size;
    norm.Apply((last ? slab.last_raw_obs.data() : slab.raw_obs.data() + next) + obs_off,
               (last ? slab.last_obs.data() : slab.obs.data() + next) + obs_off, n);
    BootstrapTimeouts(b, weights, norm, slab, t);
  }
  FinishSlab(b, weights, slab);
}

bool Rollout::CollectSnapshot(const Policy& policy, uint32_t version, TrajectorySlab& slab, bool keep_end_state,
                              const std::atomic<bool>& stop) {
  assert(pool_running_);
  const uint64_t step0 = static_cast<uint64_t>(vector_steps_);
  ForEachBlock([&](Block& b) { FillBlock(b, policy, version, slab, step0, stop); });
  if (stop.load(std::memory_order_acquire)) return false;
  vector_steps_ += slab.schema.n_steps;
  if (keep_end_state) {
    assert(slab.end_state.size() == env_state_bytes_);
    std::byte* out = slab.end_state.data();
    for (const engine::StateColumn& c : columns_) out = std::copy(c.bytes.begin(), c.bytes.end(), out);
    slab.end_vector_steps = vector_steps_;
  }
  return true;
}

void Rollout::BeginPoolRun() {
  resume_env_.resize(env_state_bytes_);
  std::byte* out = resume_env_.data();
  for (const engine::StateColumn& c : columns_) out = std::copy(c.bytes.begin(), c.bytes.end(), out);
  resume_obs_ = current_obs_;
  resume_starts_ = episode_starts_;
  resume_vector_steps_ = vector_steps_;
  pool_running_ = true;
}

void Rollout::KeepResumePoint(const TrajectorySlab& slab) {
  assert(pool_running_ && slab.end_state.size() == resume_env_.size());
  std::copy(slab.end_state.begin(), slab.end_state.end(), resume_env_.begin());
  std::copy(slab.last_obs.begin(), slab.last_obs.end(), resume_obs_.begin());
  std::copy(slab.last_episode_start.begin(), slab.last_episode_start.end(), resume_starts_.begin());
  resume_vector_steps_ = slab.end_vector_steps;
}

RolloutState Rollout::CheckpointState() {
  if (!pool_running_) return {columns_, current_obs_, episode_starts_, &vector_steps_};
  RolloutState s{{}, resume_obs_, resume_starts_, &resume_vector_steps_};
  size_t offset = 0;
  for (const engine::StateColumn& c : columns_) {
    s.env.push_back({c.name, std::span<std::byte>(resume_env_).subspan(offset, c.bytes.size())});
    offset += c.bytes.size();
  }
  return s;
}

EllipticalBonus* Rollout::shared_bonus() {
  return bonus_groups_.empty() || blocks_own_bonus_ ? nullptr : bonus_groups_[0].bonus.get();
}

}  // namespace gridppo::ppo
