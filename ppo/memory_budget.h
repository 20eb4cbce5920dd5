// The memory a run's rollout storage needs, computed from the config before anything is allocated: Config ->
// slab count x transitions x bytes per transition (trajectory_slab.h's columns) + the learner's per-sample columns
// -> compared with the memory this process can still get, the least of the machine's MemAvailable, its own
// address-space limit (RLIMIT_AS, as `ulimit -v` and `prlimit --as` set) and its cgroup's memory.max -> a
// ConfigError naming the keys, the bytes needed, the bytes available and which limit gave them, instead of
// std::bad_alloc (or the OOM killer) half-way through building the learner.
//
// Threading: pure functions (AvailableMemory reads /proc, /sys/fs/cgroup and getrlimit).
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "ppo/config.h"

namespace gridppo::ppo {

// Bytes of the trajectory slabs (multi_batch of them; (max_policy_lag + 1) * multi_batch in async mode) and of the
// learner's per-sample columns. A lower bound of the run's memory: the network, Adam and the envs come on top.
std::uint64_t RolloutBufferBytes(const Config& cfg);
// Bytes this process can still allocate, and the limit they come from ("MemAvailable", "RLIMIT_AS ...",
// "cgroup memory.max ...").
struct AvailableBytes {
  std::uint64_t bytes = 0;
  std::string limit;
};

// What the limits read, each absent where it cannot be read or is unlimited.
struct MemoryLimits {
  std::optional<std::uint64_t> mem_available;       // /proc/meminfo
  std::optional<std::uint64_t> address_space_limit;  // RLIMIT_AS's soft limit
  std::optional<std::uint64_t> address_space_used;   // this process's VmSize now
  std::optional<std::uint64_t> cgroup_max;           // cgroup v2 memory.max of this process's cgroup
  std::optional<std::uint64_t> cgroup_current;       // and its memory.current
};

// This process's limits, read now.
MemoryLimits ReadMemoryLimits();
// The tightest of the limits (a limit less what is already in use, 0 when that is more), or nullopt when none is
// known.
std::optional<AvailableBytes> TightestLimit(const MemoryLimits& limits);
// TightestLimit(ReadMemoryLimits()).
std::optional<AvailableBytes> AvailableMemory();
// Throws ConfigError when RolloutBufferBytes(cfg) exceeds available (AvailableMemory() when nullopt is passed; no
// check when that is unknown too).
void CheckRolloutMemory(const Config& cfg, std::optional<AvailableBytes> available = std::nullopt);

}  // namespace gridppo::ppo
