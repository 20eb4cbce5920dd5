// Measures engine/worker_team.h on this host: what one fork-join of a two-thread team costs, and how much a second
// thread adds to work that only computes (register-only FMAs, no memory traffic). The second bounds the two-thread
// speedup of FMA-bound loops (the update's products) on this host: where its two CPUs share a core's pipelines or
// power budget it is well below 2. Other work (the env step's loads and byte shuffles) can scale differently, but a
// ratio well below 2 here says the host, not the code, takes the second thread's share. Both run in the same run,
// so the ratio of BM_TeamFmaOnly/threads:2 over threads:1 is measured under the same load. FMAs count lanes.
#include <benchmark/benchmark.h>

#if defined(__AVX2__) || defined(__AVX512F__)
#include <immintrin.h>
#endif

#include "engine/worker_team.h"

namespace gridppo::engine {
namespace {

// 12 independent FMA chains: enough to fill two FMA ports at four cycles' latency, all in registers.
// KeepInRegister hides v's value from the compiler without a trip through memory (benchmark::DoNotOptimize makes
// a vector wider than a pointer a memory operand, and the loop would time store-to-load forwarding instead).
#if defined(__AVX512F__)
using Lanes = __m512;
inline void KeepInRegister(Lanes& v) { asm volatile("" : "+v"(v)); }
inline Lanes Splat(float v) { return _mm512_set1_ps(v); }
inline Lanes Fma(Lanes a, Lanes b, Lanes c) { return _mm512_fmadd_ps(a, b, c); }
inline float First(Lanes v) { return _mm512_cvtss_f32(v); }
#elif defined(__AVX2__) && defined(__FMA__)
using Lanes = __m256;
inline void KeepInRegister(Lanes& v) { asm volatile("" : "+x"(v)); }
inline Lanes Splat(float v) { return _mm256_set1_ps(v); }
inline Lanes Fma(Lanes a, Lanes b, Lanes c) { return _mm256_fmadd_ps(a, b, c); }
inline float First(Lanes v) { return _mm256_cvtss_f32(v); }
#else
using Lanes = float;
inline void KeepInRegister(Lanes& v) { benchmark::DoNotOptimize(v); }
inline Lanes Splat(float v) { return v; }
inline Lanes Fma(Lanes a, Lanes b, Lanes c) { return a * b + c; }
inline float First(Lanes v) { return v; }
#endif
constexpr int kChains = 12;
constexpr long kRounds = 200000;  // 2.4 M vector FMAs per index: far longer than a fork-join

float FmaOnly() {
  // Twelve named chains rather than an array: GCC keeps an array that an asm statement reads in memory.
  Lanes a0 = Splat(1.000f), a1 = Splat(1.001f), a2 = Splat(1.002f), a3 = Splat(1.003f), a4 = Splat(1.004f),
        a5 = Splat(1.005f), a6 = Splat(1.006f), a7 = Splat(1.007f), a8 = Splat(1.008f), a9 = Splat(1.009f),
        a10 = Splat(1.010f), a11 = Splat(1.011f);
  const Lanes m = Splat(0.9999f), c = Splat(1e-4f);
  for (long r = 0; r < kRounds; ++r) {
    a0 = Fma(a0, m, c), a1 = Fma(a1, m, c), a2 = Fma(a2, m, c), a3 = Fma(a3, m, c), a4 = Fma(a4, m, c);
    a5 = Fma(a5, m, c), a6 = Fma(a6, m, c), a7 = Fma(a7, m, c), a8 = Fma(a8, m, c), a9 = Fma(a9, m, c);
    a10 = Fma(a10, m, c), a11 = Fma(a11, m, c);
    // So the loop cannot be folded.
    KeepInRegister(a0), KeepInRegister(a1), KeepInRegister(a2), KeepInRegister(a3), KeepInRegister(a4);
    KeepInRegister(a5), KeepInRegister(a6), KeepInRegister(a7), KeepInRegister(a8), KeepInRegister(a9);
    KeepInRegister(a10), KeepInRegister(a11);
  }
  return First(a0) + First(a1) + First(a2) + First(a3) + First(a4) + First(a5) + First(a6) + First(a7) +
         First(a8) + First(a9) + First(a10) + First(a11);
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
