// Fisher-Yates shuffles from counter-based Philox words (see random_stream.h).
#include "ppo/random_stream.h"

#include <numeric>
#include <utility>

namespace gridppo::ppo {

void RandomPermutation(uint64_t seed, uint64_t tag, uint64_t a, uint64_t b, std::span<int32_t> out) {
  std::iota(out.begin(), out.end(), 0);
  r123::Philox4x64::ctr_type words{};
  const size_t n = out.size();
  for (size_t k = 0; k + 1 < n; ++k) {
    if (k % 4 == 0) words = PhiloxWords(seed, tag, a, b, k / 4);
    const uint64_t remaining = n - k;
    // Multiply-shift maps 64 random bits onto [0, remaining) with bias below 2^-40 for any buffer we use.
    const uint64_t j = k + MulShift(words[k % 4], remaining);
    std::swap(out[k], out[j]);
  }
}

}  // namespace gridppo::ppo
