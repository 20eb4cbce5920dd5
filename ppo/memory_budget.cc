// RolloutBufferBytes mirrors TrajectorySlab's columns; the sizes are products of validated config values, each at
// most 2^31 transitions, so they fit in 64 bits.
#include "ppo/memory_budget.h"

#include <fmt/format.h>

#include <fstream>
#include <string>

#include "nn/dense_bf16.h"
#include "nn/input_rows.h"

namespace gridppo::ppo {

std::uint64_t RolloutBufferBytes(const Config& cfg) {
  const std::uint64_t obs = static_cast<std::uint64_t>(cfg.env.ObsSize());
  // Per transition: obs (float + uint8), action, log_prob, value, reward (double), terminated, truncated,
  // episode_start, bootstrap_value, bonus, policy_version, episode_return (double), episode_length.
  const std::uint64_t per_transition = obs * (sizeof(float) + 1) + 1 + 4 + 4 + 8 + 1 + 1 + 1 + 4 + 4 + 4 + 8 + 4;
  const std::uint64_t transitions = static_cast<std::uint64_t>(cfg.ppo.n_steps) * cfg.env.n_envs;
  const std::uint64_t per_env_end = obs * (sizeof(float) + 1) + 4 + 1;  // last_obs, last_raw_obs, value, start
  const std::uint64_t slab = transitions * per_transition + static_cast<std::uint64_t>(cfg.env.n_envs) * per_env_end;
  const std::uint64_t ring = cfg.run.mode == RunMode::kAsync ? static_cast<std::uint64_t>(cfg.run.max_policy_lag) + 1 : 1;
  const std::uint64_t slabs = static_cast<std::uint64_t>(cfg.oppo.multi_batch) * ring;
  // The learner's rewards, advantages, returns (float) and permutation (int32) over the whole update, and its copy
  // of the obs: over their live rows in float32 (reserved for all of them), in pair words in bf16.
  const bool skips = cfg.nn.precision == Precision::kFloat32 && nn::kInputRowsExact;  // Learner::SkipsInputRows
  const bool pairs = cfg.nn.precision == Precision::kBf16;  // Learner::PairsObs (or an upper bound: no trunk layers)
  const std::uint64_t pair_words = static_cast<std::uint64_t>(nn::PairedRows(cfg.env.ObsSize()));
  const std::uint64_t live_obs = (skips ? obs : pairs ? pair_words : 0) * sizeof(float);
  const std::uint64_t per_sample = 3 * sizeof(float) + sizeof(std::int32_t) + live_obs;
  return slabs * slab + transitions * cfg.oppo.multi_batch * per_sample;
}

std::optional<std::uint64_t> AvailableMemoryBytes() {
  std::ifstream in("/proc/meminfo");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("MemAvailable:", 0) == 0) return std::stoull(line.substr(13)) * 1024;  // the line is in kB
  }
  return std::nullopt;
}

void CheckRolloutMemory(const Config& cfg, std::optional<std::uint64_t> available) {
  if (!available) available = AvailableMemoryBytes();
  if (!available) return;
  const std::uint64_t need = RolloutBufferBytes(cfg);
  if (need <= *available) return;
  const std::string slabs =
      cfg.run.mode == RunMode::kAsync ? "(run.max_policy_lag + 1) * oppo.multi_batch" : "oppo.multi_batch";
  throw ConfigError(fmt::format(
      "env.n_envs * ppo.n_steps = {} * {} transitions per rollout, times {} = {} rollouts, need {} bytes ({:.1f} GiB) "
      "of rollout buffers, more than the {} bytes ({:.1f} GiB) available (MemAvailable)",
      cfg.env.n_envs, cfg.ppo.n_steps, slabs,
      cfg.oppo.multi_batch * (cfg.run.mode == RunMode::kAsync ? cfg.run.max_policy_lag + 1 : 1), need,
      static_cast<double>(need) / (1 << 30), *available, static_cast<double>(*available) / (1 << 30)));
}

}  // namespace gridppo::ppo
