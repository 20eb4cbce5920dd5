// GridBatch: Layout <-> padded row/column masks, episode starts, and the named column export.
#include "engine/grid_batch.h"

#include <cassert>

namespace gridppo::engine {
namespace {

// Validates before any column is sized from the config.
const EnvConfig& Validated(const EnvConfig& config) {
  config.Validate();
  return config;
}

}  // namespace

GridBatch::GridBatch(const EnvConfig& cfg, int n, uint64_t s)
    : config(Validated(cfg)),
      num_envs(n),
      seed(s),
      half_view(cfg.view_size / 2),
      bit_offset(cfg.view_size - 1),
      mask_count(cfg.size + 2 * (cfg.view_size / 2)),
      max_steps(cfg.MaxSteps()),
      walls(static_cast<size_t>(n) * 2 * mask_count, ~uint64_t{0}),
      agent_x(n, 1),
      agent_y(n, 1),
      agent_dir(n, 0),
      step_count(n, 0),
      episode_return(n, 0.0),
      episode_length(n, 0),
      episode_index(n, 0) {
  assert(n >= 1);
  // The widest mask needs size + 2 * (view_size - 1) bits.
  static_assert(EnvConfig::kMaxSize + 2 * (EnvConfig::kMaxViewSize - 1) <= 64);
}

void GridBatch::SetEnvLayout(int env, const Layout& layout) {
  assert(layout.size == config.size);
  uint64_t* rows = walls.data() + static_cast<size_t>(env) * 2 * mask_count;
  uint64_t* cols = rows + mask_count;
  for (int i = 0; i < 2 * mask_count; ++i) rows[i] = ~uint64_t{0};
  for (int y = 0; y < config.size; ++y) {
    for (int x = 0; x < config.size; ++x) {
      if (layout.IsWall(x, y)) continue;
      rows[y + half_view] &= ~(uint64_t{1} << (x + bit_offset));
      cols[x + half_view] &= ~(uint64_t{1} << (y + bit_offset));
    }
  }
  agent_x[env] = 1;
  agent_y[env] = 1;
  agent_dir[env] = 0;
  step_count[env] = 0;
  episode_return[env] = 0.0;
  episode_length[env] = 0;
}

void GridBatch::ResetEnv(int env) {
  SetEnvLayout(env, GenerateLayout(config, seed, static_cast<uint64_t>(env), episode_index[env]));
}

Layout GridBatch::EnvLayout(int env) const {
  Layout l;
  l.size = config.size;
  for (int y = 0; y < config.size; ++y)
    for (int x = 0; x < config.size; ++x) l.SetWall(x, y, IsWall(env, x, y));
  return l;
}

template <typename T>
static std::span<std::byte> Bytes(std::vector<T>& v) {
  return std::as_writable_bytes(std::span<T>(v));
}

std::vector<StateColumn> GridBatch::Columns() {
  return {{"walls", Bytes(walls)},
          {"agent_x", Bytes(agent_x)},
          {"agent_y", Bytes(agent_y)},
          {"agent_dir", Bytes(agent_dir)},
          {"step_count", Bytes(step_count)},
          {"episode_return", Bytes(episode_return)},
          {"episode_length", Bytes(episode_length)},
          {"episode_index", Bytes(episode_index)}};
}

size_t GridBatch::StateBytes() const {
  return walls.size() * 8 + agent_x.size() * 3 + step_count.size() * 4 + episode_return.size() * 8 +
         episode_length.size() * 4 + episode_index.size() * 8;
}

}  // namespace gridppo::engine
