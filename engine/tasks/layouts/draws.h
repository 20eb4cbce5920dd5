// Draws: one episode's layout randomness. Philox4x64(key = seed, counter = {kRngTaskLayout, env, episode, block})
// -> 32-bit words in order -> exact uniform integers (Lemire's multiply with rejection), in the order a generator
// asks for them. Every generator of engine/tasks/ draws through one of these, so a layout depends only on
// (seed, env index, episode index). Plain value type: one per generation, on the generating thread.
#pragma once
#include <Random123/philox.h>

#include <cassert>
#include <cstdint>

#include "engine/rng_domains.h"

namespace gridppo::engine {

class Draws {
 public:
  Draws(uint64_t seed, uint64_t env, uint64_t episode) : key_{{seed, 0}}, env_(env), episode_(episode) {}

  // Uniform in [lo, hi), like np_random.integers(lo, hi) / _rand_int(lo, hi). Unbiased: rejection on the low word.
  int Int(int lo, int hi) {
    assert(hi > lo);
    const uint32_t n = static_cast<uint32_t>(hi - lo);
    uint64_t m = uint64_t{Next()} * n;
    if (static_cast<uint32_t>(m) < n) {
      const uint32_t threshold = (0u - n) % n;
      while (static_cast<uint32_t>(m) < threshold) m = uint64_t{Next()} * n;
    }
    return lo + static_cast<int>(m >> 32);
  }
  // _rand_bool: True with probability 1/2.
  bool Bool() { return Int(0, 2) == 0; }

 private:
  uint32_t Next() {
    if (used_ == 8) {
      words_ = rng_({{kRngTaskLayout, env_, episode_, block_++}}, key_);
      used_ = 0;
    }
    const uint32_t u = static_cast<uint32_t>(words_[used_ >> 1] >> ((used_ & 1) * 32));
    ++used_;
    return u;
  }

  r123::Philox4x64 rng_;
  r123::Philox4x64::key_type key_;
  uint64_t env_, episode_, block_ = 0;
  r123::Philox4x64::ctr_type words_{};
  int used_ = 8;
};

}  // namespace gridppo::engine
