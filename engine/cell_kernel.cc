// Cell kernel: per block, the family's Rules type and the view size pick one instantiation of the step loop; per
// env, the Rules' hooks around MiniGridStep (engine/tasks/rules/rules.h), a rare done branch (terminal obs, episode
// stats, reset), then the view encoder (cell_encoder.h) and, where asked, the mission ints.
#include "engine/cell_kernel.h"

#include <cassert>
#include <cstring>

#include "engine/actions.h"
#include "engine/cell.h"
#include "engine/cell_encoder.h"
#include "engine/obs_encoder_impl.h"
#include "engine/tasks/rules/family_rules.h"

namespace gridppo::engine {
namespace {

// Column pointers and constants in locals: the uint8_t stores may alias anything reachable through GridBatch.
struct CellColumns {
  explicit CellColumns(GridBatch& b)
      : cells(b.cells.data()),
        carrying(b.carrying.data()),
        task_state(b.keeps_task_state ? b.task_state.data() : nullptr),
        agent_x(b.agent_x.data()),
        agent_y(b.agent_y.data()),
        agent_dir(b.agent_dir.data()),
        step_count(b.step_count.data()),
        episode_return(b.episode_return.data()),
        episode_length(b.episode_length.data()),
        episode_index(b.episode_index.data()),
        view(&b.view),
        width(b.width),
        height(b.height),
        stride(b.plane_stride),
        plane_bytes(b.plane_bytes),
        max_steps(b.max_steps),
        num_obstacles(Spec(b.config.task).params.count),
        max_steps_real(static_cast<double>(b.max_steps)),
        seed(b.seed),
        first_env(static_cast<uint64_t>(b.first_env)),
        see_through_walls(b.config.see_through_walls),
        mission_obs(b.config.mission_obs),
        prefetch(static_cast<size_t>(b.num_envs) * b.plane_bytes > kPrefetchAbove) {}

  // Inlined, so that the CellEnv lives in registers and its unused fields cost nothing (out of line, GCC 12 built
  // and returned the whole struct through memory at every step).
  [[gnu::always_inline]] CellEnv Env(int e) const {
    return CellEnv{cells + static_cast<size_t>(e) * plane_bytes,
                   stride,
                   width,
                   height,
                   agent_x + e,
                   agent_y + e,
                   agent_dir + e,
                   carrying + e,
                   task_state ? task_state + e : nullptr,
                   step_count[e],
                   max_steps_real,
                   num_obstacles,
                   seed,
                   first_env + static_cast<uint64_t>(e),
                   episode_index[e]};
  }

