// Layout: the wall bitboard of one grid. (config, seed, env index, episode index) -> GenerateLayout -> Layout,
// which the batch expands into its padded row/column masks and ShortestPath / RenderFrame read directly.
#pragma once
#include <array>
#include <cassert>
#include <cstdint>
#include <string>

#include "engine/env_config.h"

namespace gridppo::engine {

// Walls of one size x size grid, border included; cell (x, y) is bit (y * size + x).
struct Layout {
  static constexpr int kMaxCells = EnvConfig::kMaxSize * EnvConfig::kMaxSize;
  std::array<uint64_t, kMaxCells / 64> bits{};
  int size = 10;

  bool IsWall(int x, int y) const {
    assert(x >= 0 && x < size && y >= 0 && y < size);
    const int b = y * size + x;
    return (bits[b >> 6] >> (b & 63)) & 1;
  }
  void SetWall(int x, int y, bool wall) {
    assert(x >= 0 && x < size && y >= 0 && y < size);
    const int b = y * size + x;
    const uint64_t m = uint64_t{1} << (b & 63);
    bits[b >> 6] = wall ? (bits[b >> 6] | m) : (bits[b >> 6] & ~m);
  }
  int CountInnerWalls() const;
  bool operator==(const Layout&) const = default;
};

// A grid of the given size with only the border ring walled.
Layout EmptyLayout(int size);

// Why a user's inner wall at (x, y) cannot stand in a layout of this size, or "" when it can: outside the inner
// cells, on the start (1, 1) or on the goal (size - 2, size - 2). Every loader of user walls asks this one question
// (trace files, Python's set_layout), so a layout one accepts the other accepts too.
std::string InnerWallError(int size, int64_t x, int64_t y);

// The study's layout: border walls; each inner cell except start (1,1) and goal (size-2, size-2) is a wall with
// probability config.wall_prob, cells visited x-major (x outer, y inner). Pure: depends only on the arguments.
// With config.ensure_solvable, unsolvable draws are redrawn (redraw index 1, 2, ...); after kMaxRedraws failures
// (only possible for extreme wall_prob) the empty layout is returned so the env stays usable.
Layout GenerateLayout(const EnvConfig& config, uint64_t seed, uint64_t env_index, uint64_t episode_index);
inline constexpr int kMaxRedraws = 1 << 16;

// One draw without the solvability loop (redraw index given explicitly).
Layout DrawLayout(const EnvConfig& config, uint64_t seed, uint64_t env_index, uint64_t episode_index,
                  uint32_t redraw_index);

}  // namespace gridppo::engine
