// Step kernels: Minigrid tasks go to the cell kernel once per block; RobotToExit keeps its branch-free turn/move
// per env, rare done branch (terminal obs, episode stats, reset), then the inlined table-driven obs encode.
#include "engine/step.h"

#include <cassert>
#include <type_traits>

#include "engine/actions.h"
#include "engine/cell_kernel.h"
#include "engine/obs_encoder_impl.h"

namespace gridppo::engine {
namespace {

// New direction for [action][dir]; actions other than left/right keep the direction.
constexpr uint8_t kTurn[8][4] = {{3, 0, 1, 2}, {1, 2, 3, 0}, {0, 1, 2, 3}, {0, 1, 2, 3},
                                 {0, 1, 2, 3}, {0, 1, 2, 3}, {0, 1, 2, 3}, {0, 1, 2, 3}};

// Raw column pointers and constants of a batch, copied into locals so the loop keeps them in registers (the
// uint8_t stores below may alias anything reachable through GridBatch).
struct Columns {
  explicit Columns(GridBatch& b)
      : walls(b.walls.data()),
        agent_x(b.agent_x.data()),
        agent_y(b.agent_y.data()),
        agent_dir(b.agent_dir.data()),
        step_count(b.step_count.data()),
        episode_return(b.episode_return.data()),
        episode_length(b.episode_length.data()),
        env_words(2 * b.mask_count),
        mask_count(b.mask_count),
        half_view(b.half_view),
        bit_offset(b.bit_offset),
        goal(b.config.size - 2),
        max_steps(b.max_steps),
        max_steps_real(static_cast<double>(b.max_steps)) {}
  uint64_t* walls;
  uint8_t *agent_x, *agent_y, *agent_dir;
  int32_t* step_count;
  double* episode_return;
  int32_t* episode_length;
  int env_words, mask_count, half_view, bit_offset, goal, max_steps;
  double max_steps_real;  // max_steps as a double (the division is kept, as in Minigrid)
};

// Minigrid's _reward(): 1 - 0.9 * (step_count / max_steps), in double, in that order.
inline double GoalReward(int step, double max_steps) { return 1.0 - 0.9 * (static_cast<double>(step) / max_steps); }

// The state update; the reward (only non-zero on the rare terminating step) is left to the caller. The new pose
// goes back in registers: the encoder reading it from the columns would wait on the stores just made, behind the
// byte stores of the outputs, which may alias them.
struct Pose {
  int x, y, dir;
};
struct StepResult {
  bool terminated, truncated;
  Pose pose;
};
// Always inlined: called from the step loops of every view size and occlusion setting, it would otherwise be left
// out of line, a call per env step (30% of a step benchmark's profile).
[[gnu::always_inline]] inline StepResult StepState(const Columns& c, int e, uint8_t action) {
  assert(action < kNumActions);
  action &= 7;
  const int step = ++c.step_count[e];
  const int dir = c.agent_dir[e];
  const int x = c.agent_x[e], y = c.agent_y[e];
  const int new_dir = kTurn[action][dir];
  c.agent_dir[e] = static_cast<uint8_t>(new_dir);
  // Forward: the front cell is always inside the grid (the border ring is wall), so the mask read needs no check.
  const int fx = x + detail::kDirDx[dir], fy = y + detail::kDirDy[dir];
  const uint64_t* rows = c.walls + static_cast<size_t>(e) * c.env_words;
  const bool blocked = (rows[fy + c.half_view] >> (fx + c.bit_offset)) & 1;
  const bool moved = (action == kForward) & !blocked;
  const int nx = moved ? fx : x, ny = moved ? fy : y;
  c.agent_x[e] = static_cast<uint8_t>(nx);
  c.agent_y[e] = static_cast<uint8_t>(ny);
  c.episode_length[e] = step;
  // Bitwise & keeps the step branch-free; the cast only states the int -> bool the braces would narrow.
  return StepResult{static_cast<bool>(moved & (nx == c.goal) & (ny == c.goal)), step >= c.max_steps,
                    Pose{nx, ny, new_dir}};
}

inline Transition StepOne(const Columns& c, int e, uint8_t action) {
  const StepResult f = StepState(c, e, action);
  const double reward = f.terminated ? GoalReward(c.step_count[e], c.max_steps_real) : 0.0;
  c.episode_return[e] += reward;
  return Transition{reward, f.terminated, f.truncated};
}

template <int V, bool kSeeThrough>
inline void Encode(const Columns& c, int e, Pose p, uint8_t* out) {
  const uint64_t* rows = c.walls + static_cast<size_t>(e) * c.env_words;
  detail::EncodeObsCore<V>(rows, rows + c.mask_count, p.x, p.y, p.dir, c.goal, kSeeThrough, out);
}

// One loop per occlusion setting: with the setting a constant, the loop without occlusion carries none of its
// state, and keeps more of its own in registers.
template <int V, bool kSeeThrough>
void StepRangeFixed(GridBatch& b, int begin, int end, const uint8_t* actions, const StepOutputs& out_ref) {
  constexpr int kObs = 3 * V * V;
  constexpr int kAhead = 8;  // envs: some 250 ns of steps, more than a miss to L3 or memory takes
  const Columns c(b);
  const StepOutputs out = out_ref;
  for (int e = begin; e < end; ++e) {
    // The wall masks of the env kAhead ahead, every line: which of them a step reads depends on the pose, so the
    // hardware's stream prefetch missed some, and the two loads from them were a third of a step's profile once the
    // state outgrew L2 (4096 envs are 2.4 MiB). The last word's line too: an env whose masks do not start on a line
    // spans one more. The pointer stays inside the batch.
    const uint64_t* ahead = c.walls + static_cast<size_t>(e + kAhead < end ? e + kAhead : e) * c.env_words;
    for (int word = 0; word < c.env_words; word += 8) __builtin_prefetch(ahead + word);
    __builtin_prefetch(ahead + c.env_words - 1);
    const StepResult t = StepState(c, e, actions[e]);
    Pose pose = t.pose;
    out.reward[e] = 0.0;
    out.terminated[e] = t.terminated;
    out.truncated[e] = t.truncated;
    uint8_t* obs = out.obs + static_cast<size_t>(e) * kObs;
    if (t.terminated | t.truncated) [[unlikely]] {
      if (t.terminated) {
        const double reward = GoalReward(c.step_count[e], c.max_steps_real);
        out.reward[e] = reward;
        c.episode_return[e] += reward;
      }
      if (out.terminal_obs) Encode<V, kSeeThrough>(c, e, pose, out.terminal_obs + static_cast<size_t>(e) * kObs);
      if (out.episode_return) out.episode_return[e] = c.episode_return[e];
      if (out.episode_length) out.episode_length[e] = c.episode_length[e];
      ++b.episode_index[e];
      b.ResetEnv(e);
      pose = Pose{c.agent_x[e], c.agent_y[e], c.agent_dir[e]};
    }
    Encode<V, kSeeThrough>(c, e, pose, obs);
  }
}

}  // namespace

Transition StepEnv(GridBatch& batch, int env, uint8_t action) {
  if (batch.config.IsCellTask()) return StepCellEnv(batch, env, action);
  return StepOne(Columns(batch), env, action);
}

void StepRange(GridBatch& batch, int begin, int end, const uint8_t* actions, const StepOutputs& out) {
  assert(begin >= 0 && begin <= end && end <= batch.num_envs);
  // One kernel choice per block (see cell_kernel.h for why there are two).
  if (batch.config.IsCellTask()) {
    StepCellRange(batch, begin, end, actions, out);
    return;
  }
  detail::DispatchViewSize(batch.config.view_size, [&](auto v) {
    if (batch.config.see_through_walls) {
      StepRangeFixed<decltype(v)::value, true>(batch, begin, end, actions, out);
    } else {
      StepRangeFixed<decltype(v)::value, false>(batch, begin, end, actions, out);
    }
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
