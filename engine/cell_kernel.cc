// Cell kernel: a switch on the action over table-driven object rules, a rare done branch, then the view encoder
// (cell_encoder.h) with the closed-form process_vis shared with the RobotToExit encoder.
#include "engine/cell_kernel.h"

#include <cassert>

#include "engine/actions.h"
#include "engine/cell.h"
#include "engine/cell_encoder.h"
#include "engine/obs_encoder_impl.h"

namespace gridppo::engine {
namespace {

// Column pointers and constants in locals: the uint8_t stores may alias anything reachable through GridBatch.
struct CellColumns {
  explicit CellColumns(GridBatch& b)
      : cells(b.cells.data()),
        carrying(b.carrying.data()),
        agent_x(b.agent_x.data()),
        agent_y(b.agent_y.data()),
        agent_dir(b.agent_dir.data()),
        step_count(b.step_count.data()),
        episode_return(b.episode_return.data()),
        episode_length(b.episode_length.data()),
        size(b.config.size),
        max_steps(b.max_steps),
        max_steps_real(static_cast<double>(b.max_steps)),
        see_through_walls(b.config.see_through_walls) {}
  uint8_t* cells;
  uint8_t* carrying;
  uint8_t *agent_x, *agent_y, *agent_dir;
  int32_t* step_count;
  double* episode_return;
  int32_t* episode_length;
  int size, max_steps;
  double max_steps_real;
  bool see_through_walls;
};

// MiniGridEnv.step for one env: the reward formula, in double and in Minigrid's order, only on reaching the goal.
inline Transition StepCellState(const CellColumns& c, int e, uint8_t action) {
  assert(action < kNumActions);
  const int step = ++c.step_count[e];
  const int dir = c.agent_dir[e];
  const int x = c.agent_x[e], y = c.agent_y[e];
  // The front cell is always inside the grid: every task has a wall border and the agent stands inside it.
  const int fx = x + detail::kDirDx[dir], fy = y + detail::kDirDy[dir];
  uint8_t* plane = c.cells + static_cast<size_t>(e) * kPlaneCells;
  uint8_t& front = plane[fy * kPlaneSide + fx];
  const uint8_t fc = front;
  Transition t{0.0, false, false};
  switch (action) {
    case kLeft: c.agent_dir[e] = static_cast<uint8_t>((dir + 3) & 3); break;
    case kRight: c.agent_dir[e] = static_cast<uint8_t>((dir + 1) & 3); break;
    case kForward:
      if (kCellTable[fc].overlap) {
        c.agent_x[e] = static_cast<uint8_t>(fx);
        c.agent_y[e] = static_cast<uint8_t>(fy);
      }
      if (fc == kCellGoal) {
        t.terminated = true;
        t.reward = 1.0 - 0.9 * (static_cast<double>(step) / c.max_steps_real);
      }
      t.terminated |= fc == kCellLava;  // lava ends the episode with reward 0, the agent on the lava
      break;
    case kPickup:  // only keys can be picked up here, and only with empty hands
      if (IsKeyCell(fc) && c.carrying[e] == kCellEmpty) {
        c.carrying[e] = fc;
        front = kCellEmpty;
      }
      break;
    case kDrop:  // only onto an empty cell
      if (fc == kCellEmpty && c.carrying[e] != kCellEmpty) {
        front = c.carrying[e];
        c.carrying[e] = kCellEmpty;
      }
      break;
    case kToggle:
      if (IsDoorCell(fc)) {
        const int color = CellColor(fc), state = DoorState(fc);
        if (state == kDoorLocked) {
          // Door.toggle: a key of the door's colour unlocks and opens in one toggle, and stays in hand.
          const uint8_t held = c.carrying[e];
          if (IsKeyCell(held) && CellColor(held) == color) front = DoorCell(color, kDoorOpen);
        } else {
          front = DoorCell(color, state == kDoorOpen ? kDoorClosed : kDoorOpen);
        }
      }
      break;
    default: break;  // done: a step that changes nothing
  }
  c.episode_length[e] = step;
  c.episode_return[e] += t.reward;
  t.truncated = step >= c.max_steps;
  return t;
}

template <int V>
inline void Encode(const CellColumns& c, int e, uint8_t* out) {
  detail::EncodeCells<V>(c.cells + static_cast<size_t>(e) * kPlaneCells, c.size, c.agent_x[e], c.agent_y[e], c.agent_dir[e],
                 c.carrying[e], c.see_through_walls, out);
}

template <int V>
void StepCellRangeFixed(GridBatch& b, int begin, int end, const uint8_t* actions, const StepOutputs& out_ref) {
  constexpr int kObs = 3 * V * V;
  const CellColumns c(b);
  const StepOutputs out = out_ref;
  for (int e = begin; e < end; ++e) {
    const Transition t = StepCellState(c, e, actions[e]);
    out.reward[e] = t.reward;
    out.terminated[e] = t.terminated;
    out.truncated[e] = t.truncated;
    if (t.terminated | t.truncated) [[unlikely]] {
      if (out.terminal_obs) Encode<V>(c, e, out.terminal_obs + static_cast<size_t>(e) * kObs);
      if (out.episode_return) out.episode_return[e] = c.episode_return[e];
      if (out.episode_length) out.episode_length[e] = c.episode_length[e];
      ++b.episode_index[e];
      b.ResetEnv(e);
    }
    Encode<V>(c, e, out.obs + static_cast<size_t>(e) * kObs);
  }
}

}  // namespace

Transition StepCellEnv(GridBatch& batch, int env, uint8_t action) {
  return StepCellState(CellColumns(batch), env, action);
}

void StepCellRange(GridBatch& batch, int begin, int end, const uint8_t* actions, const StepOutputs& out) {
  assert(batch.config.IsCellTask() && begin >= 0 && begin <= end && end <= batch.num_envs);
  detail::DispatchViewSize(batch.config.view_size, [&](auto v) {
    StepCellRangeFixed<decltype(v)::value>(batch, begin, end, actions, out);
  });
}

void EncodeCellObs(const GridBatch& b, int env, uint8_t* out) {
  assert(b.config.IsCellTask());
  detail::DispatchViewSize(b.config.view_size, [&](auto v) {
    detail::EncodeCells<decltype(v)::value>(b.Plane(env), b.config.size, b.agent_x[env], b.agent_y[env], b.agent_dir[env],
                                    b.carrying[env], b.config.see_through_walls, out);
  });
}

}  // namespace gridppo::engine
