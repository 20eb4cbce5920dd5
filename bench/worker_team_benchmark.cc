// Measures engine/worker_team.h on this host: what one fork-join of a two-thread team costs, and how much a second
// thread adds to work that only computes (register-only FMAs, no memory traffic). The second bounds the two-thread
// speedup of FMA-bound loops (the update's products) on this host: where its two CPUs share a core's pipelines or
// power budget it is well below 2. Other work (the env step's loads and byte shuffles) can scale differently, but a
// ratio well below 2 here says the host, not the code, takes the second thread's share. Both run in the same run,
// so the ratio of BM_TeamFmaOnly/threads:2 over threads:1 is measured under the same load. FMAs count lanes. The FMA
// loop is engine/host_probe.h's, the one `gridppo bench` probes the host with before and after its timed runs.
#include <benchmark/benchmark.h>

#include "engine/host_probe.h"
#include "engine/worker_team.h"

namespace gridppo::engine {
namespace {

constexpr long kRounds = 200000;  // 2.4 M vector FMAs per index: far longer than a fork-join

// One Run of `threads` indices, each the same FMA loop: FMAs/s over all threads. threads:2 / threads:1 is the
// host's scaling for compute-only work.
void BM_TeamFmaOnly(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  WorkerTeam team(threads);
  FmaChainsResult runs[8] = {};
  for (auto _ : state) {
    team.Run(threads, [&](int i) { runs[i] = RunFmaChains(kRounds); });
    benchmark::DoNotOptimize(runs);
  }
  double fmas = 0;  // per iteration, as RunFmaChains counts them
  for (int i = 0; i < threads; ++i) fmas += runs[i].fmas;
  state.counters["fma/s"] = benchmark::Counter(fmas, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["fma/s/thread"] = benchmark::Counter(fmas / threads, benchmark::Counter::kIsIterationInvariantRate);
}
BENCHMARK(BM_TeamFmaOnly)->ArgName("threads")->Arg(1)->Arg(2)->UseRealTime()->MinTime(0.5);

// Back-to-back fork-joins of two empty indices: the team's hand-off to the second CPU and back, the fixed cost of
// every parallel step (the learner takes two per minibatch, the env one per vector step).
void BM_TeamForkJoin(benchmark::State& state) {
  WorkerTeam team(2);
  struct alignas(64) Hits {
    int n = 0;
  };
  Hits hits[2];  // a line each, so the bodies' writes add no traffic of their own
  for (auto _ : state) {
    team.Run(2, [&](int i) { ++hits[i].n; });
    benchmark::DoNotOptimize(hits);
  }
}
BENCHMARK(BM_TeamForkJoin)->UseRealTime();

}  // namespace
}  // namespace gridppo::engine
