// Overflow-checked integer arithmetic for the config's derived sizes (n_steps * n_envs * multi_batch, the budget
// rounded up to whole updates, seed + eval_seed_offset, the async ring): std::nullopt instead of signed overflow,
// which is undefined behaviour. Validate() turns a nullopt into a ConfigError naming the keys.
//
// Threading: pure functions.
#pragma once

#include <cstdint>
#include <optional>

namespace gridppo::ppo {

inline std::optional<std::int64_t> CheckedMul(std::int64_t a, std::int64_t b) {
  std::int64_t r = 0;
  if (__builtin_mul_overflow(a, b, &r)) return std::nullopt;
  return r;
}

inline std::optional<std::int64_t> CheckedAdd(std::int64_t a, std::int64_t b) {
  std::int64_t r = 0;
  if (__builtin_add_overflow(a, b, &r)) return std::nullopt;
  return r;
}

// ceil(a / b) for a >= 0, b >= 1, without forming a + b - 1.
inline std::int64_t CeilDiv(std::int64_t a, std::int64_t b) { return a / b + (a % b != 0 ? 1 : 0); }

}  // namespace gridppo::ppo
