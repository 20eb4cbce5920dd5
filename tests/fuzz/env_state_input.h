// One env_state fuzz input, shared by the libFuzzer harness (env_state_fuzzer.cc) and the regression replay
// (tests/tools/reliability_bad_file_test.cc): bytes -> a restored engine state -> engine::FindStateError -> when it
// passes: the BFS of every env, steps, and the state check after each step.
//
// Input: byte 0 picks the task, byte 1 the env count (1..3), then 3-byte patches (offset lo, offset hi, value) over
// the concatenated state columns of a freshly reset env, then 16 bytes of actions. Patching a valid state keeps most
// inputs near the domain's edges, where a missing check would let a bad index through (ASan/UBSan report it).
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "engine/batched_env.h"
#include "engine/state_check.h"
#include "engine/task.h"

namespace gridppo::fuzz {

// False when a state the check accepted left the domain after a step: the check would then refuse a checkpoint the
// engine itself wrote.
inline bool RunEnvStateInput(const uint8_t* data, size_t size) {
  using namespace gridppo::engine;
  if (size < 2) return true;
  EnvConfig config;
  config.task = static_cast<Task>(data[0] % kNumTasks);
  const int n = 1 + data[1] % 3;
  BatchedEnv env(config, n, 11, /*block_size=*/2);
  std::vector<StateColumn> columns = env.StateColumns();
  size_t total = 0;
  for (const StateColumn& c : columns) total += c.bytes.size();
  size_t at = 2;
  const size_t patches = size >= 18 ? (size - 18) / 3 : 0;
  for (size_t p = 0; p < patches; ++p, at += 3) {
    size_t offset = (static_cast<size_t>(data[at]) | static_cast<size_t>(data[at + 1]) << 8) % total;
    for (StateColumn& c : columns) {
      if (offset < c.bytes.size()) {
        c.bytes[offset] = static_cast<std::byte>(data[at + 2]);
        break;
      }
      offset -= c.bytes.size();
    }
  }
  if (!FindStateError(env).empty()) return true;
  for (int e = 0; e < n; ++e) (void)env.OptimalActions(e);
  std::vector<uint8_t> actions(static_cast<size_t>(n));
  for (; at < size; ++at) {
    for (int e = 0; e < n; ++e) actions[e] = static_cast<uint8_t>((data[at] >> e) % kNumActions);
    env.Step(actions);
    if (!FindStateError(env).empty()) return false;
  }
  for (int e = 0; e < n; ++e) (void)env.OptimalActions(e);
  return true;
}

}  // namespace gridppo::fuzz
