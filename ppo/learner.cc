// PPO update loop: rollout slabs -> rewards -> GAE -> shuffled minibatch epochs -> SB3 diagnostics.
#include "ppo/learner.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <climits>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <stdexcept>
#include <string>
#include <tuple>

#include "engine/task.h"
#include "engine/rng_domains.h"
#include "nn/clip_grad_norm.h"
#include "nn/dense_bf16.h"
#include "ppo/gae.h"
#include "ppo/memory_budget.h"
#include "ppo/random_stream.h"
#include "ppo/reward_shaping.h"
#include "ppo/schedule.h"
#include "ppo/truncation.h"

namespace gridppo::ppo {

const std::vector<std::string>& LearnerLogKeys() {
  static const std::vector<std::string> keys = {
      "time/total_timesteps",   "time/iterations",        "time/fps",
      "time/time_elapsed",      "rollout/ep_rew_mean",    "rollout/ep_len_mean",
      "rollout/success_rate",   "train/learning_rate",    "train/n_updates",
      "train/loss",             "train/policy_gradient_loss", "train/value_loss",
      "train/entropy_loss",     "train/approx_kl",        "train/clip_fraction",
      "train/clip_range",       "train/explained_variance", "train/policy_lag_mean",
      "train/policy_lag_max",   "train/truncated_fraction"};
  return keys;
}

nn::ActorCriticConfig PolicyConfig(const Config& cfg) {
  nn::ActorCriticConfig nc;
  nc.obs_dim = cfg.env.ObsSize();
  nc.n_actions = engine::TaskActionCount(cfg.env.task);
  nc.pi_widths = cfg.policy.pi;
  nc.vf_widths = cfg.policy.vf;
  nc.activation = cfg.policy.activation;
  nc.init = cfg.policy.init;
  nc.shared_trunk = cfg.policy.shared_trunk;
  nc.precision = cfg.nn.precision;
  return nc;
}

namespace {
PpoLossConfig LossConfig(const Config& cfg) {
  PpoLossConfig lc;
  lc.clip_range = static_cast<float>(cfg.ppo.clip_range);
  if (cfg.ppo.clip_range_vf > 0) lc.clip_range_vf = static_cast<float>(cfg.ppo.clip_range_vf);
  lc.ent_coef = static_cast<float>(cfg.ppo.ent_coef);
  lc.vf_coef = static_cast<float>(cfg.ppo.vf_coef);
  lc.normalize_advantage = cfg.ppo.normalize_advantage;
  lc.shards = cfg.ppo.shards;
  return lc;
}

double Seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

// numpy's explained_variance: 1 - Var[y - y_pred] / Var[y], NaN when Var[y] == 0.
double ExplainedVariance(const std::vector<float>& y_pred, const std::vector<float>& y) {
  const size_t n = y.size();
  double my = 0, md = 0;
  for (size_t i = 0; i < n; ++i) my += y[i], md += y[i] - y_pred[i];
  my /= n, md /= n;
  double vy = 0, vd = 0;
  for (size_t i = 0; i < n; ++i) {
    vy += (y[i] - my) * (y[i] - my);
    const double d = y[i] - y_pred[i] - md;
    vd += d * d;
  }
  return vy == 0 ? std::nan("") : 1.0 - vd / vy;
}

// The config, checked (CheckTrainable: this rank's rollout storage against the free memory, before any member
// allocates, a message naming n_envs and n_steps instead of std::bad_alloc) and cut to this rank's envs.
Config RankConfig(const Config& cfg, const RankSlice& slice) {
  CheckTrainable(cfg, slice.ranks);
  Config c = cfg;
  c.env.n_envs = slice.n_envs;
  return c;
}

double Mean(const std::vector<float>& v) {
  return v.empty() ? std::nan("") : std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}
}  // namespace

void CheckTrainable(const Config& cfg, int ranks) {
  Validate(cfg);
  // Every rank's slice is the same size, so rank 0's stands for all of them.
  const RankSlice slice = SliceOf(cfg, 0, std::max(ranks, 1));
  if (cfg.run.mode == RunMode::kAsync && cfg.run.max_policy_lag < 1) {
    throw ConfigError("run.max_policy_lag must be >= 1 when run.mode = \"async\" (got " +
                      std::to_string(cfg.run.max_policy_lag) + ")");
  }
  Config c = cfg;
  c.env.n_envs = slice.n_envs;
  CheckRolloutMemory(c);
}

Learner::Learner(const Config& cfg, Communicator* comm)
    : comm_(SeveralRanks(comm)),
      slice_(SliceOf(cfg, comm_ ? comm_->rank() : 0, comm_ ? comm_->size() : 1)),
      cfg_(cfg),
      rank_cfg_(RankConfig(cfg, slice_)),
      num_updates_(NumUpdates(cfg)),
      samples_(static_cast<size_t>(UpdateSize(cfg))),
      local_samples_(static_cast<size_t>(UpdateSize(rank_cfg_))),
      net_(PolicyConfig(cfg), static_cast<uint64_t>(cfg.run.seed)),
      adam_(net_.num_params(), nn::AdamOptions{.beta1 = 0.9, .beta2 = 0.999, .eps = cfg.ppo.adam_eps}),
      vecnorm_(cfg.env.ObsSize(), rank_cfg_.env.n_envs, cfg.norm, cfg.ppo.gamma),
      rollout_(rank_cfg_, net_, vecnorm_, slice_.first_env),
      policy_(net_, cfg.norm),
      loss_(LossConfig(cfg), cfg.ppo.batch_size),
      reward_scaler_(rank_cfg_.env.n_envs, cfg.oppo.reward_clip),
      q_(rank_cfg_.env.n_envs, 0.0f) {
  if (comm_ != nullptr) {
    vecnorm_.MergeAcrossRanks(*comm_);
    reward_scaler_.MergeAcrossRanks(*comm_);
    adv_moments_ = std::make_unique<RankMoments>(*comm_, 1);
    study_bonus_moments_ = std::make_unique<RankMoments>(*comm_, 1);
  }
  if (cfg_.run.mode == RunMode::kAsync) {
    pool_ = std::make_unique<ActorPool>(rank_cfg_, rollout_, policy_);
    raw_obs_f_.resize(static_cast<size_t>(rank_cfg_.env.n_envs) * cfg_.env.ObsSize());
    norm_scratch_.resize(raw_obs_f_.size());
    raw_rewards_f_.resize(rank_cfg_.env.n_envs);
    dones_.resize(rank_cfg_.env.n_envs);
    cur_.resize(cfg_.oppo.multi_batch, nullptr);
  } else {
    const SlabSchema schema{.n_steps = cfg_.ppo.n_steps, .n_envs = rank_cfg_.env.n_envs,
                            .obs_size = cfg_.env.ObsSize()};
    for (int k = 0; k < cfg_.oppo.multi_batch; ++k) slabs_.push_back(std::make_unique<TrajectorySlab>(schema));
    for (auto& slab : slabs_) cur_.push_back(slab.get());
  }
  rewards_.resize(local_samples_);
  advantages_.resize(local_samples_);
  returns_.resize(local_samples_);
  permutation_.resize(samples_);
  const int b = cfg.ppo.batch_size;
  loss_.Reserve(net_, b);
  for (MinibatchColumns& c : mb_) c.Resize(cfg_.env.ObsSize(), b);
  input_rows_ = nn::InputRows(cfg_.env.ObsSize());
  const int live_rows = SkipsInputRows() ? cfg_.env.ObsSize() : PairsObs() ? nn::PairedRows(cfg_.env.ObsSize()) : 0;
  live_obs_.reserve(local_samples_ * static_cast<size_t>(live_rows));
  gather_next_ = [this] { GatherMinibatch(next_indices_, cfg_.ppo.batch_size, mb_[next_buffer_]); };
  rollout_.Reset();
  start_time_ = std::chrono::steady_clock::now();
}

Learner::~Learner() {
  if (pool_) pool_->Stop();
}

void Learner::RequestStop() {
  stop_requested_.store(true, std::memory_order_release);
  if (pool_) pool_->RequestStop();
}

void Learner::RestoreCounters(int64_t update, int64_t num_timesteps, int64_t n_epochs_done) {
  update_ = update;
  num_timesteps_ = num_timesteps;
  n_epochs_done_ = n_epochs_done;
  start_timesteps_ = num_timesteps;
  start_time_ = std::chrono::steady_clock::now();
}

void Learner::ComputeAdvantages() {
  truncated_ = 0;
  const size_t per_slab = static_cast<size_t>(cfg_.ppo.n_steps) * rank_cfg_.env.n_envs;
  for (int k = 0; k < cfg_.oppo.multi_batch; ++k) {
    const TrajectorySlab& slab = *cur_[k];
    ComputeGae(cfg_.ppo.n_steps, rank_cfg_.env.n_envs, rewards_.data() + k * per_slab, slab.value.data(),
               slab.episode_start.data(),
               slab.last_value.data(),
               slab.last_episode_start.data(), cfg_.ppo.gamma, cfg_.ppo.gae_lambda,
               advantages_.data() + k * per_slab, returns_.data() + k * per_slab);
    if (cfg_.oppo.truncate) {
      const float v_max = static_cast<float>(OptimisticValueCap(cfg_));
      truncated_ += TruncateOptimisticReturns(per_slab, slab.value.data(), v_max, advantages_.data() + k * per_slab,
                                              returns_.data() + k * per_slab);
    }
  }
}

void Learner::MinibatchColumns::Resize(int obs_size, int b) {
  obs.resize(obs_size, b);
  obs_rows = obs_size;
  actions.resize(b);
  old_log_prob.resize(b);
  old_values.resize(b);
  advantages.resize(b);
  returns.resize(b);
}

PpoMinibatch Learner::MinibatchColumns::View() const {
  const auto cols = static_cast<size_t>(m);
  return {
      .obs = nn::ConstMatrixMap(obs.data(), obs_rows, m),
      .actions = std::span<const int32_t>(actions.data(), cols),
      .old_log_prob = std::span<const float>(old_log_prob.data(), cols),
      .old_values = std::span<const float>(old_values.data(), cols),
      .advantages = std::span<const float>(advantages.data(), cols),
      .returns = std::span<const float>(returns.data(), cols),
  };
}

void Learner::GatherMinibatch(const int32_t* indices, int n, MinibatchColumns& out) {
  const size_t per_slab = static_cast<size_t>(cfg_.ppo.n_steps) * rank_cfg_.env.n_envs;
  const size_t global_per_slab = static_cast<size_t>(cfg_.ppo.n_steps) * cfg_.env.n_envs;
  const auto n_global = static_cast<size_t>(cfg_.env.n_envs), n_local = static_cast<size_t>(slice_.n_envs);
  const auto first = static_cast<size_t>(slice_.first_env);
  const auto obs_size = static_cast<size_t>(cfg_.env.ObsSize());
  constexpr size_t kNotMine = ~size_t{0};
  // The global index (slab, step, global env) -> this rank's (slab, step, local env), or kNotMine.
  const auto local = [&](int c) {
    const auto s = static_cast<size_t>(indices[c]);
    if (comm_ == nullptr) return s;
    const size_t k = s / global_per_slab, i = s % global_per_slab, e = i % n_global;
    if (e < first || e >= first + n_local) return kNotMine;
    return k * per_slab + (i / n_global) * n_local + (e - first);
  };
  // Each column's obs: the slab's, or live_obs_'s when the update skips rows or pairs them (the net's training
  // form, set from PrepareTrainingObs; `live` floats either way).
  const auto live = static_cast<size_t>(net_.TrainingObsRows());
  const bool from_live = net_.paired_obs() || net_.input_rows() != nullptr;
  const auto obs_of = [&](size_t s) {
    return from_live ? live_obs_.data() + s * live : cur_[s / per_slab]->obs.data() + (s % per_slab) * obs_size;
  };
  // The columns are scattered over megabytes (past L2): each one's cache lines are requested this many columns
  // ahead, so that their misses overlap instead of stalling the copies one after another.
  constexpr int kAhead = 6;
  const auto prefetch = [&](int c) {
    if (c >= n) return;
    const size_t s = local(c);
    if (s == kNotMine) return;
    const char* p = reinterpret_cast<const char*>(obs_of(s));
    for (size_t b = 0; b < live * sizeof(float); b += 64) __builtin_prefetch(p + b);
  };
  for (int c = 0; c < kAhead; ++c) prefetch(c);
  int j = 0;
  for (int c = 0; c < n; ++c) {
    prefetch(c + kAhead);
    const size_t s = local(c);
    if (s == kNotMine) continue;
    const TrajectorySlab& slab = *cur_[s / per_slab];
    const size_t i = s % per_slab;
    std::copy_n(obs_of(s), live, out.obs.data() + static_cast<size_t>(j) * live);
    out.actions[j] = slab.action[i];
    out.old_log_prob[j] = slab.log_prob[i];
    out.old_values[j] = slab.value[i];
    out.advantages[j] = advantages_[s];
    out.returns[j] = returns_[s];
    ++j;
  }
  out.m = j;
  out.obs_rows = net_.TrainingObsRows();
}

PpoLossStats Learner::ComputeAcrossRanks(const PpoMinibatch& mine, int b) {
  const auto t0 = std::chrono::steady_clock::now();
  const int m = static_cast<int>(mine.advantages.size());
  WholeMinibatch whole{.batch = b};
  if (cfg_.ppo.normalize_advantage && b > 1) {
    adv_moments_->Gather(mine.advantages.data(), m);
    // torch's std is the unbiased one; the merge gives the population variance.
    whole.adv_mean = static_cast<float>(adv_moments_->mean()[0]);
    whole.adv_std = static_cast<float>(std::sqrt(adv_moments_->var()[0] * b / (b - 1)));
  }
  const double t_moments = Seconds(t0, std::chrono::steady_clock::now());
  const PpoShardSums part = loss_.ComputePart(net_, mine, whole);
  const auto t1 = std::chrono::steady_clock::now();
  std::array<double, 5> sums = {part.policy, part.value, part.entropy, part.kl, static_cast<double>(part.clipped)};
  comm_->AllreduceSum(net_.grads());
  const auto t2 = std::chrono::steady_clock::now();
  comm_->AllreduceSum(std::span<double>(sums));
  allreduce_.gradient_seconds += Seconds(t1, t2);
  allreduce_.seconds += t_moments + Seconds(t1, std::chrono::steady_clock::now());
  allreduce_.bytes += static_cast<int64_t>(net_.grads().size_bytes() + sizeof sums +
                                           (whole.adv_std != 0 ? 3 * sizeof(double) : 0));
  ++allreduce_.minibatches;
  const PpoShardSums total{.policy = sums[0], .value = sums[1], .entropy = sums[2], .kl = sums[3],
                           .clipped = static_cast<int>(sums[4])};
  return loss_.Combine({&total, 1}, b);
}

void Learner::PrepareTrainingObs() {
  const int obs_size = cfg_.env.ObsSize();
  if (PairsObs()) {
    const int words = nn::PairedRows(obs_size);
    live_obs_.resize(local_samples_ * static_cast<size_t>(words));  // within the capacity reserved at construction
    float* dst = live_obs_.data();
    for (const TrajectorySlab* slab : cur_) {
      const auto n = static_cast<int>(slab->obs.size() / static_cast<size_t>(obs_size));
      nn::ConvertToPairWords(slab->obs.data(), obs_size, obs_size, n, dst, words);
      dst += static_cast<size_t>(n) * static_cast<size_t>(words);
    }
    return;
  }
  if (!SkipsInputRows()) return;  // input_rows_ keeps every row (the constructor's)
  input_rows_.Reset(obs_size);
  for (const TrajectorySlab* slab : cur_) input_rows_.Observe(slab->obs.data(), slab->obs.size() / obs_size);
  if (input_rows_.all()) return;
  const auto live = static_cast<size_t>(input_rows_.count());
  live_obs_.resize(local_samples_ * live);  // within the capacity reserved at construction
  float* dst = live_obs_.data();
  for (const TrajectorySlab* slab : cur_) {
    for (size_t i = 0; i < slab->obs.size(); i += static_cast<size_t>(obs_size), dst += live) {
      input_rows_.Select(slab->obs.data() + i, dst);
    }
  }
}

void Learner::TrainEpochs(double lr) {
  const int b = cfg_.ppo.batch_size;
  const int n_batches = static_cast<int>(samples_ / b);
  pg_losses_.clear(), value_losses_.clear(), entropy_losses_.clear(), clip_fractions_.clear();
  // The net skips the rows that are zero in all of this update's obs, or takes them in pair words, and only while
  // it trains on them.
  PrepareTrainingObs();
  net_.SetInputRows(input_rows_.all() ? nullptr : &input_rows_);
  net_.SetPairedObs(PairsObs());
  struct ClearForm {
    nn::ActorCritic& net;
    ~ClearForm() {
      net.SetInputRows(nullptr);
      net.SetPairedObs(false);
    }
  } clear_form{net_};
  bool continue_training = true;
  bool packed_current = false;  // the net's packed copy is of its current parameters (packed in the last step)
  for (int epoch = 0; epoch < cfg_.ppo.n_epochs && continue_training; ++epoch) {
    approx_kls_last_epoch_.clear();
    RandomPermutation(static_cast<uint64_t>(cfg_.run.seed), engine::kRngShuffle, static_cast<uint64_t>(update_),
                      static_cast<uint64_t>(epoch), permutation_);
    // The epoch's first minibatch is gathered here; each next one by the loss's side task, during the one before.
    int cur = 0;
    if (n_batches > 0) GatherMinibatch(permutation_.data(), b, mb_[cur]);
    for (int mb = 0; mb < n_batches; ++mb) {
      // Data-parallel ranks stop between updates only, where they agree on it (a minibatch is a collective).
      if (comm_ == nullptr && stop_requested()) return;
      const PpoMinibatch batch = mb_[cur].View();
      const bool more = mb + 1 < n_batches;
      if (more) next_indices_ = permutation_.data() + static_cast<size_t>(mb + 1) * b;
      next_buffer_ = cur ^ 1;
      PpoLossStats st;
      if (comm_ != nullptr) {
        st = ComputeAcrossRanks(batch, b);
        if (more) gather_next_();
      } else {
        if (!packed_current) net_.PackParams();
        st = more ? loss_.Compute(net_, batch, net_.PackedCurrent(), gather_next_)
                  : loss_.Compute(net_, batch, net_.PackedCurrent());
      }
      cur ^= 1;
      if (epoch == 0 && mb == 0) {
        first_grad_.assign(net_.grads().begin(), net_.grads().end());
        first_ratio_dev_ = 0;
        for (float r : loss_.ratio()) first_ratio_dev_ = std::max(first_ratio_dev_, std::fabs(static_cast<double>(r) - 1));
      }
      pg_losses_.push_back(st.policy_loss);
      value_losses_.push_back(st.value_loss);
      entropy_losses_.push_back(st.entropy_loss);
      clip_fractions_.push_back(st.clip_fraction);
      approx_kls_last_epoch_.push_back(st.approx_kl);
      last_loss_ = st.loss;
      // SB3 checks the KL before the optimizer step, so the minibatch that trips it is not applied.
      if (cfg_.ppo.target_kl > 0 && st.approx_kl > 1.5 * cfg_.ppo.target_kl) {
        continue_training = false;
        break;
      }
      // torch's clip_grad_norm_ then Adam's step, and the packed copy for the next minibatch's forward: after the
      // norm they go element by element and layer by layer, so the loss's threads share them by parameter range.
      // Adam scales each gradient by the clip coefficient as it reads it (the same bits as clipping in place); the
      // gradient vector itself keeps the unclipped values.
      const bool clip = cfg_.ppo.max_grad_norm > 0;
      const float coef =
          clip ? nn::ClipCoef(comm_ != nullptr ? loss_.GradNormNow(net_) : loss_.grad_norm(),
                              static_cast<float>(cfg_.ppo.max_grad_norm))
               : 1;
      const nn::AdamStepScalars step = adam_.BeginStep(lr);
      float* packed = net_.packed_buffer();
      loss_.ForEachParamRange(net_, [&](int, std::size_t begin, std::size_t end) {
        adam_.StepRange(step, net_.params(), net_.grads(), begin, end, coef);
        if (comm_ == nullptr) net_.PackRange(packed, begin, end);
      });
      packed_current = comm_ == nullptr;
    }
    ++n_epochs_done_;
  }
}

void Learner::CollectSync() {
  const size_t per_slab = static_cast<size_t>(cfg_.ppo.n_steps) * rank_cfg_.env.n_envs;
  const uint32_t version = static_cast<uint32_t>(update_);
  policy_.Set(net_.params(), vecnorm_);
  // The published scripts' outer loop: each learn(n_steps * R) call of R updates is preceded by an env reset and R
  // unrecorded collection episodes; only the first call resets the env again (SB3's _setup_learn).
  if (cfg_.run.loop == RunLoop::kStudy && update_ % cfg_.run.study_rounds == 0) {
    rollout_.StudyReset(update_ == 0);
    for (int r = 0; r < cfg_.run.study_rounds; ++r) rollout_.StudyEpisode(policy_);
    if (update_ == 0) rollout_.StudyLearnReset();
  }
  rollout_.BeginUpdate();
  for (int k = 0; k < cfg_.oppo.multi_batch; ++k) {
    rollout_.CollectInline(policy_, version, *cur_[k], std::span<float>(rewards_.data() + k * per_slab, per_slab));
  }
}

void Learner::StartActorPool() {
  // The actors start where the rollout stands: the fresh reset (whose obs already went through
  // VecNormalize::OnReset) or a loaded checkpoint's env state.
  policy_.Set(net_.params(), vecnorm_);
  pool_->Start(static_cast<uint32_t>(update_), policy_);
}

bool Learner::CollectAsync() {
  const size_t per_slab = static_cast<size_t>(cfg_.ppo.n_steps) * rank_cfg_.env.n_envs;
  const size_t obs_row = static_cast<size_t>(rank_cfg_.env.n_envs) * cfg_.env.ObsSize();
  for (int k = 0; k < cfg_.oppo.multi_batch; ++k) {
    TrajectorySlab* slab = pool_->Acquire(update_, k);
    if (slab == nullptr) return false;
    cur_[k] = slab;
    // SB3's VecNormalize sequence: row t's step feeds the obs after it (row t + 1, or the slab's last obs).
    const int n_steps = cfg_.ppo.n_steps;
    for (int t = 0; t < n_steps; ++t) {
      const size_t row = slab->Index(t, 0);
      const uint8_t* next_raw = t + 1 < n_steps ? slab->raw_obs.data() + slab->Index(t + 1, 0) * slab->schema.obs_size
                                                : slab->last_raw_obs.data();
      for (size_t i = 0; i < obs_row; ++i) raw_obs_f_[i] = static_cast<float>(next_raw[i]);
      for (int e = 0; e < rank_cfg_.env.n_envs; ++e) {
        // DummyVecEnv stores rewards in a float32 buffer before VecNormalize sees them.
        raw_rewards_f_[e] = static_cast<float>(slab->reward[row + e]);
        dones_[e] = slab->terminated[row + e] | slab->truncated[row + e];
      }
      vecnorm_.OnStep(raw_obs_f_.data(), raw_rewards_f_.data(), dones_.data(), norm_scratch_.data(),
                      rewards_.data() + k * per_slab + row);
    }
  }
  return true;
}

void Learner::RecordSlabStats() {
  const size_t per_slab = static_cast<size_t>(cfg_.ppo.n_steps) * rank_cfg_.env.n_envs;
  const uint32_t version = static_cast<uint32_t>(update_);
  uint32_t vmin = UINT32_MAX, vmax = 0;
  double lag_sum = 0;
  for (int k = 0; k < cfg_.oppo.multi_batch; ++k) {
    const TrajectorySlab& slab = *cur_[k];
    for (size_t i = 0; i < per_slab; ++i) {
      if (comm_ == nullptr && (slab.terminated[i] | slab.truncated[i])) {
        episodes_.Add(slab.episode_return[i], slab.episode_length[i]);
      }
      const uint32_t v = slab.policy_version[i];
      vmin = std::min(vmin, v);
      vmax = std::max(vmax, v);
      lag_sum += static_cast<double>(version - v);
    }
  }
  version_min_ = vmin;
  version_max_ = vmax;
  lag_mean_ = lag_sum / static_cast<double>(local_samples_);
  if (comm_ != nullptr) GatherEpisodes();
  lag_max_ = static_cast<double>(version - vmin);
}

void Learner::RunUpdate() {
  if (stop_requested()) return;
  // The schedules (LR, bonus beta) are defined on updates 0..U-1 only.
  if (Done()) {
    throw std::logic_error("RunUpdate after the last update (" + std::to_string(num_updates_) + " updates)");
  }
  const auto t0 = std::chrono::steady_clock::now();
  if (pool_) {
    if (!pool_started_) {
      StartActorPool();
      pool_started_ = true;
    }
    if (!CollectAsync()) return;
  } else {
    CollectSync();
  }
  RecordSlabStats();
  num_timesteps_ += static_cast<int64_t>(samples_);
  const auto t1 = std::chrono::steady_clock::now();

  ShapeRewards(cfg_, update_, num_updates_, cur_, reward_scaler_, q_, rewards_, study_bonus_moments_.get());
  ComputeAdvantages();
  const auto t2 = std::chrono::steady_clock::now();

  // SB3 evaluates schedules at progress_remaining = 1 - num_timesteps / total_timesteps after the rollout.
  const double lr = LearningRate(cfg_.ppo, UpdateProgressRemaining(cfg_, update_));
  TrainEpochs(lr);
  if (comm_ == nullptr && stop_requested()) return;  // a half-trained update is not counted
  const auto t3 = std::chrono::steady_clock::now();

  time_.rollout += Seconds(t0, t1);
  time_.gae += Seconds(t1, t2);
  time_.update += Seconds(t2, t3);
  ++update_;
  RecordDiagnostics(lr, Seconds(t0, t3));
  if (pool_) {
    // The env as the trained update left it is what a checkpoint taken now resumes from.
    rollout_.KeepResumePoint(*cur_[cfg_.oppo.multi_batch - 1]);
    for (int k = 0; k < cfg_.oppo.multi_batch; ++k) pool_->Release(update_ - 1, k);
    // Waiting here for the actors to take their policy for update `update_ + L - 1` is rollout time too.
    policy_.Set(net_.params(), vecnorm_);
    pool_->Publish(policy_, static_cast<uint32_t>(update_));
    time_.rollout += Seconds(t3, std::chrono::steady_clock::now());
  }
}

namespace {
// One finished episode as a data-parallel rank sends it to rank 0: where it ended, then what it scored.
struct EpisodeRecord {
  int32_t slab, step, env;  // env: the global index
  int32_t length;
  double ret;
};
}  // namespace

void Learner::GatherEpisodes() {
  const int n_local = slice_.n_envs;
  const size_t per_slab = static_cast<size_t>(cfg_.ppo.n_steps) * n_local;
  episodes_mine_.clear();
  for (int k = 0; k < cfg_.oppo.multi_batch; ++k) {
    const TrajectorySlab& slab = *cur_[k];
    for (size_t i = 0; i < per_slab; ++i) {
      if (!(slab.terminated[i] | slab.truncated[i])) continue;
      const EpisodeRecord r{k, static_cast<int32_t>(i / n_local), slice_.first_env + static_cast<int32_t>(i % n_local),
                            slab.episode_length[i], slab.episode_return[i]};
      const auto* bytes = reinterpret_cast<const unsigned char*>(&r);
      episodes_mine_.insert(episodes_mine_.end(), bytes, bytes + sizeof r);
    }
  }
  comm_->GatherToRoot(episodes_mine_, episodes_all_);
  if (!comm_->root()) return;
  std::vector<EpisodeRecord> all(episodes_all_.size() / sizeof(EpisodeRecord));
  if (!all.empty()) std::memcpy(all.data(), episodes_all_.data(), all.size() * sizeof(EpisodeRecord));
  // SB3's order: step by step, env by env within a step.
  std::stable_sort(all.begin(), all.end(), [](const EpisodeRecord& a, const EpisodeRecord& b) {
    return std::tie(a.slab, a.step, a.env) < std::tie(b.slab, b.step, b.env);
  });
  for (const EpisodeRecord& r : all) episodes_.Add(r.ret, r.length);
}

double Learner::GlobalExplainedVariance(const std::vector<float>& y_pred) const {
  if (comm_ == nullptr) return ExplainedVariance(y_pred, returns_);
  // One pass of sums over every rank: n, sum y, sum y^2, sum d, sum d^2 with d = y - y_pred.
  std::array<double, 5> sums{};
  for (size_t i = 0; i < returns_.size(); ++i) {
    const double y = returns_[i], d = y - y_pred[i];
    sums[0] += 1, sums[1] += y, sums[2] += y * y, sums[3] += d, sums[4] += d * d;
  }
  comm_->AllreduceSum(std::span<double>(sums));
  const double n = sums[0];
  const double vy = sums[2] / n - (sums[1] / n) * (sums[1] / n);
  const double vd = sums[4] / n - (sums[3] / n) * (sums[3] / n);
  return vy == 0 ? std::nan("") : 1.0 - vd / vy;
}

void Learner::RecordDiagnostics(double lr, double /*seconds_this_update*/) {
  std::vector<float> values(local_samples_);
  const size_t per_slab = static_cast<size_t>(cfg_.ppo.n_steps) * rank_cfg_.env.n_envs;
  for (int k = 0; k < cfg_.oppo.multi_batch; ++k) {
    std::copy_n(cur_[k]->value.data(), per_slab, values.data() + k * per_slab);
  }
  const double elapsed = Seconds(start_time_, std::chrono::steady_clock::now());
  diagnostics_.clear();
  diagnostics_["time/total_timesteps"] = static_cast<double>(num_timesteps_);
  diagnostics_["time/iterations"] = static_cast<double>(update_);
  diagnostics_["time/time_elapsed"] = std::floor(elapsed);
  diagnostics_["time/fps"] =
      elapsed > 0 ? std::floor(static_cast<double>(num_timesteps_ - start_timesteps_) / elapsed) : 0.0;
  if (!episodes_.empty()) {
    diagnostics_["rollout/ep_rew_mean"] = episodes_.MeanReturn();
    diagnostics_["rollout/ep_len_mean"] = episodes_.MeanLength();
    const auto& r = episodes_.returns();
    diagnostics_["rollout/success_rate"] =
        static_cast<double>(std::count_if(r.begin(), r.end(), [](double x) { return x > 0; })) /
        static_cast<double>(r.size());
  }
  diagnostics_["train/learning_rate"] = lr;
  diagnostics_["train/n_updates"] = static_cast<double>(n_epochs_done_);
  diagnostics_["train/loss"] = last_loss_;
  diagnostics_["train/policy_gradient_loss"] = Mean(pg_losses_);
  diagnostics_["train/value_loss"] = Mean(value_losses_);
  diagnostics_["train/entropy_loss"] = Mean(entropy_losses_);
  diagnostics_["train/approx_kl"] = Mean(approx_kls_last_epoch_);
  diagnostics_["train/clip_fraction"] = Mean(clip_fractions_);
  diagnostics_["train/clip_range"] = cfg_.ppo.clip_range;
  diagnostics_["train/explained_variance"] = GlobalExplainedVariance(values);
  diagnostics_["train/policy_lag_mean"] = lag_mean_;
  diagnostics_["train/policy_lag_max"] = lag_max_;
  double truncated = static_cast<double>(truncated_);
  if (comm_ != nullptr) comm_->AllreduceSum(std::span<double>(&truncated, 1));
  diagnostics_["train/truncated_fraction"] = truncated / static_cast<double>(samples_);
  if (logger_ != nullptr) {
    for (const auto& [k, v] : diagnostics_) logger_->Record(k, v);
    logger_->Dump();
  }
}

}  // namespace gridppo::ppo
