// Twelve independent chains of one vector instruction, kept in registers: the peak rate of that instruction on this
// core, with no memory traffic. Twelve fill two pipelines at up to six cycles' latency. The host probe
// (host_probe.h: what a second thread adds to pure compute) and the benchmark of each precision's multiply-adds
// (bench/precision_benchmark.cc) time their instruction through this one loop. Header-only, no state: any thread.
#pragma once
#include <array>

#if defined(__AVX__) || defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace gridppo::engine {

// Hides v's value from the compiler without a trip through memory (benchmark::DoNotOptimize makes a vector wider
// than a pointer a memory operand, and the loop would time store-to-load forwarding instead).
#if defined(__AVX512F__)
inline void KeepInRegister(__m512& v) { asm volatile("" : "+v"(v)); }
#endif
#if defined(__AVX__)
inline void KeepInRegister(__m256& v) { asm volatile("" : "+x"(v)); }
#endif
#if defined(__SSE__)
inline void KeepInRegister(float& v) { asm volatile("" : "+x"(v)); }
#else
inline void KeepInRegister(float& v) { asm volatile("" : "+g"(v)); }
#endif

// Runs `rounds` rounds of v = step(v) on twelve chains started at start(0..11); returns the chains' last values.
// Named variables rather than an array: GCC keeps an array that an asm statement reads in memory.
template <class Lanes, class Start, class Step>
std::array<Lanes, 12> RunTwelveChains(long rounds, Start start, Step step) {
  Lanes a0 = start(0), a1 = start(1), a2 = start(2), a3 = start(3), a4 = start(4), a5 = start(5), a6 = start(6),
        a7 = start(7), a8 = start(8), a9 = start(9), a10 = start(10), a11 = start(11);
  for (long r = 0; r < rounds; ++r) {
    a0 = step(a0), a1 = step(a1), a2 = step(a2), a3 = step(a3), a4 = step(a4), a5 = step(a5);
    a6 = step(a6), a7 = step(a7), a8 = step(a8), a9 = step(a9), a10 = step(a10), a11 = step(a11);
    // So the loop cannot be folded.
    KeepInRegister(a0), KeepInRegister(a1), KeepInRegister(a2), KeepInRegister(a3), KeepInRegister(a4);
    KeepInRegister(a5), KeepInRegister(a6), KeepInRegister(a7), KeepInRegister(a8), KeepInRegister(a9);
    KeepInRegister(a10), KeepInRegister(a11);
  }
  return {a0, a1, a2, a3, a4, a5, a6, a7, a8, a9, a10, a11};
}

}  // namespace gridppo::engine
