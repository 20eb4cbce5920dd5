// Step kernels: branch-free turn/move per env, rare done branch (terminal obs, episode stats, reset), then the
// inlined table-driven obs encode.
#include "engine/step.h"

#include <cassert>
#include <type_traits>

#include "engine/actions.h"
#include "engine/obs_encoder_impl.h"

namespace gridppo::engine {
namespace {

// New direction for [action][dir]; actions other than left/right keep the direction.
constexpr uint8_t kTurn[8][4] = {{3, 0, 1, 2}, {1, 2, 3, 0}, {0, 1, 2, 3}, {0, 1, 2, 3},
                                 {0, 1, 2, 3}, {0, 1, 2, 3}, {0, 1, 2, 3}, {0, 1, 2, 3}};

inline Transition StepOne(GridBatch& b, int e, uint8_t action) {
  assert(action < kNumActions);
  action &= 7;
  const int step = ++b.step_count[e];
  const int dir = b.agent_dir[e];
  const int x = b.agent_x[e], y = b.agent_y[e];
  b.agent_dir[e] = kTurn[action][dir];
  // Forward: the front cell is always inside the grid (the border ring is wall), so the mask read needs no check.
  const int fx = x + detail::kDirDx[dir], fy = y + detail::kDirDy[dir];
  const bool blocked = (b.RowMasks(e)[fy + b.half_view] >> (fx + b.bit_offset)) & 1;
  const bool moved = (action == kForward) & !blocked;
  const int nx = moved ? fx : x, ny = moved ? fy : y;
  b.agent_x[e] = static_cast<uint8_t>(nx);
  b.agent_y[e] = static_cast<uint8_t>(ny);
  const int goal = b.config.size - 2;
  Transition t;
  t.terminated = moved & (nx == goal) & (ny == goal);
  t.truncated = step >= b.max_steps;
  // Minigrid's _reward(): 1 - 0.9 * (step_count / max_steps), in double, in that order.
  t.reward = t.terminated ? 1.0 - 0.9 * (static_cast<double>(step) / static_cast<double>(b.max_steps)) : 0.0;
  b.episode_return[e] += t.reward;
  b.episode_length[e] = step;
  return t;
}

template <int V>
void StepRangeFixed(GridBatch& b, int begin, int end, const uint8_t* actions, const StepOutputs& out) {
  constexpr int kObs = 3 * V * V;
  for (int e = begin; e < end; ++e) {
    const Transition t = StepOne(b, e, actions[e]);
    out.reward[e] = t.reward;
    out.terminated[e] = t.terminated;
    out.truncated[e] = t.truncated;
    uint8_t* obs = out.obs + static_cast<size_t>(e) * kObs;
    if (t.terminated | t.truncated) [[unlikely]] {
      if (out.terminal_obs) detail::EncodeObsFixed<V>(b, e, out.terminal_obs + static_cast<size_t>(e) * kObs);
      if (out.episode_return) out.episode_return[e] = b.episode_return[e];
      if (out.episode_length) out.episode_length[e] = b.episode_length[e];
      ++b.episode_index[e];
      b.ResetEnv(e);
    }
    detail::EncodeObsFixed<V>(b, e, obs);
  }
}

}  // namespace

Transition StepEnv(GridBatch& batch, int env, uint8_t action) { return StepOne(batch, env, action); }

void StepRange(GridBatch& batch, int begin, int end, const uint8_t* actions, const StepOutputs& out) {
  assert(begin >= 0 && begin <= end && end <= batch.num_envs);
  detail::DispatchViewSize(batch.config.view_size, [&](auto v) {
    StepRangeFixed<decltype(v)::value>(batch, begin, end, actions, out);
  });
}

void ResetRange(GridBatch& batch, int begin, int end, uint8_t* obs) {
  assert(begin >= 0 && begin <= end && end <= batch.num_envs);
  const int obs_size = batch.config.ObsSize();
  for (int e = begin; e < end; ++e) {
    batch.ResetEnv(e);
    EncodeObs(batch, e, obs + static_cast<size_t>(e) * obs_size);
  }
}

}  // namespace gridppo::engine