  uint8_t* cells;
  uint8_t* carrying;
  TaskState* task_state;
  uint8_t *agent_x, *agent_y, *agent_dir;
  int32_t* step_count;
  double* episode_return;
  int32_t* episode_length;
  uint64_t* episode_index;
  const CellView* view;
  int width, height, stride, plane_bytes, max_steps, num_obstacles;
  double max_steps_real;
  uint64_t seed, first_env;
  bool see_through_walls, mission_obs;
  // Whether the planes outgrow what L2 holds anyway (a quarter of a 2 MiB L2, the others' columns beside them);
  // below that the prefetches are instructions for nothing (Empty-8x8: 22 a step).
  static constexpr size_t kPrefetchAbove = size_t{512} << 10;
  bool prefetch;
};

// The task's env.step for one env: step_count += 1, the family's hooks around MiniGridEnv.step, the step limit.
template <class Rules>
[[gnu::always_inline]] inline Transition StepOne(const CellColumns& c, int e, uint8_t action,
                                                 const std::array<std::array<uint8_t, 2>, kMaxObstacles>* forced) {
  assert(action < kNumActions);
  const int step = ++c.step_count[e];
  CellEnv env = c.Env(e);
  env.forced_obstacles = forced;
  Transition t = RulesStep<Rules>(env, action);
  c.episode_length[e] = step;
  c.episode_return[e] += t.reward;
  t.truncated = step >= c.max_steps;
  return t;
}

// Inlined into the step loop, which calls it for every env (out of line, as GCC 12 left it once ten Rules types
// each instantiated it, the call cost an occluded task a tenth of its step); the terminal obs, written where an
// episode ends, takes the out-of-line copy below.
template <int V>
[[gnu::always_inline]] inline void Encode(const CellColumns& c, int e, uint8_t* out) {
  detail::EncodeCells<V>(c.cells + static_cast<size_t>(e) * c.plane_bytes, *c.view, c.width, c.height, c.agent_x[e],
                         c.agent_y[e], c.agent_dir[e], c.carrying[e], c.see_through_walls, out);
  if (c.mission_obs) {
    static const TaskState kNone{};
    std::memcpy(out + 3 * V * V, (c.task_state ? c.task_state[e] : kNone).mission.data(), kMissionInts);
  }
}

template <int V>
[[gnu::noinline]] void EncodeTerminal(const CellColumns& c, int e, uint8_t* out) {
  Encode<V>(c, e, out);
}

template <int V, class Rules>
void StepCellRangeFixed(GridBatch& b, int begin, int end, const uint8_t* actions, const StepOutputs& out_ref) {
  const int obs_size = b.config.ObsSize();
  const CellColumns c(b);
  const StepOutputs out = out_ref;
  constexpr int kAhead = 4;  // envs: a few steps' time, more than a miss to L3 or memory takes
  for (int e = begin; e < end; ++e) {
    // The plane of the env kAhead ahead, every line: which rows a step reads depends on the pose, so the hardware's
    // stream prefetch misses some once the planes outgrow L2 (4096 FourRooms planes are 1.4 MiB, MultiRoom's
    // 2.4 MiB). The pointer stays inside the batch.
    if (c.prefetch) {
      const uint8_t* ahead = c.cells + static_cast<size_t>(e + kAhead < end ? e + kAhead : e) * c.plane_bytes;
      for (int at = 0; at < c.plane_bytes; at += 64) __builtin_prefetch(ahead + at);
      __builtin_prefetch(ahead + c.plane_bytes - 1);
    }
    const Transition t = StepOne<Rules>(c, e, actions[e], nullptr);
    out.reward[e] = t.reward;
    out.terminated[e] = t.terminated;
    out.truncated[e] = t.truncated;
    if (t.terminated | t.truncated) [[unlikely]] {
      if (out.terminal_obs) EncodeTerminal<V>(c, e, out.terminal_obs + static_cast<size_t>(e) * obs_size);
      if (out.episode_return) out.episode_return[e] = c.episode_return[e];
      if (out.episode_length) out.episode_length[e] = c.episode_length[e];
      ++b.episode_index[e];
      b.ResetEnv(e);
    }
    Encode<V>(c, e, out.obs + static_cast<size_t>(e) * obs_size);
  }
}

}  // namespace

Transition StepCellEnv(GridBatch& batch, int env, uint8_t action,
                       const std::array<std::array<uint8_t, 2>, kMaxObstacles>* forced_obstacles) {
  Transition t{};
  const CellColumns c(batch);
  DispatchRules(FamilyOf(batch.config.task),
                [&](auto rules) { t = StepOne<decltype(rules)>(c, env, action, forced_obstacles); });
  return t;
}

void StepCellRange(GridBatch& batch, int begin, int end, const uint8_t* actions, const StepOutputs& out) {
  assert(batch.config.IsCellTask() && begin >= 0 && begin <= end && end <= batch.num_envs);
  DispatchRules(FamilyOf(batch.config.task), [&](auto rules) {
    detail::DispatchViewSize(batch.config.view_size, [&](auto v) {
      StepCellRangeFixed<decltype(v)::value, decltype(rules)>(batch, begin, end, actions, out);
    });
  });
}

void EncodeCellObs(const GridBatch& b, int env, uint8_t* out) {
  assert(b.config.IsCellTask());
  // Encode reads only; the columns' pointers are not const because the step writes through them.
  const CellColumns c(const_cast<GridBatch&>(b));
  detail::DispatchViewSize(b.config.view_size, [&](auto v) { EncodeTerminal<decltype(v)::value>(c, env, out); });
}

}  // namespace gridppo::engine
