// Measures ppo/vec_normalize.h: one OnStep (obs stats update + normalized obs + reward scaling) at the phase
// presets' shape, 147 dims, and over more envs, in steps/s; this runs once per env step of every rollout.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <random>
#include <vector>

#include "ppo/vec_normalize.h"

namespace gridppo::ppo {
namespace {

void BM_VecNormalizeOnStep(benchmark::State& state) {
  const int n_envs = static_cast<int>(state.range(0));
  constexpr int kDim = 147;
  VecNormalize vn(kDim, n_envs, NormConfig{}, 0.99);
  std::mt19937 gen(1);
  std::uniform_int_distribution<int> cell(0, 10);
  std::vector<float> obs(static_cast<size_t>(n_envs) * kDim), out(obs.size()), rewards(n_envs, 0.5f),
      norm_rewards(n_envs);
  for (float& x : obs) x = static_cast<float>(cell(gen));
  std::vector<std::uint8_t> dones(n_envs, 0);
  vn.OnReset(obs.data(), out.data());
  for (auto _ : state) {
    vn.OnStep(obs.data(), rewards.data(), dones.data(), out.data(), norm_rewards.data());
    benchmark::DoNotOptimize(out.data());
    benchmark::ClobberMemory();
  }
  state.counters["env_steps/s"] = benchmark::Counter(n_envs, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_VecNormalizeOnStep)->Arg(1)->Arg(16)->Arg(256);

}  // namespace
}  // namespace gridppo::ppo
