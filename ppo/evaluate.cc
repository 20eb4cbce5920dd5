// Evaluation loop: fixed per-env episode quotas, active-env compaction for inference, BFS per layout.
#include "ppo/evaluate.h"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <vector>

#include <nlohmann/json.hpp>

#include "engine/batched_env.h"
#include "engine/shortest_path.h"
#include "ppo/policy_step.h"

namespace gridppo::ppo {
namespace {

constexpr int kChunk = 256;  // inference columns per TBB task; fixed so results do not depend on threads

// The study protocol steps every env through the shared, updating statistics, so it keeps M small (its loop had
// one env) and picks M dividing the episode count so that every env runs the same number of episodes.
int StudyParallelism(int episodes) {
  for (int m = std::min(episodes, 64); m > 1; --m) {
    if (episodes % m == 0) return m;
  }
  return 1;
}

struct Accumulator {
  int episodes = 0, successes = 0, solvable = 0, solvable_success = 0;
  double steps = 0, steps_success = 0, ret = 0, ratio = 0, ratio_success = 0, norm_reward = 0;
};

}  // namespace

EvalResult Evaluate(const nn::ActorCritic& net, std::span<const float> params, const VecNormalize& trained_norm,
                    const engine::EnvConfig& env_config, const EvalOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  if (opt.episodes < 1) throw std::invalid_argument("eval episodes must be >= 1 (got " + std::to_string(opt.episodes) + ")");
  const bool study = opt.study_protocol;
  const bool deterministic = opt.deterministic && !study;
  const int M = study ? StudyParallelism(opt.episodes) : std::min(opt.episodes, std::max(1, opt.max_parallel));
  const int D = env_config.ObsSize();

  engine::BatchedEnv env(env_config, M, opt.seed);
  env.Reset();
  // The clean protocol normalizes with the trained statistics, frozen; the study protocol keeps updating a copy.
  VecNormalize norm(D, M, trained_norm.config(), trained_norm.gamma());
  {
    VecNormalizeState st = trained_norm.ExportState();
    st.returns.assign(M, 0.0);
    norm.ImportState(st);
  }
  norm.set_training(study);

  std::vector<int> quota(M), active(M), bfs(M);
  for (int e = 0; e < M; ++e) {
    quota[e] = opt.episodes / M + (e < opt.episodes % M ? 1 : 0);
    active[e] = e;
    bfs[e] = engine::ShortestPath(env.layout(e)).value_or(-1);
  }
  active.erase(std::remove_if(active.begin(), active.end(), [&](int e) { return quota[e] == 0; }), active.end());

  std::vector<float> raw(static_cast<size_t>(M) * D), normed(static_cast<size_t>(M) * D);
  std::vector<float> episode_norm_reward(M, 0.0f), raw_rewards(M), norm_rewards(M);
  std::vector<uint8_t> dones(M), actions(M, 0);
  nn::Matrix X(D, M);
  const int n_chunks = (M + kChunk - 1) / kChunk;
  std::vector<PolicyStep> actors(n_chunks);
  for (PolicyStep& p : actors) p.Reserve(net, kChunk, false);
  nn::PackedPolicy packed;
  const nn::PackedParams policy = packed.Pack(net, params.data());

  auto to_float = [&](std::span<const uint8_t> obs) {
    for (size_t i = 0; i < obs.size(); ++i) raw[i] = static_cast<float>(obs[i]);
  };
  to_float(env.obs());
  if (study) {
    norm.OnReset(raw.data(), normed.data());
  } else {
    norm.NormalizeObs(raw.data(), normed.data(), M);
  }

  Accumulator acc;
  const int max_steps = env_config.MaxSteps();
  for (uint64_t step = 0; !active.empty(); ++step) {
    // Study protocol: every env acts (all of them move the statistics); clean: only envs with episodes left.
    const int n = study ? M : static_cast<int>(active.size());
    for (int k = 0; k < n; ++k) {
      const int e = study ? k : active[k];
      std::copy_n(normed.data() + static_cast<size_t>(e) * D, D, X.col(k).data());
    }
    const int chunks = (n + kChunk - 1) / kChunk;
    const ActionDraw draw{.greedy = deterministic, .seed = opt.seed, .step = step};
    tbb::parallel_for(0, chunks, [&](int c) {
      const int b = c * kChunk, len = std::min(kChunk, n - b);
      const auto env_of = [&](int k) { return study ? b + k : active[b + k]; };
      actors[c].Act(net, policy, X.middleCols(b, len), draw, env_of);
      for (int k = 0; k < len; ++k) actions[env_of(k)] = static_cast<uint8_t>(actors[c].actions()[k]);
    });
    env.Step(actions);
    const auto term = env.terminated(), trunc = env.truncated();
    to_float(env.obs());
    if (study) {
      for (int e = 0; e < M; ++e) {
        dones[e] = term[e] | trunc[e];
        raw_rewards[e] = static_cast<float>(env.reward()[e]);
      }
      norm.OnStep(raw.data(), raw_rewards.data(), dones.data(), normed.data(), norm_rewards.data());
    } else {
      for (int e : active) {
        norm.NormalizeObs(raw.data() + static_cast<size_t>(e) * D, normed.data() + static_cast<size_t>(e) * D, 1);
      }
    }
    for (size_t k = 0; k < active.size();) {
      const int e = active[k];
      if (study) episode_norm_reward[e] += norm_rewards[e];
      if (!(term[e] | trunc[e])) {
        ++k;
        continue;
      }
      const bool success = term[e] != 0;
      const int steps = success ? env.episode_length()[e] : max_steps;
      ++acc.episodes;
      acc.steps += steps;
      acc.ret += env.episode_return()[e];
      acc.norm_reward += episode_norm_reward[e];
      episode_norm_reward[e] = 0;
      if (success) ++acc.successes, acc.steps_success += steps;
      if (bfs[e] > 0) {
        ++acc.solvable;
        acc.ratio += static_cast<double>(steps) / bfs[e];
        if (success) ++acc.solvable_success, acc.ratio_success += static_cast<double>(steps) / bfs[e];
      }
      if (--quota[e] == 0) {
        active[k] = active.back();  // order of the active list changes nothing: draws are keyed by env
        active.pop_back();
      } else {
        bfs[e] = engine::ShortestPath(env.layout(e)).value_or(-1);
        ++k;
      }
    }
  }

  const double nan = std::numeric_limits<double>::quiet_NaN();
  EvalResult r;
  r.episodes = acc.episodes;
  r.deterministic = deterministic;
  r.study_protocol = study;
  r.success_rate = static_cast<double>(acc.successes) / acc.episodes;
  r.mean_steps = acc.steps / acc.episodes;
  r.mean_steps_success = acc.successes ? acc.steps_success / acc.successes : nan;
  r.mean_return = acc.ret / acc.episodes;
  r.optimality_ratio = acc.solvable ? acc.ratio / acc.solvable : nan;
  r.optimality_ratio_success = acc.solvable_success ? acc.ratio_success / acc.solvable_success : nan;
  r.solvable_fraction = static_cast<double>(acc.solvable) / acc.episodes;
  r.study_avg_reward = study ? acc.norm_reward / acc.episodes : nan;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

std::string ToJson(const EvalResult& r) {
  auto num = [](double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); };
  nlohmann::json j = {
      {"episodes", r.episodes},
      {"deterministic", r.deterministic},
      {"study_protocol", r.study_protocol},
      {"success_rate", num(r.success_rate)},
      {"mean_steps", num(r.mean_steps)},
      {"mean_steps_success", num(r.mean_steps_success)},
      {"mean_return", num(r.mean_return)},
      {"optimality_ratio", num(r.optimality_ratio)},
      {"optimality_ratio_success", num(r.optimality_ratio_success)},
      {"solvable_fraction", num(r.solvable_fraction)},
      {"study_avg_reward", num(r.study_avg_reward)},
      {"seconds", num(r.seconds)},
  };
  return j.dump();
}

}  // namespace gridppo::ppo
