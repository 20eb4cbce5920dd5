// Measures ppo/elliptical_bonus.h: one Observe (bonus of a 64-wide feature vector, then the Sherman-Morrison
// update of Lambda^{-1}), the per-env-step cost the elliptical presets add to the rollout.
#include <benchmark/benchmark.h>

#include <random>
#include <vector>

#include "ppo/elliptical_bonus.h"

namespace gridppo::ppo {
namespace {

void BM_Observe(benchmark::State& state) {
  const int dim = static_cast<int>(state.range(0));
  EllipticalBonus bonus(dim, 1.0, 1);
  // tanh features in [-1, 1], cycled so that Lambda keeps growing as it does over a rollout.
  std::mt19937 gen(1);
  std::uniform_real_distribution<float> d(-1.0f, 1.0f);
  std::vector<float> phi(static_cast<size_t>(dim) * 1024);
  for (float& v : phi) v = d(gen);
  size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(bonus.Observe(0, phi.data() + (i++ % 1024) * dim));
  }
  state.counters["observes/s"] = benchmark::Counter(1.0, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_Observe)->Arg(64);

}  // namespace
}  // namespace gridppo::ppo
