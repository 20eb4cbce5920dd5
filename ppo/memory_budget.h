// The memory a run's rollout storage needs, computed from the config before anything is allocated: Config ->
// slab count x transitions x bytes per transition (trajectory_slab.h's columns) + the learner's per-sample columns
// -> compared with /proc/meminfo's MemAvailable -> a ConfigError naming the keys, the bytes needed and the bytes
// available, instead of std::bad_alloc (or the OOM killer) half-way through building the learner.
//
// Threading: pure functions (AvailableMemoryBytes reads /proc).
#pragma once

#include <cstdint>
#include <optional>

#include "ppo/config.h"

namespace gridppo::ppo {

// Bytes of the trajectory slabs (multi_batch of them; (max_policy_lag + 1) * multi_batch in async mode) and of the
// learner's per-sample columns. A lower bound of the run's memory: the network, Adam and the envs come on top.
std::uint64_t RolloutBufferBytes(const Config& cfg);
// MemAvailable from /proc/meminfo in bytes, or nullopt where it cannot be read.
std::optional<std::uint64_t> AvailableMemoryBytes();
// Throws ConfigError when RolloutBufferBytes(cfg) exceeds available (AvailableMemoryBytes() when nullopt is passed;
// no check when that is unknown too).
void CheckRolloutMemory(const Config& cfg, std::optional<std::uint64_t> available = std::nullopt);

}  // namespace gridppo::ppo
