// FMA chains and buffer reads on one and two threads; see host_probe.h.
#include "engine/host_probe.h"

#if defined(__AVX__) || defined(__AVX512F__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <stdexcept>
#include <vector>

#include "engine/register_chains.h"

namespace gridppo::engine {
namespace {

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
// A build without FMA instructions: std::fma keeps the single rounding (through libm), so the chains compute the
// same numbers everywhere, at whatever speed that costs.
using Lanes = float;
inline Lanes Splat(float v) { return v; }
inline Lanes Fma(Lanes a, Lanes b, Lanes c) { return std::fma(a, b, c); }
inline float First(Lanes v) { return v; }
#endif

double Median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

int FmaLanes() { return static_cast<int>(sizeof(Lanes) / sizeof(float)); }

FmaChainsResult RunFmaChains(long rounds) {
  const Lanes m = Splat(0.9999f), c = Splat(1e-4f);
  const auto chains = RunTwelveChains<Lanes>(
      rounds, [](int i) { return Splat(1.0f + 0.001f * static_cast<float>(i)); },
      [&](Lanes a) { return Fma(a, m, c); });
  FmaChainsResult r;
  for (const Lanes& v : chains) r.sink += First(v);
  r.fmas = static_cast<double>(rounds) * static_cast<double>(chains.size()) * FmaLanes();
  return r;
}

ReadsResult ReadBuffer(const float* data, std::size_t n, int passes) {
  constexpr std::size_t kSums = 64;
  float acc[kSums] = {};
  for (int p = 0; p < passes; ++p) {
    for (std::size_t i = 0; i + kSums <= n; i += kSums) {
      for (std::size_t j = 0; j < kSums; ++j) acc[j] += data[i + j];
    }
  }
  ReadsResult r;
  for (const float a : acc) r.sink += a;
  r.bytes = static_cast<double>(passes) * static_cast<double>(n / kSums * kSums) * sizeof(float);
  return r;
}

HostScaling MeasureHostScaling(WorkerTeam& team, double seconds, int alternations) {
  if (team.threads() != 2) throw std::invalid_argument("MeasureHostScaling needs a team of two threads");
  if (!(seconds > 0 && seconds <= 3600) || alternations < 1) {
    throw std::invalid_argument("MeasureHostScaling needs seconds in (0, 3600] and alternations >= 1");
  }
  using Clock = std::chrono::steady_clock;
  const auto since = [](Clock::time_point t) {
    return std::max(std::chrono::duration<double>(Clock::now() - t).count(), 1e-9);
  };
  // How many of `unit` make `seconds` on one thread: doubled until a run takes a millisecond (or `seconds`), so one
  // preemption cannot skew it much; both sides then do that many per thread. Clamped to an int's range.
  const auto calibrate = [&](long unit, auto run) {
    const double target = std::min(1e-3, seconds);
    long n = unit;
    for (;;) {
      const auto t0 = Clock::now();
      run(n);
      const double took = since(t0);
      if (took >= target || n > INT_MAX / 2) {
        return std::clamp(static_cast<long>(std::min(static_cast<double>(n) * seconds / took, 1.0 * INT_MAX)), unit,
                          static_cast<long>(INT_MAX));
      }
      n *= 2;
    }
  };
  constexpr std::size_t kReadFloats = std::size_t{1} << 20;  // 4 MiB a thread
  std::vector<float> buffers[2] = {std::vector<float>(kReadFloats, 1.0f), std::vector<float>(kReadFloats, 2.0f)};
  volatile float sink = 0;
  const long rounds = calibrate(20000, [&](long n) { sink = sink + RunFmaChains(n).sink; });
  const int passes = static_cast<int>(
      calibrate(2, [&](long n) { sink = sink + ReadBuffer(buffers[0].data(), kReadFloats, static_cast<int>(n)).sink; }));
  std::vector<double> one, two, ratio, read_one, read_two;
  for (int a = 0; a < alternations; ++a) {
    auto start = Clock::now();
    const FmaChainsResult f1 = RunFmaChains(rounds);
    one.push_back(f1.fmas / since(start));
    FmaChainsResult f2[2];
    start = Clock::now();
    team.Run(2, [&](int i) { f2[i] = RunFmaChains(rounds); });
    two.push_back((f2[0].fmas + f2[1].fmas) / since(start));
    ratio.push_back(two.back() / one.back());
    start = Clock::now();
    const ReadsResult r1 = ReadBuffer(buffers[0].data(), kReadFloats, passes);
    read_one.push_back(r1.bytes / since(start));
    ReadsResult r2[2];
    start = Clock::now();
    team.Run(2, [&](int i) { r2[i] = ReadBuffer(buffers[i].data(), kReadFloats, passes); });
    read_two.push_back((r2[0].bytes + r2[1].bytes) / since(start));
    sink = sink + f1.sink + f2[0].sink + f2[1].sink + r1.sink + r2[0].sink + r2[1].sink;
  }
  return {.fma_per_s_one = Median(one),
          .fma_per_s_two = Median(two),
          .ratio = Median(ratio),
          .read_bytes_per_s_one = Median(read_one),
          .read_bytes_per_s_two = Median(read_two)};
}

}  // namespace gridppo::engine
