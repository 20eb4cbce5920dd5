// Layout benchmarks: GenerateLayout (the per-episode draw) and its ensure_solvable form, plus ShortestPath.
#include <benchmark/benchmark.h>

#include "engine/layout.h"
#include "engine/shortest_path.h"

namespace gridppo::engine {
namespace {

void BM_GenerateLayout(benchmark::State& state) {
  EnvConfig c;
  c.size = static_cast<int>(state.range(0));
  c.ensure_solvable = state.range(1) != 0;
  c.wall_prob = c.ensure_solvable ? 0.3 : 0.025;
  uint64_t k = 0;
  for (auto _ : state) {
    Layout l = GenerateLayout(c, 7, k & 1023, k >> 10);
    benchmark::DoNotOptimize(l);
    ++k;
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_GenerateLayout)->ArgNames({"size", "ensure_solvable"})->ArgsProduct({{5, 10, 16}, {0, 1}});

void BM_ShortestPath(benchmark::State& state) {
  EnvConfig c;
  c.size = static_cast<int>(state.range(0));
  c.wall_prob = 0.2;
  std::vector<Layout> layouts;
  for (int k = 0; k < 256; ++k) layouts.push_back(GenerateLayout(c, 1, k, 0));
  size_t k = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(ShortestPath(layouts[k++ & 255]));
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ShortestPath)->Arg(10)->Arg(16);

}  // namespace
}  // namespace gridppo::engine
