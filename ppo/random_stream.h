// The learner's counter-based random numbers: (seed, domain tag, indices) -> Philox4x64 -> uniforms, permutations.
//
// Nothing here has state: action sampling draws u(seed, kRngPolicySample, vector step, env) and minibatch shuffling
// draws from (seed, kRngShuffle, update, epoch). A resumed run therefore needs only the counters it already stores
// (update index, timesteps), and results never depend on which thread asks. Tags live in engine/rng_domains.h so no
// two modules share a stream.
//
// Threading: pure functions; safe from any thread.
#pragma once

#include <Random123/philox.h>
#include <Random123/uniform.hpp>

#include <cstdint>
#include <span>

namespace gridppo::ppo {

inline r123::Philox4x64::ctr_type PhiloxWords(uint64_t seed, uint64_t tag, uint64_t a, uint64_t b, uint64_t c = 0) {
  const r123::Philox4x64::key_type key = {{seed, 0}};
  const r123::Philox4x64::ctr_type ctr = {{tag, a, b, c}};
  return r123::Philox4x64()(ctr, key);
}

// A double in [0, 1) with 53 random bits.
inline double Uniform01(uint64_t word) { return static_cast<double>(word >> 11) * 0x1.0p-53; }

inline double Uniform01(uint64_t seed, uint64_t tag, uint64_t a, uint64_t b) {
  return Uniform01(PhiloxWords(seed, tag, a, b)[0]);
}

// floor(word * n / 2^64): 64 random bits onto [0, n) by multiply-shift (bias below n / 2^64).
inline uint64_t MulShift(uint64_t word, uint64_t n) {
  __extension__ using Uint128 = unsigned __int128;  // a GCC/Clang extension; __extension__ keeps -Wpedantic quiet
  return static_cast<uint64_t>((static_cast<Uint128>(word) * n) >> 64);
}

// Fisher-Yates over `out` (filled with 0..n-1 first); the j-th swap draws from counter (tag, a, b, j / 4).
void RandomPermutation(uint64_t seed, uint64_t tag, uint64_t a, uint64_t b, std::span<int32_t> out);

}  // namespace gridppo::ppo
