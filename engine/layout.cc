// Layout generation: Philox4x64(key = seed, counter = {kRngLayout, env, episode, redraw<<32 | block}) -> 32-bit
// uniforms, one per inner cell in x-major order -> wall iff uniform < wall_prob * 2^32.
#include "engine/layout.h"

#include <Random123/philox.h>
#include <fmt/format.h>

#include <bit>
#include <cmath>

#include "engine/rng_domains.h"
#include "engine/shortest_path.h"

namespace gridppo::engine {

int Layout::CountInnerWalls() const {
  int n = 0;
  for (int y = 1; y < size - 1; ++y)
    for (int x = 1; x < size - 1; ++x) n += IsWall(x, y);
  return n;
}

std::string InnerWallError(int size, int64_t x, int64_t y) {
  const int64_t lo = 1, hi = size - 2;
  if (x < lo || x > hi || y < lo || y > hi) return fmt::format("[{}, {}] is outside {}..{}", x, y, lo, hi);
  if (x == 1 && y == 1) return fmt::format("[{}, {}] is on the start", x, y);
  if (x == hi && y == hi) return fmt::format("[{}, {}] is on the goal", x, y);
  return {};
}

Layout EmptyLayout(int size) {
  Layout l;
  l.size = size;
  for (int i = 0; i < size; ++i) {
    l.SetWall(i, 0, true);
    l.SetWall(i, size - 1, true);
    l.SetWall(0, i, true);
    l.SetWall(size - 1, i, true);
  }
  return l;
}

Layout DrawLayout(const EnvConfig& config, uint64_t seed, uint64_t env_index, uint64_t episode_index,
                  uint32_t redraw_index) {
  using Philox = r123::Philox4x64;
  Philox rng;
  const Philox::key_type key = {{seed, 0}};
  // P(wall) = threshold / 2^32, within 2^-33 of wall_prob; wall_prob = 1 gives threshold 2^32 (always wall).
  const uint64_t threshold = static_cast<uint64_t>(std::llround(config.wall_prob * 4294967296.0));
  Layout l = EmptyLayout(config.size);
  const int gx = config.GoalX(), gy = config.GoalY();
  uint32_t block = 0;
  Philox::ctr_type words{};
  int used = 8;  // 32-bit halves consumed from `words`
  for (int x = 1; x < config.size - 1; ++x) {
    for (int y = 1; y < config.size - 1; ++y) {
      if ((x == 1 && y == 1) || (x == gx && y == gy)) continue;
      if (used == 8) {
        const Philox::ctr_type ctr = {
            {kRngLayout, env_index, episode_index, (uint64_t{redraw_index} << 32) | block++}};
        words = rng(ctr, key);
        used = 0;
      }
      const uint64_t u = (words[used >> 1] >> ((used & 1) * 32)) & 0xffffffffu;
      ++used;
      if (u < threshold) l.SetWall(x, y, true);
    }
  }
  return l;
}

Layout GenerateLayout(const EnvConfig& config, uint64_t seed, uint64_t env_index, uint64_t episode_index) {
  if (!config.ensure_solvable) return DrawLayout(config, seed, env_index, episode_index, 0);
  for (uint32_t r = 0; r < static_cast<uint32_t>(kMaxRedraws); ++r) {
    Layout l = DrawLayout(config, seed, env_index, episode_index, r);
    if (ShortestPath(l)) return l;
  }
  return EmptyLayout(config.size);
}

}  // namespace gridppo::engine
