// Domain tags for the counter-based Philox streams: (seed, domain tag, indices...) -> random words.
// Every module draws from philox with key = {seed, 0} and counter word 0 = its own domain tag, so streams never
// overlap whatever the thread count or block size. Add new tags here, never reuse one.
#pragma once
#include <cstdint>

namespace gridppo::engine {

// Layout walls: counter = {kRngLayout, env index, episode index, (redraw index << 32) | block}.
inline constexpr uint64_t kRngLayout = 1;
// Benchmark random actions: counter = {kRngBenchActions, step, env block, 0}.
inline constexpr uint64_t kRngBenchActions = 2;
// Policy action sampling (ppo): counter = {kRngPolicySample, step, env index, 0}.
inline constexpr uint64_t kRngPolicySample = 3;
// Network initialisation (nn): counter = {kRngNnInit, layer, block, 0}.
inline constexpr uint64_t kRngNnInit = 4;
// Minibatch shuffling (ppo): counter = {kRngShuffle, update, epoch, block}.
inline constexpr uint64_t kRngShuffle = 5;
// Minigrid task layouts (task_layout.cc): counter = {kRngTaskLayout, env index, episode index, block}.
inline constexpr uint64_t kRngTaskLayout = 6;
// Dynamic-Obstacles' moves inside a step (engine/tasks/rules/dynamic_obstacles.h):
// counter = {kRngObstacleMoves, env index, episode index, step << 8 | draw}.
inline constexpr uint64_t kRngObstacleMoves = 7;

}  // namespace gridppo::engine
