// Slot ring throughput: P producer threads (one block each) -> ring of slabs -> one consumer, in transitions/s.
// Each transition carries a 147-byte uint8 obs (the 7x7x3 view) plus scalar columns like the ones the actors write
// (action, log_prob, value, reward, flags, version); the consumer reads every obs byte (a checksum), as the learner
// reads every transition once, so the figure includes the payload's memory traffic on both sides. The payload is
// the benchmark's own: the ring is generic in what a slot holds.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <cstring>
#include <thread>
#include <vector>

#include "engine/slot_ring.h"

namespace gridppo::engine {
namespace {

constexpr int kObs = 147;
constexpr int kSteps = 32;
constexpr int kRing = 4;
constexpr int kSlabsPerIteration = 32;

struct BenchSlab {
  explicit BenchSlab(int envs)
      : n_envs(envs), raw_obs(static_cast<size_t>(kSteps) * envs * kObs), action(N()), terminated(N()), truncated(N()),
        log_prob(N()), value(N()), reward(N()), policy_version(N()) {}
  size_t N() const { return static_cast<size_t>(kSteps) * n_envs; }
  size_t Index(int t, int env) const { return static_cast<size_t>(t) * n_envs + env; }
  int n_envs;
  std::vector<uint8_t> raw_obs, action, terminated, truncated;
  std::vector<float> log_prob, value;
  std::vector<double> reward;
  std::vector<uint32_t> policy_version;
};
using BenchRing = SlotRing<BenchSlab>;

void Produce(BenchRing& buf, int n_envs, int block, int n_blocks, uint64_t first_seq, int slabs) {
  const int per = n_envs / n_blocks;
  const int begin = block * per, end = block + 1 == n_blocks ? n_envs : begin + per;
  for (uint64_t seq = first_seq; seq < first_seq + slabs; ++seq) {
    BenchSlab* s = buf.BeginWrite(seq);
    if (s == nullptr) return;
    for (int t = 0; t < kSteps; ++t) {
      const size_t row = s->Index(t, 0);
      for (int e = begin; e < end; ++e) {
        const size_t i = row + e;
        std::memset(s->raw_obs.data() + i * kObs, static_cast<int>((seq + i) & 0xff), kObs);
        s->action[i] = static_cast<uint8_t>(i % 7);
        s->log_prob[i] = -1.f;
        s->value[i] = 0.5f;
        s->reward[i] = 0.0;
        s->terminated[i] = s->truncated[i] = 0;
        s->policy_version[i] = static_cast<uint32_t>(seq);
      }
    }
    buf.EndWrite(seq);
  }
}

void BM_SlotRingThroughput(benchmark::State& state) {
  const int producers = static_cast<int>(state.range(0));
  const int n_envs = static_cast<int>(state.range(1));
  BenchRing buf(kRing, producers, n_envs);
  uint64_t next = 0;
  uint64_t checksum = 0;
  for (auto _ : state) {
    std::vector<std::thread> threads;
    for (int p = 0; p < producers; ++p) {
      threads.emplace_back([&, p] { Produce(buf, n_envs, p, producers, next, kSlabsPerIteration); });
    }
    for (uint64_t seq = next; seq < next + kSlabsPerIteration; ++seq) {
      BenchSlab* s = buf.Acquire(seq);
      uint64_t sum = 0;
      for (uint8_t b : s->raw_obs) sum += b;
      for (uint8_t a : s->action) sum += a;
      checksum += sum;
      buf.Release(seq);
    }
    for (auto& t : threads) t.join();
    next += kSlabsPerIteration;
  }
  benchmark::DoNotOptimize(checksum);
  const double transitions = static_cast<double>(state.iterations()) * kSlabsPerIteration * kSteps * n_envs;
  state.counters["transitions/s"] = benchmark::Counter(transitions, benchmark::Counter::kIsRate);
  state.counters["GB/s_obs"] = benchmark::Counter(transitions * kObs / 1e9, benchmark::Counter::kIsRate);
}
BENCHMARK(BM_SlotRingThroughput)
    ->ArgNames({"producers", "n_envs"})
    ->ArgsProduct({{1, 2}, {256, 1024, 4096}})
    ->UseRealTime()
    ->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace gridppo::engine
