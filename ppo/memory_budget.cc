// RolloutBufferBytes mirrors TrajectorySlab's columns; the sizes are products of validated config values, each at
// most 2^31 transitions, so they fit in 64 bits.
#include "ppo/memory_budget.h"

#include <fmt/format.h>

#include <sys/resource.h>

#include <exception>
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

namespace {

// The first number of a file's first line ("max" and anything unreadable: nullopt).
std::optional<std::uint64_t> ReadNumber(const std::string& path) {
  std::ifstream in(path);
  std::string word;
  if (!(in >> word) || word.empty() || word.find_first_not_of("0123456789") != std::string::npos) return std::nullopt;
  try {
    return std::stoull(word);
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

// The "Key:   N kB" line of a /proc file, in bytes.
std::optional<std::uint64_t> ProcKilobytes(const char* path, const std::string& key) {
  std::ifstream in(path);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(key, 0) == 0) {
      try {
        return std::stoull(line.substr(key.size())) * 1024;
      } catch (const std::exception&) {
        return std::nullopt;
      }
    }
  }
  return std::nullopt;
}

// The cgroup v2 directory of this process ("0::/user.slice/..." in /proc/self/cgroup), or "".
std::string CgroupDirectory() {
  std::ifstream in("/proc/self/cgroup");
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("0::", 0) == 0) return "/sys/fs/cgroup" + line.substr(3);
  }
  return {};
}

std::string Bytes(std::uint64_t b) { return fmt::format("{} bytes", b); }

}  // namespace

MemoryLimits ReadMemoryLimits() {
  MemoryLimits l;
  l.mem_available = ProcKilobytes("/proc/meminfo", "MemAvailable:");
  if (rlimit r{}; ::getrlimit(RLIMIT_AS, &r) == 0 && r.rlim_cur != RLIM_INFINITY) {
    l.address_space_limit = static_cast<std::uint64_t>(r.rlim_cur);
    l.address_space_used = ProcKilobytes("/proc/self/status", "VmSize:");
  }
  if (const std::string dir = CgroupDirectory(); !dir.empty()) {
    l.cgroup_max = ReadNumber(dir + "/memory.max");  // "max" when unlimited
    if (l.cgroup_max) l.cgroup_current = ReadNumber(dir + "/memory.current");
  }
  return l;
}

std::optional<AvailableBytes> TightestLimit(const MemoryLimits& l) {
  std::optional<AvailableBytes> best;
  auto consider = [&](std::uint64_t bytes, std::string limit) {
    if (!best || bytes < best->bytes) best = AvailableBytes{bytes, std::move(limit)};
  };
  if (l.mem_available) consider(*l.mem_available, "MemAvailable");
  if (l.address_space_limit) {
    // Address space, not resident memory: what is mapped already counts against the limit.
    const std::uint64_t used = l.address_space_used.value_or(0);
    consider(*l.address_space_limit > used ? *l.address_space_limit - used : 0,
             fmt::format("RLIMIT_AS, the address-space limit of {} less the {} this process maps",
                         Bytes(*l.address_space_limit), Bytes(used)));
  }
  if (l.cgroup_max) {
    const std::uint64_t used = l.cgroup_current.value_or(0);
    consider(*l.cgroup_max > used ? *l.cgroup_max - used : 0,
             fmt::format("the cgroup's memory.max of {} less its memory.current of {}", Bytes(*l.cgroup_max),
                         Bytes(used)));
  }
  return best;
}

std::optional<AvailableBytes> AvailableMemory() { return TightestLimit(ReadMemoryLimits()); }

void CheckRolloutMemory(const Config& cfg, std::optional<AvailableBytes> available) {
  if (!available) available = AvailableMemory();
  if (!available) return;
  const std::uint64_t need = RolloutBufferBytes(cfg);
  if (need <= available->bytes) return;
  const std::string slabs =
      cfg.run.mode == RunMode::kAsync ? "(run.max_policy_lag + 1) * oppo.multi_batch" : "oppo.multi_batch";
  throw ConfigError(fmt::format(
      "env.n_envs * ppo.n_steps = {} * {} transitions per rollout, times {} = {} rollouts, need {} bytes ({:.1f} GiB) "
      "of rollout buffers, more than the {} bytes ({:.1f} GiB) available ({})",
      cfg.env.n_envs, cfg.ppo.n_steps, slabs,
      cfg.oppo.multi_batch * (cfg.run.mode == RunMode::kAsync ? cfg.run.max_policy_lag + 1 : 1), need,
      static_cast<double>(need) / (1 << 30), available->bytes, static_cast<double>(available->bytes) / (1 << 30),
      available->limit));
}

}  // namespace gridppo::ppo
