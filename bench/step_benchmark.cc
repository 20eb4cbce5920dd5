// Step benchmarks: BatchedEnv::Step with obs written and auto-reset over N envs x {1, 2} threads, the step
// kernel alone without obs, and the obs encoder alone (table-driven vs the per-cell reference).
#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include <Random123/philox.h>

#include <vector>

#include "engine/actions.h"
#include "engine/batched_env.h"
#include "engine/obs_encoder.h"

namespace gridppo::engine {
namespace {

// A pool of random action vectors (all 7 actions), drawn before timing; cycled with a period prime to max_steps.
std::vector<std::vector<uint8_t>> ActionPool(int n, int count) {
  std::vector<std::vector<uint8_t>> pool(count, std::vector<uint8_t>(n));
  r123::Philox4x32 rng;
  for (int k = 0; k < count; ++k)
    for (int e = 0; e < n; ++e) pool[k][e] = rng({{static_cast<uint32_t>(k), static_cast<uint32_t>(e), 0, 0}}, {{5, 0}})[0] % kNumActions;
  return pool;
}

void BM_StepWithObs(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  EnvConfig c;
  c.see_through_walls = state.range(2) != 0;
  tbb::task_arena arena(threads);
  arena.execute([&] {
    BatchedEnv env(c, n, 1);
    const auto pool = ActionPool(n, 61);
    size_t k = 0;
    for (auto _ : state) {
      env.Step(pool[k]);
      k = k + 1 == pool.size() ? 0 : k + 1;
      benchmark::DoNotOptimize(env.obs().data());
      benchmark::ClobberMemory();
    }
  });
  state.SetItemsProcessed(state.iterations() * n);
  state.counters["ns_per_env_step"] =
      benchmark::Counter(static_cast<double>(state.iterations()) * n, benchmark::Counter::kIsRate |
                                                                          benchmark::Counter::kInvert);
}
BENCHMARK(BM_StepWithObs)
    ->ArgNames({"envs", "threads", "see_through"})
    ->ArgsProduct({{1, 64, 1024, 4096, 65536}, {1, 2}, {1}})
    ->Args({4096, 1, 0})
    ->Args({4096, 2, 0})
    ->UseRealTime();

void BM_EncodeObs(benchmark::State& state) {
  EnvConfig c;
  c.wall_prob = 0.2;
  c.see_through_walls = state.range(1) != 0;
  constexpr int kEnvs = 1024;
  GridBatch b(c, kEnvs, 3);
  for (int e = 0; e < kEnvs; ++e) {
    b.ResetEnv(e);
    // Pseudo-random directions, so branch predictors see what a real rollout gives them.
    b.agent_dir[e] = static_cast<uint8_t>((static_cast<uint32_t>(e) * 2654435761u) >> 30);
    b.agent_x[e] = static_cast<uint8_t>(1 + (e / 4) % 8);
    b.agent_y[e] = static_cast<uint8_t>(1 + (e / 32) % 8);
  }
  std::vector<uint8_t> obs(static_cast<size_t>(kEnvs) * c.ObsSize());
  const bool reference = state.range(0) != 0;
  for (auto _ : state) {
    for (int e = 0; e < kEnvs; ++e) {
      uint8_t* o = obs.data() + static_cast<size_t>(e) * c.ObsSize();
      reference ? EncodeObsReference(b, e, o) : EncodeObs(b, e, o);
    }
    benchmark::DoNotOptimize(obs.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kEnvs);
}
BENCHMARK(BM_EncodeObs)->ArgNames({"reference", "see_through"})->ArgsProduct({{0, 1}, {1, 0}});

}  // namespace
}  // namespace gridppo::engine
