// Measures engine/worker_team.h on this host: what one fork-join of a two-thread team costs, and how much a second
// thread adds to work that only computes (register-only FMAs, no memory traffic). The second bounds the two-thread
// speedup of FMA-bound loops (the update's products) on this host: where its two CPUs share a core's pipelines or
// power budget it is well below 2. Other work (the env step's loads and byte shuffles) can scale differently, but a
// ratio well below 2 here says the host, not the code, takes the second thread's share. Both run in the same run,
// so the ratio of BM_TeamFmaOnly/threads:2 over threads:1 is measured under the same load. FMAs count lanes.
#include <benchmark/benchmark.h>

#include "register_chains.h"
#include "engine/worker_team.h"

namespace gridppo::engine {
namespace {

// The widest float FMA the build has, as one chain's step.
#if defined(__AVX512F__)
using Lanes = __m512;
inline Lanes Splat(float v) { return _mm512_set1_ps(v); }
inline Lanes Fma(Lanes a, Lanes b, Lanes c) { return _mm512_fmadd_ps(a, b, c); }
inline float First(Lanes v) { return _mm512_cvtss_f32(v); }
#elif defined(__AVX2__) && defined(__FMA__)
using Lanes = __m256;
inline Lanes Splat(float v) { return _mm256_set1_ps(v); }
inline Lanes Fma(Lanes a, Lanes b, Lanes c) { return _mm256_fmadd_ps(a, b, c); }
inline float First(Lanes v) { return _mm256_cvtss_f32(v); }
#else
using Lanes = float;
inline Lanes Splat(float v) { return v; }
inline Lanes Fma(Lanes a, Lanes b, Lanes c) { return a * b + c; }
inline float First(Lanes v) { return v; }
#endif
constexpr int kChains = 12;
constexpr long kRounds = 200000;  // 2.4 M vector FMAs per index: far longer than a fork-join

float FmaOnly() {
  const Lanes m = Splat(0.9999f), c = Splat(1e-4f);
  const auto chains = bench::RunTwelveChains<Lanes>(
      kRounds, [](int i) { return Splat(1.0f + 0.001f * static_cast<float>(i)); },
      [&](Lanes a) { return Fma(a, m, c); });
  float sum = 0.0f;
  for (const Lanes& v : chains) sum += First(v);
  return sum;
}

// One Run of `threads` indices, each the same FMA loop: FMAs/s over all threads. threads:2 / threads:1 is the
// host's scaling for compute-only work.
void BM_TeamFmaOnly(benchmark::State& state) {
  const int threads = static_cast<int>(state.range(0));
  WorkerTeam team(threads);
  float sink[8] = {};
  for (auto _ : state) {
    team.Run(threads, [&](int i) { sink[i] = FmaOnly(); });
    benchmark::DoNotOptimize(sink);
  }
  const double fmas = static_cast<double>(threads) * kRounds * kChains * (sizeof(Lanes) / sizeof(float));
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
