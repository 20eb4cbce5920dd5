// Measures the premise of nn/precision.h's FasterPrecision on this core: how many multiply-adds per second a
// 512-bit float32 FMA (16 per instruction) and a 512-bit vdpbf16ps (32: two bf16 products per float32 lane) give,
// each at its peak (twelve register chains, no memory traffic), in the same run. bf16 products pay off where the
// second rate is near twice the first (AMD Zen 4 and Zen 5), and not where vdpbf16ps issues at half the FMA's rate
// (Intel's Xeons). The network's kernels are compared in actor_critic_benchmark (BM_ForwardBackward/N/0 against
// N/1); this one says why they differ. Built for the compiling CPU (GRIDPPO_NATIVE): without AVX-512 in the build
// (a portable build, or a CPU without it) both cases report an error instead of a figure, and without AVX512_BF16
// the bf16 case does.
#include <benchmark/benchmark.h>

#include "engine/host_probe.h"
#include "engine/register_chains.h"

namespace gridppo::nn {
namespace {

constexpr long kRounds = 1 << 20;  // 12 M instructions per iteration

void BM_PeakMultiplyAdds(benchmark::State& state) {
  const bool bf16 = state.range(0) == 1;
  double madds_per_instruction = 0;
  for (auto _ : state) {
#if defined(__AVX512F__)
    if (!bf16) {  // the host probe's FMA chains, 512 bits wide in an AVX-512 build
      benchmark::DoNotOptimize(engine::RunFmaChains(kRounds).sink);
      madds_per_instruction = engine::FmaLanes();
      continue;
    }
#endif
#if defined(__AVX512BF16__)
    const __m512bh x = (__m512bh)_mm512_set1_epi16(0x3F7F), y = (__m512bh)_mm512_set1_epi16(0x3A83);  // ~1, ~1e-3
    const auto chains = engine::RunTwelveChains<__m512>(
        kRounds, [](int i) { return _mm512_set1_ps(1.0f + 0.001f * static_cast<float>(i)); },
        [&](__m512 a) { return _mm512_dpbf16_ps(a, x, y); });
    benchmark::DoNotOptimize(chains);
    madds_per_instruction = 32;
#else
    state.SkipWithError(bf16 ? "this build has no AVX512_BF16 (GRIDPPO_NATIVE on a CPU with it)"
                             : "this build has no AVX-512 (GRIDPPO_NATIVE on a CPU with it)");
    break;
#endif
  }
  state.counters["madds/s"] =
      benchmark::Counter(12.0 * kRounds * madds_per_instruction, benchmark::Counter::kIsIterationInvariantRate);
  state.SetLabel(bf16 ? "vdpbf16ps" : "vfmadd231ps");
}
BENCHMARK(BM_PeakMultiplyAdds)->ArgName("bf16")->Arg(0)->Arg(1);

}  // namespace
}  // namespace gridppo::nn
