// What this host gives right now to pure compute and to reads from the shared last-level cache, on one thread and
// on two threads of a WorkerTeam, alternating:
//   - FMA-only work (twelve register chains, no memory traffic) -> FMAs per second each way and their ratio. It
//     bounds the two-thread speedup of FMA-bound loops (the update's products).
//   - Reads of a buffer past the core's L2 and well inside a shared L3 (4 MiB per thread) -> bytes per second each
//     way. The env's state and outputs (2.3 MiB at 4096 envs) live there, and other tenants' traffic slows it
//     while the FMA rate stays put.
// A shared host moves all of them within minutes (its clock when both cores are busy, other tenants on the same
// cores and caches), so `gridppo bench env` and `bench train` probe before and after their timed runs and print
// the figures beside their own: a figure can then be read against what the host allowed in the same minutes.
//
// Threading: RunFmaChains is safe from any thread; MeasureHostScaling drives `team` and so follows its owner rule.
#pragma once

#include <cstddef>

#include "engine/worker_team.h"

namespace gridppo::engine {

// `rounds` rounds of twelve chains of the widest float FMA of the build: AVX-512 (16 lanes), AVX2 + FMA (8), or
// else std::fma (1).
int FmaLanes();
struct FmaChainsResult {
  double fmas = 0;   // multiply-adds done, counted per float lane
  float sink = 0;    // depends on every chain, so the work cannot be dropped
};
FmaChainsResult RunFmaChains(long rounds);

// Sums `passes` passes over data[0, n / 64 * 64) into 64 partial sums: the adds vectorize without reassociation,
// and four AVX-512 vectors (eight AVX2 ones) of them keep enough loads in flight to time the cache, not one chain
// of adds. sink is their sum in order.
struct ReadsResult {
  double bytes = 0;  // bytes read
  float sink = 0;
};
ReadsResult ReadBuffer(const float* data, std::size_t n, int passes);

struct HostScaling {
  double fma_per_s_one = 0;    // one thread, median of the alternations
  double fma_per_s_two = 0;    // two threads together
  double ratio = 0;            // median of the alternations' two / one
  double read_bytes_per_s_one = 0;  // ReadBuffer over 4 MiB, one thread
  double read_bytes_per_s_two = 0;  // two threads together, a buffer each
};
// `alternations` times: RunFmaChains for about `seconds` on the owner alone, then on two indices of `team` (which
// must have two threads), then ReadBuffer the same two ways. Throws std::invalid_argument for a team of another
// size, seconds outside (0, 3600] or alternations < 1.
HostScaling MeasureHostScaling(WorkerTeam& team, double seconds, int alternations);

}  // namespace gridppo::engine
